"""The held-out test maps, built with the public map API (:mod:`pamc_torchrl.world.maps`).

* ``garden``: grass, trees (trunk + canopy), fences, big stones and bushes; strong light that
  dims and brightens as clouds pass; the person walks a fixed loop.
* ``urban_city``: a city block with buildings, a street loop, street trees, benches, lamps and
  parked cars; cameras on poles around the block.
* ``parking_deck``: a low, dim parking level: a grid of concrete columns, rows of parked cars,
  cameras just under the 3.2 m ceiling line; the person walks the driving lanes.
* ``atrium``: a bright, 14 m tall shopping atrium: cameras 9 m up looking down, kiosks, a
  fountain, columns and shop-window mannequins dressed like the person.

All four are held out (:data:`~pamc_torchrl.evaluation.protocol.TEST_MAPS`): evaluated once per
release and never used to choose anything.
Importing :mod:`pamc_torchrl.world` registers them.
"""

from __future__ import annotations

import zlib

from pamc_torchrl.world.looks import LightSchedule
from pamc_torchrl.world.maps import Box, CameraRing, Cylinder, Light, MapSpec, Person

__all__ = ["GARDEN", "URBAN_CITY", "PARKING_DECK", "ATRIUM", "tree"]

_TRUNK = (0.36, 0.25, 0.14)
_LEAVES = (0.16, 0.42, 0.14)


def tree(x: float, y: float, trunk_top: float = 2.4, canopy_r: float = 1.6, canopy_top: float = 5.0
         ) -> tuple[Cylinder, Cylinder]:
    """A tree: a trunk and a canopy that starts 0.3 m below the trunk's top (the person walks under it)."""
    return (
        Cylinder(x, y, 0.22, z_top_m=trunk_top, kind="trunk", color=_TRUNK, texture="stripes"),
        Cylinder(x, y, canopy_r, z_top_m=canopy_top, z_bottom_m=trunk_top - 0.3, kind="canopy", color=_LEAVES,
                 texture="noise"),
    )


_STONE, _FENCE = "stone", "fence"
_FENCE_WOOD = (0.60, 0.45, 0.30)

GARDEN = MapSpec(
    name="garden",
    description="held-out test map: grass, trees, fences, big stones, strong light",
    bounds_m=(-14.0, 14.0, -11.0, 11.0),
    cameras=CameraRing(height_m=3.0, inset_m=0.5, phase=0.07),
    boxes=(
        # big stones
        Box(-4.5, 3.0, (1.1, 0.8, 0.8), yaw_rad=0.4, kind=_STONE, color=(0.52, 0.50, 0.47), texture="noise"),
        Box(5.0, -3.5, (1.3, 0.9, 0.9), yaw_rad=-0.3, kind=_STONE, color=(0.48, 0.46, 0.44), texture="noise"),
        Box(1.0, 5.5, (0.9, 0.9, 0.7), yaw_rad=0.9, kind=_STONE, color=(0.55, 0.52, 0.48), texture="noise"),
        Box(-1.5, -5.0, (1.0, 0.7, 0.75), yaw_rad=1.2, kind=_STONE, color=(0.50, 0.49, 0.45), texture="noise"),
        # fences (long thin boxes)
        Box(-8.0, -2.0, (2.5, 0.06, 0.6), kind=_FENCE, color=_FENCE_WOOD, texture="stripes"),
        Box(8.5, 2.5, (0.06, 2.5, 0.6), kind=_FENCE, color=_FENCE_WOOD, texture="stripes"),
        Box(0.5, -8.5, (3.0, 0.06, 0.6), kind=_FENCE, color=_FENCE_WOOD, texture="stripes"),
        Box(2.0, 0.5, (1.8, 0.06, 0.6), yaw_rad=0.8, kind=_FENCE, color=_FENCE_WOOD, texture="stripes"),
    ),
    cylinders=(
        *tree(-9.0, 5.0), *tree(-2.0, 8.0), *tree(6.0, 6.0), *tree(10.0, -6.0),
        *tree(-6.5, -7.0), *tree(-1.0, 1.5, canopy_r=1.3),
        Cylinder(3.5, 2.8, 0.8, z_top_m=1.3, kind="bush", color=(0.20, 0.45, 0.16), texture="noise"),
        Cylinder(-5.0, -1.0, 0.9, z_top_m=1.2, kind="bush", color=(0.22, 0.48, 0.18), texture="noise"),
        Cylinder(7.0, -0.5, 0.7, z_top_m=1.1, kind="bush", color=(0.18, 0.40, 0.15), texture="noise"),
    ),
    route=(
        (-10.0, -5.0), (-6.0, -4.5), (-3.5, -2.5), (-1.5, -0.8), (1.0, -2.0), (3.0, -6.0),
        (7.0, -7.5), (11.0, -3.0), (11.0, 1.5), (10.5, 6.0), (8.5, 6.3), (7.5, 7.5), (4.0, 8.0),
        # (-0.5, 7.4) was (-0.5, 7.0) up to 9b7895a, which brought segment 12 within 0.38 m of
        # the stone at (1.0, 5.5), under the 0.5 m every route keeps (check_scenario).
        (-0.5, 7.4), (-3.0, 5.5), (-6.0, 8.0), (-10.5, 7.5), (-11.0, 2.0), (-7.5, 1.5), (-11.5, -1.0),
        (-11.5, -3.5),
    ),
    ground_kind="grass",
    ground_color=(0.25, 0.55, 0.2),
    ground_texture="noise",
    wall_color=(0.5, 0.7, 0.9),
    light=Light(direction=(0.45, 0.25, -0.86), color=(4.0, 3.8, 3.3), ambient=(0.25, 0.25, 0.3),
                schedule=LightSchedule(dip=0.65, period_s=30.0)),  # the "strong light changes": passing clouds
    person=Person(shirt_color=(0.8, 0.15, 0.1), trousers_color=(0.15, 0.15, 0.35), height_m=1.75),
    texture_seed=zlib.crc32(b"grass"),  # the seed the map had before the API: the same pictures
)

_BUILDING_GREY = (0.62, 0.6, 0.58)
_LAMP = (0.2, 0.2, 0.2)
_WOOD = (0.4, 0.26, 0.15)

URBAN_CITY = MapSpec(
    name="urban_city",
    description="held-out test map: buildings, street loop, trees, street furniture",
    bounds_m=(-18.0, 18.0, -18.0, 18.0),
    cameras=CameraRing(height_m=5.0, inset_m=1.0, phase=0.0),
    boxes=(
        # the central block the street loops around
        Box(0.0, 0.0, (6.0, 6.0, 7.0), kind="building", color=_BUILDING_GREY, texture="checker"),
        # backdrop buildings beyond the ring of camera poles
        Box(-21.5, -21.5, (3.0, 3.0, 9.0), kind="building", color=(0.7, 0.55, 0.45), texture="checker"),
        Box(21.5, 21.5, (3.0, 3.0, 10.0), kind="building", color=(0.55, 0.6, 0.7), texture="checker"),
        Box(-21.5, 21.5, (3.0, 3.0, 6.0), kind="building", color=(0.75, 0.72, 0.6), texture="checker"),
        Box(21.5, -21.5, (3.0, 3.0, 8.0), kind="building", color=(0.5, 0.5, 0.55), texture="checker"),
        # parked cars
        Box(-11.0, 3.0, (0.9, 2.1, 0.75), kind="car", color=(0.7, 0.1, 0.1), texture="plain"),
        Box(11.0, -4.0, (0.9, 2.1, 0.75), kind="car", color=(0.1, 0.2, 0.6), texture="plain"),
        Box(4.0, 11.0, (2.1, 0.9, 0.75), kind="car", color=(0.85, 0.85, 0.85), texture="plain"),
        # benches and a planter
        Box(-4.0, -9.6, (1.0, 0.3, 0.45), kind="bench", color=_WOOD, texture="stripes"),
        Box(9.6, 5.0, (0.3, 1.0, 0.45), kind="bench", color=_WOOD, texture="stripes"),
        Box(-9.8, -6.0, (0.25, 1.6, 1.2), kind="planter", color=(0.45, 0.45, 0.42), texture="noise"),
    ),
    cylinders=(
        *tree(-8.0, -10.5, canopy_r=1.4), *tree(10.5, 9.0, canopy_r=1.4), *tree(-10.5, 10.0, canopy_r=1.3),
        *tree(8.0, -10.5, canopy_r=1.4),
        *(Cylinder(x, y, 0.12, z_top_m=4.5, kind="lamp", color=_LAMP, texture="plain")
          for x, y in ((-7.5, 7.5), (7.5, -7.5), (7.5, 7.5), (-7.5, -7.5))),
    ),
    route=((-8.5, -8.5), (0.0, -8.8), (8.5, -8.5), (9.0, 0.0), (8.5, 8.5), (0.0, 9.0), (-8.5, 8.5), (-8.8, 0.0)),
    ground_kind="street",
    ground_color=(0.35, 0.35, 0.37),
    ground_texture="stripes",
    wall_color=(0.6, 0.75, 0.95),
    light=Light(direction=(-0.3, 0.5, -0.81), color=(3.0, 3.0, 2.9), ambient=(0.35, 0.35, 0.38)),
    person=Person(shirt_color=(0.1, 0.5, 0.8), trousers_color=(0.25, 0.2, 0.15), height_m=1.72),
    texture_seed=zlib.crc32(b"street"),
)

_CONCRETE = (0.55, 0.55, 0.53)

PARKING_DECK = MapSpec(
    name="parking_deck",
    description="held-out test map: a low, dim parking level with a grid of columns and rows of parked cars",
    bounds_m=(-16.0, 16.0, -10.0, 10.0),
    wall_height_m=3.2,
    cameras=CameraRing(height_m=2.8, inset_m=0.4, phase=0.11),
    boxes=(
        *(Box(x, y, (0.95, 2.0, 0.72), kind="car", color=color, texture="plain")
          for (x, y), color in zip(
              ((-13.0, -7.8), (-10.6, -7.8), (-5.2, -7.8), (-2.8, -7.8), (2.6, -7.8), (7.9, -7.8), (12.8, -7.8),
               (-12.4, 7.8), (-7.6, 7.8), (-5.1, 7.8), (0.2, 7.8), (5.5, 7.8), (10.4, 7.8), (12.9, 7.8)),
              ((0.7, 0.1, 0.1), (0.85, 0.85, 0.85), (0.1, 0.1, 0.12), (0.15, 0.3, 0.6), (0.6, 0.6, 0.62),
               (0.8, 0.7, 0.2), (0.2, 0.45, 0.25), (0.9, 0.9, 0.92), (0.45, 0.1, 0.1), (0.1, 0.12, 0.3),
               (0.5, 0.5, 0.5), (0.75, 0.4, 0.1), (0.12, 0.12, 0.12), (0.3, 0.55, 0.7)))),
    ),
    cylinders=tuple(Cylinder(x, y, 0.32, z_top_m=3.2, kind="pillar", color=_CONCRETE, texture="noise")
                    for x in (-10.0, -3.4, 3.4, 10.0) for y in (-3.2, 3.2)),
    route=((-13.8, -4.6), (-6.7, -4.6), (0.0, -4.6), (6.7, -4.6), (13.8, -4.6), (13.8, 0.0), (13.8, 4.6),
           (6.7, 4.6), (0.0, 4.6), (0.0, 0.0), (-6.7, 0.0), (-6.7, 4.6), (-13.8, 4.6), (-13.8, 0.0)),
    ground_kind="room",
    ground_color=(0.42, 0.42, 0.41),
    ground_texture="stripes",
    wall_color=(0.5, 0.5, 0.48),
    wall_texture="noise",
    light=Light(direction=(0.1, 0.05, -0.99), color=(1.1, 1.1, 1.0), ambient=(0.28, 0.28, 0.3)),
    person=Person(shirt_color=(0.55, 0.55, 0.52), trousers_color=(0.1, 0.1, 0.12), height_m=1.8),
)

_CREAM = (0.86, 0.82, 0.72)

ATRIUM = MapSpec(
    name="atrium",
    description="held-out test map: a bright 14 m shopping atrium seen from 9 m up, kiosks, a fountain, mannequins",
    bounds_m=(-12.0, 12.0, -12.0, 12.0),
    wall_height_m=14.0,
    cameras=CameraRing(height_m=9.0, inset_m=0.6, phase=0.0),
    boxes=(
        Box(-5.5, -5.5, (1.2, 0.9, 1.25), yaw_rad=0.785, kind="stall", color=(0.85, 0.2, 0.25), texture="stripes"),
        Box(5.5, -5.5, (1.2, 0.9, 1.25), yaw_rad=-0.785, kind="stall", color=(0.2, 0.5, 0.85), texture="stripes"),
        Box(5.5, 5.5, (1.2, 0.9, 1.25), yaw_rad=0.785, kind="stall", color=(0.95, 0.75, 0.15), texture="dots"),
        Box(-5.5, 5.5, (1.2, 0.9, 1.25), yaw_rad=-0.785, kind="stall", color=(0.3, 0.7, 0.35), texture="dots"),
        Box(0.0, -10.4, (2.5, 0.35, 0.25), kind="bench", color=(0.35, 0.25, 0.18), texture="stripes"),
        Box(0.0, 10.4, (2.5, 0.35, 0.25), kind="bench", color=(0.35, 0.25, 0.18), texture="stripes"),
        Box(-10.4, 0.0, (0.5, 1.5, 0.45), kind="planter", color=(0.4, 0.36, 0.3), texture="noise"),
        Box(10.4, 0.0, (0.5, 1.5, 0.45), kind="planter", color=(0.4, 0.36, 0.3), texture="noise"),
    ),
    cylinders=(
        Cylinder(0.0, 0.0, 2.0, z_top_m=0.8, kind="planter", color=(0.55, 0.65, 0.75), texture="noise"),
        *(Cylinder(x, y, 0.5, z_top_m=14.0, kind="pillar", color=_CREAM, texture="plain")
          for x, y in ((-8.0, -8.0), (8.0, -8.0), (8.0, 8.0), (-8.0, 8.0))),
        # shop-window mannequins along the walls, dressed like the person and not
        *(Cylinder(x, y, 0.22, z_top_m=1.75, kind="mannequin", color=color, texture="plain")
          for (x, y), color in zip(((-11.2, -6.0), (-11.2, 6.0), (11.2, -6.5), (11.2, 6.5), (-3.5, 11.2),
                                    (3.5, 11.2), (-3.5, -11.2), (3.5, -11.2)),
                                   ((0.15, 0.6, 0.3), (0.8, 0.8, 0.8), (0.15, 0.6, 0.3), (0.2, 0.2, 0.6),
                                    (0.7, 0.3, 0.5), (0.15, 0.6, 0.3), (0.9, 0.5, 0.1), (0.1, 0.1, 0.1)))),
    ),
    route=((0.0, -7.6), (3.8, -3.8), (7.6, 0.0), (3.8, 3.8), (0.0, 7.6), (-3.8, 3.8), (-7.6, 0.0), (-3.8, -3.8)),
    ground_kind="room",
    ground_color=(0.9, 0.88, 0.82),
    ground_texture="checker",
    wall_color=_CREAM,
    wall_texture="grid",
    light=Light(direction=(0.2, -0.3, -0.93), color=(3.4, 3.3, 3.1), ambient=(0.5, 0.5, 0.5)),
    person=Person(shirt_color=(0.15, 0.6, 0.3), trousers_color=(0.8, 0.8, 0.78), height_m=1.68),
)

GARDEN.register(replace=True)
URBAN_CITY.register(replace=True)
PARKING_DECK.register(replace=True)
ATRIUM.register(replace=True)

"""Wide world generators: the factors a deployed camera network meets, over wide ranges.

The :mod:`~pamc_torchrl.world.families` archetypes draw from narrow ranges (cameras on the
bounds at 2-10 m, bright light, clothes unlike the surroundings). These generators are
:class:`~pamc_torchrl.world.families.FamilySpec` s too, but each spans factors the families do
not: camera mounts from 2.2 to 12 m on walls, poles, pillars and columns (inside the area,
looking along rows); occluders from knee height to the ceiling, above all 0.8-1.6 m ones that
hide the lower body from low mounts (vehicles, partitions, counters, hedges, benches); ceilings
and canopies; light from dim to bright and a low sun; clothes of the floor's or the walls'
colour; rows of identical objects.

Three groups, kept apart:

====================================  =====================================================================
training (:data:`WIDE_TRAINING`)      ``low_room`` (ceilings 2.4-3.6 m, counters, partitions, desks, mounts
                                      2.2-3.4 m), ``open_lot`` (parked vehicles in rows, hedges, pole mounts
                                      2.2-12 m, low sun), ``tall_rows`` (rows of identical tall stacks and
                                      columns, mounts 3-12 m); ``families_wide`` mixes them with ``families``
validation (:data:`VALIDATION_GEN...`) ``office``, ``car_park``: never trained on, chosen on
held out (:data:`HELD_OUT`)           ``shop_floor``, ``hedge_park``, ``platform``, ``rack_hall``,
                                      ``container_yard``, ``wood``: no training mix draws them and nothing is
                                      chosen on them; ``make table``'s fresh-draw block draws them
====================================  =====================================================================

The held-out generators together cover every factor range above (see
:func:`~pamc_torchrl.world.factors.world_factors` and the failure atlas's histograms); the
training ones cover the same ranges with other archetypes, so a result on the held-out ones
says how the system carries over to kinds of scene it has not seen.

Examples:
    >>> import torch
    >>> from pamc_torchrl.world import get_scenario
    >>> layout = get_scenario("car_park").sample(3, 4, torch.Generator().manual_seed(0), torch.device("cpu"))
    >>> bool((layout.camera_position_m[..., 2] < 3.0).all())
    True
"""

from __future__ import annotations

from functools import partial

from pamc_torchrl.world.families import (
    FAMILIES,
    MANNEQUINS,
    TRAINING_FAMILIES,
    BoxGroup,
    CylinderGroup,
    FamilySpec,
    sample_family,
    sample_mixture,
)
from pamc_torchrl.world.scenarios import Scenario, register_scenario

__all__ = ["WIDE_TRAINING", "VALIDATION_GENERATORS", "HELD_OUT", "WIDE_TRAINING_MIX", "GENERATORS"]

_PARTITION = BoxGroup("partition", (0, 8), half_xy_m=((0.6, 2.0), (0.03, 0.06)), half_z_m=(0.4, 0.8), palette="muted")
_COUNTER = BoxGroup("counter", (0, 4), half_xy_m=((0.6, 2.0), (0.3, 0.5)), half_z_m=(0.45, 0.55), axis_aligned=True)
_CARS = BoxGroup("car", (2, 12), half_xy_m=((1.9, 2.3), (0.85, 1.0)), half_z_m=(0.65, 0.8), rows=True)
_VANS = BoxGroup("car", (0, 3), half_xy_m=((2.4, 3.0), (1.0, 1.1)), half_z_m=(1.0, 1.3), axis_aligned=True)
_HEDGES = BoxGroup("hedge", (0, 6), half_xy_m=((0.8, 4.0), (0.3, 0.6)), half_z_m=(0.4, 0.8), palette="dark")

GENERATORS: dict[str, FamilySpec] = {spec.name: spec for spec in (
    # ------------------------------------------------------------------ training
    FamilySpec("low_room", "low-ceilinged rooms and offices: counters, partitions, desks hide the lower body",
               size_m=((10.0, 30.0), (8.0, 22.0)), wall_probability=0.8, wall_height_m=(2.7, 3.6),
               camera_height_m=(2.2, 3.4), clearance_m=1.0, ceiling_probability=0.8, ceiling_height_m=(2.4, 3.6),
               interior_mount_probability=0.25,
               boxes=(_PARTITION, _COUNTER,
                      BoxGroup("desk", (0, 6), half_xy_m=((0.5, 0.8), (0.35, 0.5)), half_z_m=(0.36, 0.4), rows=True),
                      BoxGroup("rack", (0, 3), half_xy_m=((0.8, 2.5), (0.25, 0.45)), half_z_m=(0.8, 1.1),
                               axis_aligned=True)),
               cylinders=(CylinderGroup("column", (0, 4), radius_m=(0.15, 0.4), top_m=(3.6, 3.8), rows=True),
                          MANNEQUINS),
               ground="room", light=(0.2, 2.0), ambient=(0.08, 0.6), low_contrast_probability=0.3,
               person_height_m=(1.5, 2.0)),
    FamilySpec("open_lot", "open lots and yards: parked vehicles in rows, hedges, pole mounts 2.2-12 m, low sun",
               size_m=((25.0, 50.0), (20.0, 45.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(2.2, 12.0), interior_mount_probability=0.4,
               boxes=(_CARS, _VANS, _HEDGES,
                      BoxGroup("building", (0, 3), half_xy_m=((4.0, 10.0), (2.0, 4.0)), half_z_m=(3.0, 9.0),
                               at_edge=True, palette="muted")),
               cylinders=(CylinderGroup("lamp", (1, 5), radius_m=(0.06, 0.12), top_m=(4.0, 7.0), palette="dark"),
                          CylinderGroup("trunk", (0, 6), radius_m=(0.12, 0.3), top_m=(3.0, 6.0)),
                          MANNEQUINS),
               ground="street", light=(0.3, 3.0), ambient=(0.08, 0.6), sun_elevation_deg=(5.0, 70.0),
               low_contrast_probability=0.3, person_height_m=(1.5, 2.0)),
    FamilySpec("tall_rows", "halls and yards with rows of identical tall stacks and columns, mounts 3-12 m",
               size_m=((20.0, 50.0), (16.0, 40.0)), wall_probability=0.6, wall_height_m=(6.0, 14.0),
               camera_height_m=(3.0, 12.0), interior_mount_probability=0.3,
               boxes=(BoxGroup("rack", (3, 10), half_xy_m=((2.0, 8.0), (0.3, 0.8)), half_z_m=(1.0, 3.0),
                               palette="muted", rows=True),
                      BoxGroup("block", (0, 4), half_xy_m=((0.3, 1.0), (0.3, 1.0)), half_z_m=(0.3, 0.9))),
               cylinders=(CylinderGroup("column", (0, 8), radius_m=(0.2, 0.5), top_m=(4.0, 14.0), rows=True,
                                        palette="muted"),
                          MANNEQUINS),
               ground="room", light=(0.3, 2.5), ambient=(0.1, 0.6), low_contrast_probability=0.2,
               person_height_m=(1.5, 2.0)),
    # ------------------------------------------------------------------ held out
    FamilySpec("office", "open-plan office: 1.2-1.6 m partitions in rows, desks, 2.5-3 m ceiling mounts",
               size_m=((14.0, 30.0), (10.0, 24.0)), wall_probability=1.0, wall_height_m=(2.5, 3.0),
               camera_height_m=(2.2, 2.9), clearance_m=1.0, ceiling_probability=1.0, ceiling_height_m=(2.5, 3.0),
               interior_mount_probability=0.3,
               boxes=(BoxGroup("partition", (4, 12), half_xy_m=((0.7, 1.6), (0.03, 0.05)), half_z_m=(0.6, 0.8),
                               palette="muted", rows=True),
                      BoxGroup("desk", (2, 10), half_xy_m=((0.6, 0.8), (0.4, 0.5)), half_z_m=(0.36, 0.38), rows=True),
                      BoxGroup("block", (0, 4), half_xy_m=((0.3, 0.6), (0.25, 0.4)), half_z_m=(0.6, 1.0),
                               palette="muted", axis_aligned=True)),
               cylinders=(CylinderGroup("column", (0, 4), radius_m=(0.2, 0.35), top_m=(3.0, 3.1), rows=True),),
               ground="room", light=(0.3, 1.6), ambient=(0.15, 0.5), low_contrast_probability=0.35),
    FamilySpec("car_park", "low covered car park: parked cars and pillars in rows, dim light, 2.2-2.8 m mounts",
               size_m=((24.0, 45.0), (20.0, 40.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(2.2, 2.8), ceiling_probability=1.0, ceiling_height_m=(2.4, 3.0),
               interior_mount_probability=0.5,
               boxes=(BoxGroup("car", (4, 14), half_xy_m=((1.9, 2.3), (0.85, 1.0)), half_z_m=(0.65, 0.8), rows=True),
                      _VANS),
               cylinders=(CylinderGroup("column", (4, 12), radius_m=(0.2, 0.4), top_m=(3.1, 3.2), rows=True,
                                        palette="muted"),),
               ground="street", light=(0.15, 1.0), ambient=(0.05, 0.3), low_contrast_probability=0.3),
    FamilySpec("platform", "platform under a canopy: a row of columns, a stopped train, benches, signs",
               size_m=((40.0, 70.0), (8.0, 14.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(2.5, 5.0), clearance_m=1.0, ceiling_probability=1.0, ceiling_height_m=(3.5, 5.5),
               ceiling_cover=(0.5, 1.0), interior_mount_probability=0.5,
               boxes=(BoxGroup("train", (0, 1), half_xy_m=((15.0, 30.0), (1.4, 1.6)), half_z_m=(1.8, 2.1),
                               axis_aligned=True, palette="bright"),
                      BoxGroup("bench", (0, 6), half_xy_m=((0.7, 1.0), (0.25, 0.35)), half_z_m=(0.22, 0.3),
                               rows=True)),
               cylinders=(CylinderGroup("column", (4, 12), radius_m=(0.15, 0.3), top_m=(5.6, 5.8), rows=True),
                          CylinderGroup("sign", (0, 4), radius_m=(0.3, 0.5), top_m=(1.8, 2.4), palette="bright")),
               ground="room", light=(0.3, 2.5), ambient=(0.1, 0.5), low_contrast_probability=0.2),
    FamilySpec("shop_floor", "shop floor: 0.9-1.1 m counters, shelving in rows, a 2.6-3.4 m ceiling, mounts 2.2-3.2 m",
               size_m=((14.0, 30.0), (10.0, 22.0)), wall_probability=1.0, wall_height_m=(2.9, 3.8),
               camera_height_m=(2.2, 3.2), clearance_m=1.0, ceiling_probability=0.9, ceiling_height_m=(2.6, 3.4),
               interior_mount_probability=0.2,
               boxes=(BoxGroup("rack", (4, 10), half_xy_m=((1.0, 3.0), (0.3, 0.45)), half_z_m=(0.7, 1.0), rows=True),
                      BoxGroup("counter", (1, 3), half_xy_m=((0.8, 2.0), (0.35, 0.5)), half_z_m=(0.45, 0.55),
                               axis_aligned=True),
                      BoxGroup("block", (0, 4), half_xy_m=((0.3, 0.6), (0.3, 0.6)), half_z_m=(0.3, 0.6))),
               cylinders=(CylinderGroup("column", (0, 4), radius_m=(0.15, 0.35), top_m=(3.8, 3.9), rows=True),
                          MANNEQUINS),
               ground="room", light=(0.2, 1.8), ambient=(0.06, 0.5), low_contrast_probability=0.35),
    FamilySpec("hedge_park", "park at dusk: 0.8-1.6 m hedges in rows, benches, lamps, trees, pole mounts 2.2-10 m",
               size_m=((24.0, 45.0), (24.0, 45.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(2.2, 10.0), interior_mount_probability=0.4,
               boxes=(BoxGroup("hedge", (4, 12), half_xy_m=((1.5, 5.0), (0.3, 0.6)), half_z_m=(0.4, 0.8), rows=True,
                               palette="dark"),
                      BoxGroup("bench", (0, 6), half_xy_m=((0.7, 1.0), (0.25, 0.35)), half_z_m=(0.22, 0.3))),
               cylinders=(CylinderGroup("lamp", (2, 6), radius_m=(0.06, 0.12), top_m=(3.5, 5.5), palette="dark"),
                          CylinderGroup("trunk", (2, 10), radius_m=(0.12, 0.3), top_m=(3.0, 6.0)),
                          CylinderGroup("canopy", (0, 4), radius_m=(1.5, 3.0), top_m=(5.0, 8.0), bottom_m=(2.6, 3.5))),
               ground="grass", light=(0.15, 1.5), ambient=(0.04, 0.3), sun_elevation_deg=(2.0, 25.0),
               low_contrast_probability=0.35),
    FamilySpec("rack_hall", "indoor hall: long tall racks in rows, high corner mounts 6-12 m",
               size_m=((24.0, 50.0), (18.0, 40.0)), wall_probability=1.0, wall_height_m=(8.0, 14.0),
               camera_height_m=(6.0, 12.0),
               boxes=(BoxGroup("rack", (4, 12), half_xy_m=((3.0, 10.0), (0.4, 0.7)), half_z_m=(1.5, 3.0),
                               palette="muted", rows=True),),
               cylinders=(CylinderGroup("pillar", (0, 6), radius_m=(0.2, 0.5), top_m=(8.0, 14.0), palette="muted"),),
               ground="room", light=(0.3, 2.0), ambient=(0.15, 0.5), low_contrast_probability=0.2),
    FamilySpec("container_yard", "container yard: stacks of containers in rows, high pole mounts 6-12 m, low sun",
               size_m=((30.0, 55.0), (25.0, 50.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(6.0, 12.0), clearance_m=2.0, interior_mount_probability=0.5,
               boxes=(BoxGroup("container", (4, 14), half_xy_m=((3.0, 6.0), (1.2, 1.25)), half_z_m=(1.3, 2.6),
                               rows=True),),
               cylinders=(CylinderGroup("lamp", (1, 4), radius_m=(0.08, 0.15), top_m=(8.0, 12.0), palette="dark"),),
               ground="street", light=(0.6, 3.0), ambient=(0.1, 0.6), sun_elevation_deg=(5.0, 60.0),
               low_contrast_probability=0.2),
    FamilySpec("wood", "wood: dense trunks, bushes, crowns overhead, low evening sun, pole mounts 2.5-7 m",
               size_m=((20.0, 40.0), (20.0, 40.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(2.5, 7.0), interior_mount_probability=0.4,
               boxes=(BoxGroup("hedge", (2, 10), half_xy_m=((0.4, 1.5), (0.4, 1.0)), half_z_m=(0.4, 0.75),
                               palette="dark"),),
               cylinders=(CylinderGroup("trunk", (12, 30), radius_m=(0.1, 0.35), top_m=(4.0, 9.0)),
                          CylinderGroup("canopy", (2, 6), radius_m=(1.5, 3.0), top_m=(6.0, 9.0), bottom_m=(3.0, 4.0))),
               ground="grass", light=(0.4, 1.5), ambient=(0.1, 0.4), sun_elevation_deg=(3.0, 20.0),
               low_contrast_probability=0.4),
)}
"""Every wide generator by name (also in :data:`~pamc_torchrl.world.families.FAMILIES`)."""

WIDE_TRAINING: tuple[str, ...] = ("low_room", "open_lot", "tall_rows")
"""Wide generators that training may draw (the ``families_wide`` mix)."""
VALIDATION_GENERATORS: tuple[str, ...] = ("office", "car_park")
"""Wide generators no training mix draws, where choices may be made: the failure finder's first atlas read them
(they showed the gate failing under ceilings, partitions and parked cars), so they can no longer test anything."""
HELD_OUT: tuple[str, ...] = ("shop_floor", "hedge_park", "platform", "rack_hall", "container_yard", "wood")
"""Wide generators no training mix draws and nothing is chosen on: the fresh-draw test block."""
WIDE_TRAINING_MIX: tuple[str, ...] = (*TRAINING_FAMILIES, *WIDE_TRAINING)
"""The ``families_wide`` mix: the training families and the wide training generators, uniformly."""

for _spec in GENERATORS.values():
    FAMILIES[_spec.name] = _spec
    register_scenario(Scenario(_spec.name, True, partial(sample_family, _spec), _spec.description))
register_scenario(Scenario("families_wide", True, partial(sample_mixture, WIDE_TRAINING_MIX),
                           "the wide training mix: hall, square, street, low_room, open_lot or tall_rows"))
del _spec

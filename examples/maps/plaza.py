"""Maps in Python: a module that registers its maps (and kinds) when imported.

    python recipes/evaluate.py scenario_modules=[examples/maps/plaza.py] scenario=plaza
    python recipes/evaluate.py env=sapien policy=ours scenario_modules=[examples/maps/plaza.py] scenario=plaza

A module name works as well as a path (``scenario_modules=[my_pkg.maps]``) when it is importable
from the working directory or the environment.
"""

from pamc_torchrl.world import Box, CameraRing, Cylinder, Light, LightSchedule, MapSpec, ObstacleKind, Person
from pamc_torchrl.world import register_obstacle_kind

# A kind with its own look: every kiosk wears stripes, whatever its texture field says.
register_obstacle_kind(ObstacleKind("kiosk", pattern="stripes", tile_m=(0.5, 0.8),
                                    description="a market stall"), replace=True)

PLAZA = MapSpec(
    name="plaza",
    description="example map: an open square with kiosks, a fountain and statues",
    bounds_m=(-15.0, 15.0, -15.0, 15.0),
    cameras=CameraRing(height_m=6.0, inset_m=0.8, phase=0.125),  # any number of cameras, evenly around
    boxes=(
        Box(-6.0, 6.0, (1.2, 1.0, 1.3), kind="kiosk", color=(0.9, 0.3, 0.2)),
        Box(6.0, -6.0, (1.2, 1.0, 1.3), yaw_rad=0.5, kind="kiosk", color=(0.2, 0.5, 0.9)),
        Box(7.0, 7.0, (0.4, 0.4, 0.9), kind="block", color=(0.85, 0.8, 0.7), texture="noise"),  # a statue's plinth
    ),
    cylinders=(
        Cylinder(0.0, 0.0, 2.5, z_top_m=0.8, kind="planter", color=(0.6, 0.6, 0.62), texture="noise"),  # fountain
        Cylinder(7.0, 7.0, 0.25, z_top_m=2.6, z_bottom_m=1.8, kind="pillar", color=(0.8, 0.75, 0.6)),   # statue
        *(Cylinder(x, y, 0.1, z_top_m=4.0, kind="lamp", color=(0.15, 0.15, 0.15)) for x, y in ((-10, -10), (10, 10))),
    ),
    route=((-11.0, -11.0), (11.0, -11.0), (11.0, 0.0), (4.0, 3.5), (-4.0, 3.5), (-4.0, 10.0), (-11.0, 11.0)),
    ground_kind="street",
    ground_color=(0.6, 0.55, 0.5),
    ground_texture="checker",
    wall_color=(0.55, 0.7, 0.95),
    light=Light(direction=(-0.4, -0.3, -0.87), color=(3.5, 3.3, 3.0), ambient=(0.3, 0.3, 0.35),
                schedule=LightSchedule(dip=0.4, period_s=20.0)),
    person=Person(shirt_color=(0.95, 0.85, 0.2), trousers_color=(0.2, 0.2, 0.25)),
)
PLAZA.register(replace=True)

"""Pure, batched torch world of the tracking task: the single source of truth for both envs."""

from pamc_torchrl.world.camera import camera_rotation, focal_lengths_px, pixel_directions, project_points
from pamc_torchrl.world.geometry import angle_error_deg, direction_angles_deg, wrap_deg
from pamc_torchrl.world.looks import (
    GROUND_KINDS,
    OBSTACLE_KINDS,
    TEXTURE_PATTERNS,
    GroundKind,
    LightSchedule,
    ObstacleKind,
    register_ground_kind,
    register_obstacle_kind,
)
from pamc_torchrl.world.reward import RewardConfig, tracking_reward
from pamc_torchrl.world.rig import ACTION_NAMES, NUM_ACTIONS, RigConfig, apply_actions
from pamc_torchrl.world.scenarios import SCENARIOS, Layout, Scenario, register_scenario
from pamc_torchrl.world.maps import (
    Box,
    CameraMount,
    CameraRing,
    Cylinder,
    Light,
    MapSpec,
    Person,
    check_scenario,
    get_scenario,
    import_scenario_modules,
    load_map,
    resolve_scenario,
)
from pamc_torchrl.world import fixed_maps  # noqa: F401  (registers garden and urban_city)
from pamc_torchrl.world import families  # noqa: F401  (registers the families and the training mix)
from pamc_torchrl.world import generators  # noqa: F401  (registers the wide generators and families_wide)
from pamc_torchrl.world.simulation import POSE_FIELDS, Measurement, TrackingWorld, WorldConfig, WorldState
from pamc_torchrl.world.target import TargetConfig, TargetState

__all__ = [
    "ACTION_NAMES", "NUM_ACTIONS", "POSE_FIELDS", "SCENARIOS", "OBSTACLE_KINDS", "GROUND_KINDS", "TEXTURE_PATTERNS",
    "Layout", "Measurement", "RewardConfig", "RigConfig", "Scenario", "TargetConfig", "TargetState",
    "TrackingWorld", "WorldConfig", "WorldState",
    "MapSpec", "Box", "Cylinder", "CameraMount", "CameraRing", "Light", "Person", "LightSchedule",
    "ObstacleKind", "GroundKind", "register_obstacle_kind", "register_ground_kind",
    "load_map", "check_scenario", "import_scenario_modules",
    "angle_error_deg", "apply_actions", "direction_angles_deg", "get_scenario", "register_scenario", "resolve_scenario",
    "tracking_reward", "wrap_deg", "camera_rotation", "focal_lengths_px", "project_points", "pixel_directions",
]

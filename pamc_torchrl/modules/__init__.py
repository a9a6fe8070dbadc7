"""TensorDict modules of the camera network, reusable in any TorchRL project.

The switchers and their gates (what each reads, writes and how it is trained): :mod:`pamc_torchrl.modules.switchers`.
"""

from pamc_torchrl.modules.oracle import VirtualTracker, greedy_actions
from pamc_torchrl.modules.baselines import HoldStill, RandomActions, TriangulationController, triangulate_poses, triangulate_rays
from pamc_torchrl.modules.policy import POSE_SIDE, VISION_SIDE, SwitchGatedPolicy, make_phase1_policy
from pamc_torchrl.modules.pose import PoseController, PoseControllerConfig, PoseNet, make_pose_actor, pose_features
from pamc_torchrl.modules.switchers import (
    ConsensusGate,
    CropSwitcher,
    EnsembleSwitcher,
    ExposedSwitcher,
    FalseSeeingSwitcher,
    GroundTruthSwitcher,
    HysteresisGate,
    LearnedSwitcher,
    MaskSwitcher,
    OnsetGate,
    RandomSwitcher,
    ReacquireGate,
    StillViewGate,
    SwitcherGate,
    changed_share,
    consensus_disagreement_deg,
    switcher_from_config,
)
from pamc_torchrl.modules.vision import VisionController, VisionControllerConfig, VisionNet, make_vision_actor

__all__ = [
    "VirtualTracker", "greedy_actions",
    "HoldStill", "RandomActions", "TriangulationController", "triangulate_poses", "triangulate_rays",
    "POSE_SIDE", "VISION_SIDE", "SwitchGatedPolicy", "make_phase1_policy",
    "PoseController", "PoseControllerConfig", "PoseNet", "make_pose_actor", "pose_features",
    "RandomSwitcher", "GroundTruthSwitcher", "FalseSeeingSwitcher",
    "LearnedSwitcher", "CropSwitcher", "MaskSwitcher", "EnsembleSwitcher", "switcher_from_config",
    "ExposedSwitcher", "SwitcherGate", "HysteresisGate", "ReacquireGate",
    "StillViewGate", "changed_share", "OnsetGate", "ConsensusGate",
    "consensus_disagreement_deg",
    "VisionController", "VisionControllerConfig", "VisionNet", "make_vision_actor",
]

from pamc_torchrl.modules.two_stage import (  # noqa: E402
    TRACKER_NAMES, FirstFrameBoxes, HeuristicControllerConfig, TwoStageTracker, heuristic_actions,
)

__all__ += ["TRACKER_NAMES", "FirstFrameBoxes", "HeuristicControllerConfig", "TwoStageTracker", "heuristic_actions"]

from pamc_torchrl.modules.memory import LastSeenMemory  # noqa: E402
from pamc_torchrl.modules.motion_cue import MotionCue  # noqa: E402

__all__ += ["LastSeenMemory", "MotionCue"]

from pamc_torchrl.modules.ablations import MultiViewHead, PoseFusionHead, make_ablation_head  # noqa: E402

__all__ += ["MultiViewHead", "PoseFusionHead", "make_ablation_head"]

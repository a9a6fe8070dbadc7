"""LossModules of the camera network: the gated A2C / PPO objectives, the switcher's BCE, imitation, the pull toward
a reference policy, the pose controller's auxiliary loss."""

import warnings
from typing import Any

from pamc_torchrl.objectives.gated_a2c import GatedA2CLoss, VisionA2CLoss
from pamc_torchrl.objectives.gated_ppo import GatedPPOLoss
from pamc_torchrl.objectives.imitation import ImitationLoss
from pamc_torchrl.objectives.loss_mask import ControllerMask
from pamc_torchrl.objectives.reference_policy import ReferencePolicyLoss
from pamc_torchrl.objectives.switcher_loss import MaskSwitcherLoss, SwitcherLoss, balanced_class_weights
from pamc_torchrl.objectives.target_estimate import TargetEstimateLoss

__all__ = ["GatedA2CLoss", "SwitcherLoss", "MaskSwitcherLoss", "balanced_class_weights", "TargetEstimateLoss", "ControllerMask", "GatedPPOLoss", "VisionA2CLoss",
           "ImitationLoss", "ReferencePolicyLoss"]


def __getattr__(name: str) -> Any:
    if name == "ControllerGate":  # its name until 0.9; "gate" now names the switchers' gates
        warnings.warn("ControllerGate is now ControllerMask (it writes a loss mask; the gates are "
                      "pamc_torchrl.modules.switchers.gates)", DeprecationWarning, stacklevel=2)
        return ControllerMask
    raise AttributeError(f"module 'pamc_torchrl.objectives' has no attribute {name!r}")

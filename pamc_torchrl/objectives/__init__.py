"""LossModules of the camera network: the gated A2C / PPO objectives, the switcher's BCE, imitation, the pose controller's auxiliary loss."""

from pamc_torchrl.objectives.gate import ControllerGate
from pamc_torchrl.objectives.gated_a2c import GatedA2CLoss, VisionA2CLoss
from pamc_torchrl.objectives.gated_ppo import GatedPPOLoss
from pamc_torchrl.objectives.imitation import ImitationLoss
from pamc_torchrl.objectives.switcher_loss import SwitcherLoss
from pamc_torchrl.objectives.target_estimate import TargetEstimateLoss

__all__ = ["GatedA2CLoss", "SwitcherLoss", "TargetEstimateLoss", "ControllerGate", "GatedPPOLoss", "VisionA2CLoss",
           "ImitationLoss"]

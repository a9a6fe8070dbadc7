"""LossModules of the camera network: the gated A2C objective and the switcher's BCE."""

from pamc_torchrl.objectives.gated_a2c import GatedA2CLoss
from pamc_torchrl.objectives.switcher_loss import SwitcherLoss

__all__ = ["GatedA2CLoss", "SwitcherLoss"]

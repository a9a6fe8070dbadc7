"""LossModules of the camera network: the gated A2C objective."""

from pamc_torchrl.objectives.gated_a2c import GatedA2CLoss

__all__ = ["GatedA2CLoss"]

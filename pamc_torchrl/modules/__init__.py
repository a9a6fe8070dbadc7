"""TensorDict modules of the camera network, reusable in any TorchRL project."""

from pamc_torchrl.modules.oracle import VirtualTracker, greedy_actions

__all__ = ["VirtualTracker", "greedy_actions"]

"""TorchRL environments of the camera network (see ``keys`` for the TensorDict contract)."""

from pamc_torchrl.envs import keys
from pamc_torchrl.envs.base import TrackingEnvBase
from pamc_torchrl.envs.pose_env import PoseTrackingEnv

__all__ = ["keys", "TrackingEnvBase", "PoseTrackingEnv", "SapienTrackingEnv"]


def __getattr__(name: str):
    # SAPIEN (and its Vulkan set-up) is imported only when the rendered env is asked for.
    if name == "SapienTrackingEnv":
        from pamc_torchrl.envs.sapien_env import SapienTrackingEnv

        return SapienTrackingEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

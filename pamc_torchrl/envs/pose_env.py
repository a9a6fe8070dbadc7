"""PoseTrackingEnv: the camera network without rendering, thousands of worlds at once."""

from __future__ import annotations

from pamc_torchrl.envs.base import TrackingEnvBase

__all__ = ["PoseTrackingEnv"]


class PoseTrackingEnv(TrackingEnvBase):
    """Numerical camera-network simulator (the paper's phase-1 environment).

    **Task**: ``num_cameras`` pan/tilt/zoom cameras per world follow one walking person;
    each camera picks one of 11 actions per step and is rewarded for keeping the person
    centred and suitably zoomed (``pamc_torchrl.world.reward``).
    **Randomizations**: on ``random_room`` the room, obstacles, camera mounts and the target's
    route and speed change every episode; test maps only change the target's start.
    **Success**: Mean Error (degrees) and Success Rate (target in the field of view), see
    :mod:`pamc_torchrl.evaluation`.

    Visibility comes from :mod:`pamc_torchrl.world.geometry`: the target is visible when its
    unoccluded silhouette covers more than 0.1 % of the image. There are no pixels.

    Args: see :class:`~pamc_torchrl.envs.base.TrackingEnvBase`; ``num_envs`` defaults to 1024.

    Examples:
        >>> from torchrl.envs.utils import check_env_specs
        >>> env = PoseTrackingEnv("garden", num_envs=8, num_cameras=4, seed=0)
        >>> check_env_specs(env)
        >>> td = env.rollout(10)
        >>> td["next", "agents", "reward"].shape
        torch.Size([8, 10, 4, 1])
    """

    def __init__(self, scenario="random_room", num_envs: int = 1024, **kwargs) -> None:
        super().__init__(scenario=scenario, num_envs=num_envs, **kwargs)

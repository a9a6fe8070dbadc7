"""VirtualTracker: the near-optimal camera controller that reads the ground truth.

It is the paper's phase-1 "virtual tracker" (the teacher of the cameras that see the
target) and the upper-bound row of every results table. It is *not* a learned policy: it
reads privileged ``gt_*`` keys.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict.nn import TensorDictModuleBase
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys
from pamc_torchrl.world.reward import RewardConfig
from pamc_torchrl.world.rig import ACTION_DIRECTIONS, RigConfig

__all__ = ["VirtualTracker", "greedy_actions"]


def greedy_actions(pose: torch.Tensor, error_deg: torch.Tensor, expected_zoom: torch.Tensor,
                   rig: RigConfig, reward: RewardConfig) -> torch.Tensor:
    """The action that minimises the reward's normalised error after one step.

    For every camera and each of the 11 actions the pitch/yaw/zoom error after the action is
    predicted (the target assumed still), scored as ``|d_pitch| / alpha_max + |d_yaw| /
    beta_max + |d_zoom| / xi_max`` (the reward's weights), and the best action is taken;
    ties go to the lower id, so "keep still" wins when nothing helps.

    Args:
        pose: ``(*batch, 6)`` camera pose (``POSE_FIELDS``).
        error_deg: ``(*batch, 2)`` signed pitch and yaw error ``target - camera``.
        expected_zoom: ``(*batch, 1)`` or ``(*batch,)`` zoom the reward asks for.
        rig: step sizes and limits.
        reward: the error weights.

    Returns:
        ``(*batch,)`` int64 action ids.
    """
    d = ACTION_DIRECTIONS.to(pose.device)  # (11, 3)
    pitch, zoom = pose[..., 3:4], pose[..., 5:6]
    new_pitch = (pitch + d[:, 0] * rig.pitch_step_deg / zoom).clamp(-rig.pitch_limit_deg, rig.pitch_limit_deg)
    pitch_err = error_deg[..., 0:1] - (new_pitch - pitch)
    yaw_err = error_deg[..., 1:2] - d[:, 1] * rig.yaw_step_deg / zoom
    new_zoom = (zoom + d[:, 2] * rig.zoom_step).clamp(*rig.zoom_range)
    zoom_err = new_zoom - expected_zoom.reshape(zoom.shape)
    cost = (pitch_err.abs() / reward.pitch_error_max_deg + yaw_err.abs() / reward.yaw_error_max_deg
            + zoom_err.abs() / reward.zoom_error_max)
    return cost.argmin(-1)


class VirtualTracker(TensorDictModuleBase):
    """TensorDict module writing the greedy ground-truth action of every camera.

    Args:
        rig: the camera rig the env uses (step sizes, limits).
        reward: the env's reward constants (error weights).
        in_keys: ``[pose, gt_error, gt_expected_zoom]`` keys.
        out_keys: ``[action]`` key.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> env = PoseTrackingEnv("garden", num_envs=4, seed=0)
        >>> oracle = VirtualTracker.from_env(env)
        >>> td = env.rollout(20, oracle)
    """

    def __init__(
        self,
        rig: RigConfig | None = None,
        reward: RewardConfig | None = None,
        in_keys: Sequence = (keys.POSE, keys.GT_ERROR, keys.GT_EXPECTED_ZOOM),
        out_keys: Sequence = (keys.ACTION,),
    ) -> None:
        super().__init__()
        self.rig = rig or RigConfig()
        self.reward = reward or RewardConfig()
        self.in_keys = list(in_keys)
        self.out_keys = list(out_keys)
        if len(self.in_keys) != 3 or len(self.out_keys) != 1:
            raise ValueError(f"VirtualTracker needs 3 in_keys (pose, gt_error, gt_expected_zoom) and 1 out_key, "
                             f"got in_keys={self.in_keys}, out_keys={self.out_keys}")

    @classmethod
    def from_env(cls, env, **kwargs) -> "VirtualTracker":
        """A tracker using ``env.config``'s rig and reward constants."""
        return cls(rig=env.config.rig, reward=env.config.reward, **kwargs)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        pose, error, zoom = (tensordict.get(k) for k in self.in_keys)
        tensordict.set(self.out_keys[0], greedy_actions(pose, error, zoom, self.rig, self.reward))
        return tensordict

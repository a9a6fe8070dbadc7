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
from pamc_torchrl.world.rig import RigConfig

__all__ = ["VirtualTracker", "greedy_actions"]


def greedy_actions(pose: torch.Tensor, error_deg: torch.Tensor, expected_zoom: torch.Tensor,
                   rig: RigConfig, reward: RewardConfig) -> torch.Tensor:
    """The action that minimises the reward's normalised error after one step.

    For every camera and each of the 11 actions the pitch/yaw/zoom error after the action is
    predicted (the target assumed still), scored as ``|d_pitch| / alpha_max + |d_yaw| /
    beta_max + |d_zoom| / xi_max`` (the reward's weights), and the best action is taken;
    ties go to the lower id, so "keep still" wins when nothing helps.

    The score is a sum of one term per axis and the nine turns are every (pitch, yaw)
    pair of {-1, 0, +1} steps, so the best turn is the best pitch step with the best yaw
    step; it is then compared with the two zoom actions. That needs nine ``(*batch,)``
    terms instead of an ``(*batch, 11)`` table (several times faster at thousands of worlds)
    and gives the same ids as scoring all 11 actions (``tests/modules/test_oracle.py``).

    Args:
        pose: ``(*batch, 6)`` camera pose (``POSE_FIELDS``).
        error_deg: ``(*batch, 2)`` signed pitch and yaw error ``target - camera``.
        expected_zoom: ``(*batch, 1)`` or ``(*batch,)`` zoom the reward asks for.
        rig: step sizes and limits.
        reward: the error weights.

    Returns:
        ``(*batch,)`` int64 action ids.
    """
    pitch, zoom = pose[..., 3], pose[..., 5]
    pitch_error, yaw_error = error_deg[..., 0], error_deg[..., 1]
    expected = expected_zoom.reshape(zoom.shape)
    pitch_step, yaw_step = rig.pitch_step_deg / zoom, rig.yaw_step_deg / zoom
    limit = rig.pitch_limit_deg

    def pitch_cost(sign: float) -> torch.Tensor:
        moved = (pitch + sign * pitch_step).clamp(-limit, limit) - pitch if sign else 0.0
        return (pitch_error - moved).abs() / reward.pitch_error_max_deg

    def yaw_cost(sign: float) -> torch.Tensor:
        return (yaw_error - sign * yaw_step).abs() / reward.yaw_error_max_deg

    def zoom_cost(sign: float) -> torch.Tensor:
        return ((zoom + sign * rig.zoom_step).clamp(*rig.zoom_range) - expected).abs() / reward.zoom_error_max

    # Per axis the preference on ties is still, then +1 (up / left), then -1, which is the
    # order of the ids. Choices are computed as 0/1 floats: torch.where with scalars and
    # integer indexing are ~10x slower than float arithmetic on CPU.
    p0, p_up, p_down = pitch_cost(0.0), pitch_cost(1.0), pitch_cost(-1.0)
    y0, y_left, y_right = yaw_cost(0.0), yaw_cost(1.0), yaw_cost(-1.0)
    p_best = torch.minimum(p0, torch.minimum(p_up, p_down))
    y_best = torch.minimum(y0, torch.minimum(y_left, y_right))
    p_moves, y_moves = (p0 > p_best).float(), (y0 > y_best).float()
    p = p_moves * (1 + (p_up > p_best).float())  # 0 still, 1 up, 2 down
    y = y_moves * (1 + (y_left > y_best).float())  # 0 still, 1 left, 2 right
    # ids: (0, y) -> y; (p, 0) -> p + 2; (p, y) -> 2 p + y + 2 (see ACTION_NAMES)
    turn = y + p_moves * (2 + p + y_moves * p)
    still = p0 + y0
    turn_cost = p_best + y_best + zoom_cost(0.0)
    zoom_in, zoom_out = still + zoom_cost(1.0), still + zoom_cost(-1.0)
    zoom_id = 9 + (zoom_in > zoom_out).float()
    zooms = (turn_cost > torch.minimum(zoom_in, zoom_out)).float()
    return (turn + zooms * (zoom_id - turn)).long()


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

"""One world's step of a rollout as plain numpy: what the recorder and the video draw.

Reading the TensorDict keys happens here once; :class:`~pamc_torchrl.viz.RerunRecorder` and
:class:`~pamc_torchrl.viz.MosaicVideoWriter` only consume :class:`StepFrame`.

Convention: frame ``t`` of a rollout shows the observation the policy acted on at step ``t``
(camera poses, images, errors, visibility), the decision taken on it (action, acting controller,
switcher output) and the reward that decision earned (``("next", "agents", "reward")``).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import torch
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.metrics import valid_step_mask

__all__ = ["StepFrame", "step_frame", "rollout_frames", "episode_length"]


@dataclass
class StepFrame:
    """One world at one step, every camera. Arrays are numpy, ``N`` = number of cameras.

    Attributes:
        step: index of the step in the episode.
        pose: ``(N, 6)`` ``x_m, y_m, z_m, pitch_deg, yaw_deg, zoom``.
        error_deg: ``(N, 2)`` signed pitch and yaw error ``target - camera``.
        visible: ``(N,)`` bool, the target is seen (``gt_visible``).
        in_view: ``(N,)`` bool, the target is inside the field of view (``gt_in_view``).
        target_position_m: ``(3,)`` the target's feet.
        pixels: ``(N, H, W, 3)`` uint8 RGB images, or ``None`` (pose env).
        reward: ``(N,)`` reward of the step's action, or ``None`` (no ``"next"`` entry).
        controller: ``(N,)`` int acting controller (1 vision, 0 pose), or ``None``.
        switch_prob: ``(N,)`` learned switcher's probability of "visible", or ``None``.
        switch_label: ``(N,)`` switcher label ``g``, or ``None``.
        action: ``(N,)`` int executed action ids, or ``None``.
    """

    step: int
    pose: np.ndarray
    error_deg: np.ndarray
    visible: np.ndarray
    in_view: np.ndarray
    target_position_m: np.ndarray
    pixels: np.ndarray | None = None
    reward: np.ndarray | None = None
    controller: np.ndarray | None = None
    switch_prob: np.ndarray | None = None
    switch_label: np.ndarray | None = None
    action: np.ndarray | None = None

    @property
    def num_cameras(self) -> int:
        return int(self.pose.shape[0])

    @property
    def abs_error_deg(self) -> np.ndarray:
        """``(N,)`` the paper's per-step error ``(|d_pitch| + |d_yaw|) / 2``."""
        return np.abs(self.error_deg).mean(-1)


def _array(td: TensorDictBase, key, world: int | None, dtype=None) -> np.ndarray | None:
    value = td.get(key, None)
    if value is None:
        return None
    if world is not None:
        value = value[world]
    value = value.detach().cpu()
    return value.numpy() if dtype is None else value.numpy().astype(dtype)


def _per_camera(td: TensorDictBase, key, world: int | None, dtype=None) -> np.ndarray | None:
    """``(N, 1)`` / ``(N,)`` entries as ``(N,)``."""
    value = _array(td, key, world, dtype)
    return None if value is None else value.reshape(value.shape[0], -1)[:, 0]


def step_frame(td: TensorDictBase, world: int | None = 0, step: int = 0) -> StepFrame:
    """The :class:`StepFrame` of one world in a one-step TensorDict.

    Args:
        td: a step of a tracking env: batch ``(B,)`` (``env.step`` output, a rollout slice
            ``rollout[:, t]``) or ``()`` (one world); observations at the root, the reward in
            ``"next"`` when present.
        world: which world of a batched ``td``; ``None`` when ``td`` is unbatched.
        step: the step index stored in the frame.

    Raises:
        KeyError: ``td`` lacks a tracking env's ground-truth keys (pose, gt_error...).

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> env = PoseTrackingEnv("garden", num_envs=2, seed=0)
        >>> step_frame(env.reset(), world=1).pose.shape
        (4, 6)
    """
    if world is not None and td.batch_dims == 0:
        world = None
    required = (keys.POSE, keys.GT_ERROR, keys.GT_VISIBLE, keys.GT_IN_VIEW, keys.GT_TARGET_POSITION)
    missing = [k for k in required if td.get(k, None) is None]
    if missing:
        raise KeyError(f"the tensordict lacks {missing}; expected the output of a pamc_torchrl tracking env")
    pixels = _array(td, keys.PIXELS, world)
    reward = None
    if "next" in td.keys():
        reward = _per_camera(td.get("next"), keys.REWARD, world, np.float32)
    return StepFrame(
        step=int(step),
        pose=_array(td, keys.POSE, world, np.float64),
        error_deg=_array(td, keys.GT_ERROR, world, np.float64),
        visible=_per_camera(td, keys.GT_VISIBLE, world, bool),
        in_view=_per_camera(td, keys.GT_IN_VIEW, world, bool),
        target_position_m=_array(td, keys.GT_TARGET_POSITION, world, np.float64),
        pixels=None if pixels is None else np.ascontiguousarray(pixels),  # the env's (N, H, W, 3)
        reward=reward,
        controller=_array(td, keys.CONTROLLER, world, np.int64),
        switch_prob=_per_camera(td, keys.SWITCH_PROB, world, np.float32),
        switch_label=_per_camera(td, keys.SWITCH_LABEL, world, np.float32),
        action=_array(td, keys.ACTION, world, np.int64),
    )


def episode_length(rollout: TensorDictBase, world: int | None = 0) -> int:
    """Steps of the first episode of ``world`` in a ``(B, T)`` (or ``(T,)``) rollout."""
    done = rollout.get(("next", keys.DONE))
    if rollout.batch_dims == 1:
        done = done[None]
        world = 0
    return int(valid_step_mask(done[world: world + 1])[0].sum())


def rollout_frames(rollout: TensorDictBase, world: int | None = 0) -> Iterator[StepFrame]:
    """The frames of the first episode of one world of a rollout.

    Args:
        rollout: ``env.rollout`` / collector output, batch ``(B, T)``, or ``(T,)`` for one world.
        world: which world (ignored for a ``(T,)`` rollout).

    Yields:
        One :class:`StepFrame` per step up to and including the world's first ``done``.
    """
    if rollout.batch_dims not in (1, 2):
        raise ValueError(f"expected a rollout with batch (B, T) or (T,), got {tuple(rollout.batch_size)}")
    steps = episode_length(rollout, world)
    per_world = rollout if rollout.batch_dims == 1 else rollout[world]
    with torch.no_grad():
        for t in range(steps):
            yield step_frame(per_world[t], world=None, step=t)

"""Statistics of a phase-1 training batch (the evaluation's rollouts: :mod:`pamc_torchrl.evaluation.rollouts`)."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.policy import POSE_SIDE, SwitchGatedPolicy

__all__ = ["batch_statistics"]


def _masked_mean(value: torch.Tensor, mask: torch.Tensor) -> float:
    count = mask.sum()
    return float((value * mask).sum() / count) if count > 0 else float("nan")


@torch.no_grad()
def batch_statistics(data: TensorDictBase, policy: SwitchGatedPolicy | None = None) -> dict[str, float]:
    """Training-batch figures of a ``(B, T)`` collected rollout.

    Returns:
        ``reward_pose`` / ``error_pose_deg`` / ``in_view_pose``: mean reward, Mean Error and
        Success Rate over the pose-controlled camera-steps; ``reward_all``: over every camera;
        ``episodes_done``: episodes that ended in the batch.
    """
    controller_key = policy.controller_key if policy is not None else keys.CONTROLLER
    pose = (data.get(controller_key) == POSE_SIDE).float()
    nxt = data.get("next")
    reward = nxt.get(keys.REWARD).squeeze(-1)
    error = nxt.get(keys.GT_ERROR).abs().mean(-1)
    in_view = nxt.get(keys.GT_IN_VIEW).squeeze(-1).float()
    return {
        "reward_pose": _masked_mean(reward, pose),
        "error_pose_deg": _masked_mean(error, pose),
        "in_view_pose": _masked_mean(in_view, pose),
        "reward_all": float(reward.mean()),
        "episodes_done": float(nxt.get("done").sum()),
    }

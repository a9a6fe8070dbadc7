"""Heads of the paper's ablations (section "Ablative Analysis") on top of the vision features.

All of them read ``psi``, the per-camera output of the vision controller's CNN + LSTM
(``("agents", "vision_features")``, ``(*batch, N, F)``, see
:class:`~pamc_torchrl.modules.vision.VisionController`), and write 11-way action logits and a
value per camera; there is no switcher:

* SV (single view) is the vision controller itself (its own action head on its own ``psi``);
* :class:`MultiViewHead` (MV): all cameras' ``psi`` fused by a one-layer bidirectional GRU that
  runs across the cameras of the group; each camera's GRU output feeds its heads;
* :class:`PoseFusionHead` (SV+P): a camera's own ``psi`` plus the poses of the group encoded by a
  one-layer Bi-GRU across the cameras, fused by one fully connected layer.

A vision controller takes one of these heads with ``VisionControllerConfig(head="mv" | "sv_p")``
(the head then replaces the per-camera action and value heads); ``recipes/train_vision.py
model.head=mv init_checkpoint=...`` trains it and ``recipes/evaluate.py policy=mv`` evaluates it
with vision on every camera.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict.nn import TensorDictModule
from torch import nn

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.pose import POSE_FEATURE_NAMES, pose_features
from pamc_torchrl.world.rig import NUM_ACTIONS

__all__ = ["MultiViewHead", "PoseFusionHead", "make_ablation_head", "ABLATION_HEADS", "POSE_FEATURE_SIZE"]

GRU_HIDDEN_SIZE = 128
"""Bi-GRU hidden size per direction (the authors' pose encoder)."""
FUSION_SIZE = 256
"""Width of SV+P's fusion layer."""
POSE_FEATURE_SIZE = len(POSE_FEATURE_NAMES) - 1
"""Per-camera pose features of :func:`~pamc_torchrl.modules.pose.pose_features` without the label."""


def _across_cameras(gru: nn.GRU, x: torch.Tensor) -> torch.Tensor:
    """Runs ``gru`` over the camera dimension of ``(*batch, N, F)``; returns ``(*batch, N, 2H)``."""
    lead, n = x.shape[:-2], x.shape[-2]
    out, _ = gru(x.reshape(-1, n, x.shape[-1]))
    return out.reshape(*lead, n, out.shape[-1])


class MultiViewHead(nn.Module):
    """MV: every camera's vision features fused by a one-layer Bi-GRU across the cameras.

    Args:
        feature_size: size ``F`` of ``psi``.
        hidden_size: GRU hidden size per direction.
        num_actions: size of the action head.

    Examples:
        >>> head = MultiViewHead(256)
        >>> logits, value = head(torch.zeros(5, 4, 256))
        >>> logits.shape, value.shape
        (torch.Size([5, 4, 11]), torch.Size([5, 4, 1]))
    """

    def __init__(self, feature_size: int, hidden_size: int = GRU_HIDDEN_SIZE, num_actions: int = NUM_ACTIONS) -> None:
        super().__init__()
        self.gru = nn.GRU(feature_size, hidden_size, num_layers=1, batch_first=True, bidirectional=True)
        self.actor = nn.Linear(2 * hidden_size, num_actions)
        self.critic = nn.Linear(2 * hidden_size, 1)

    def forward(self, psi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``(*batch, N, F)`` features -> ``(*batch, N, A)`` logits and ``(*batch, N, 1)`` values."""
        fused = _across_cameras(self.gru, psi)
        return self.actor(fused), self.critic(fused)


class PoseFusionHead(nn.Module):
    """SV+P: own vision features + the group's poses (Bi-GRU across cameras), fused by an FC layer.

    Args:
        feature_size: size ``F`` of ``psi``.
        hidden_size: GRU hidden size per direction.
        fusion_size: width of the fully connected fusion layer.
        num_actions: size of the action head.

    Examples:
        >>> head = PoseFusionHead(256)
        >>> pose = torch.tensor([[[5.0, 0, 3, 0, 180, 1], [-5.0, 0, 3, 0, 0, 1]]])
        >>> logits, value = head(torch.zeros(1, 2, 256), pose)
        >>> logits.shape, value.shape
        (torch.Size([1, 2, 11]), torch.Size([1, 2, 1]))
    """

    def __init__(self, feature_size: int, hidden_size: int = GRU_HIDDEN_SIZE, fusion_size: int = FUSION_SIZE,
                 num_actions: int = NUM_ACTIONS) -> None:
        super().__init__()
        self.gru = nn.GRU(POSE_FEATURE_SIZE, hidden_size, num_layers=1, batch_first=True, bidirectional=True)
        self.fusion = nn.Sequential(nn.Linear(feature_size + 2 * hidden_size, fusion_size), nn.ReLU())
        self.actor = nn.Linear(fusion_size, num_actions)
        self.critic = nn.Linear(fusion_size, 1)

    def forward(self, psi: torch.Tensor, pose: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``(*batch, N, F)`` features and ``(*batch, N, 6)`` poses -> logits and values per camera."""
        # No switcher, so no label: the label column of the pose features is dropped.
        features = pose_features(pose, torch.zeros_like(pose[..., :1]))[..., 1:]
        encoded = _across_cameras(self.gru, features)
        fused = self.fusion(torch.cat([psi, encoded], dim=-1))
        return self.actor(fused), self.critic(fused)


ABLATION_HEADS: dict[str, type[nn.Module]] = {"mv": MultiViewHead, "sv_p": PoseFusionHead}
"""``policy=`` name -> head class."""


def make_ablation_head(name: str, feature_size: int, in_keys: Sequence | None = None,
                       out_keys: Sequence = (keys.VISION_LOGITS, keys.VISION_STATE_VALUE)) -> TensorDictModule:
    """The head ``name`` (``mv`` or ``sv_p``) as a TensorDictModule over the group's keys.

    Args:
        name: one of :data:`ABLATION_HEADS`.
        feature_size: size of ``psi``.
        in_keys: default ``[vision_features]`` for MV, ``[vision_features, pose]`` for SV+P.
        out_keys: logits and value.

    Examples:
        >>> from tensordict import TensorDict
        >>> td = TensorDict({keys.VISION_FEATURES: torch.zeros(3, 4, 64), keys.POSE: torch.ones(3, 4, 6)}, [3])
        >>> make_ablation_head("sv_p", 64)(td)[keys.VISION_LOGITS].shape
        torch.Size([3, 4, 11])
    """
    if name not in ABLATION_HEADS:
        raise ValueError(f"ablation {name!r} has no head here; valid: {tuple(ABLATION_HEADS)} (SV is the vision "
                         f"controller itself)")
    default_in = [keys.VISION_FEATURES] if name == "mv" else [keys.VISION_FEATURES, keys.POSE]
    return TensorDictModule(ABLATION_HEADS[name](feature_size), in_keys=list(in_keys or default_in),
                            out_keys=list(out_keys))

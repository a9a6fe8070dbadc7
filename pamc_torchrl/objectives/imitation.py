"""ImitationLoss: cross-entropy of a controller's logits to a teacher's action (DAgger's objective)."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.utils import NestedKey
from torchrl.objectives import LossModule

from pamc_torchrl.envs import keys

__all__ = ["ImitationLoss"]


class ImitationLoss(LossModule):
    """Cross-entropy of the vision logits to the VirtualTracker's action, on visible camera-steps.

    Reads logits already computed with gradients (the caller ran the vision controller over
    the batch) and the label ``("agents", "oracle_action")`` written by :class:`DAggerPolicy`.
    Only camera-steps where the target is visible count by default: elsewhere the image holds no
    information about where the target is, and the pose controller drives those cameras.

    The oracle's labels are dominated by "keep still" once a camera is centred on the target, and
    a plain cross-entropy then first learns that prior (its argmax is "keep still" everywhere);
    ``class_weighting="balanced"`` weights each counted camera-step by the inverse frequency of
    its label in the batch (every present action counts equally), which makes the rarer, informative
    corrections count from the start.

    Args:
        only_visible: count only camera-steps with ``gt_visible`` (else all).
        coeff: factor of ``loss_imitation``.
        class_weighting: ``"none"`` or ``"balanced"``.

    Returns (``forward``): ``loss_imitation`` and the detached ``imitation_accuracy``
    (argmax of the logits equals the label, on the counted camera-steps).
    """

    @dataclass
    class _AcceptedKeys:
        """Keys.

        Attributes:
            logits: the vision controller's logits ``(*lead, N, A)``.
            target: the oracle's action ``(*lead, N)``.
            visible: ground-truth visibility ``(*lead, N, 1)``.
        """

        logits: NestedKey = keys.VISION_LOGITS
        target: NestedKey = keys.ORACLE_ACTION
        visible: NestedKey = keys.GT_VISIBLE

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys

    CLASS_WEIGHTINGS: tuple[str, ...] = ("none", "balanced")

    def __init__(self, *, only_visible: bool = True, coeff: float = 1.0, class_weighting: str = "none") -> None:
        super().__init__()
        if class_weighting not in self.CLASS_WEIGHTINGS:
            raise ValueError(f"class_weighting={class_weighting!r}; valid: {self.CLASS_WEIGHTINGS}")
        self.class_weighting = class_weighting
        self.only_visible = bool(only_visible)
        self.register_buffer("coeff", torch.tensor(float(coeff)))

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        logits = tensordict.get(self.tensor_keys.logits)
        target = tensordict.get(self.tensor_keys.target).reshape(logits.shape[:-1])
        ce = torch.nn.functional.cross_entropy(logits.flatten(0, -2), target.flatten(), reduction="none")
        if self.only_visible:
            mask = tensordict.get(self.tensor_keys.visible).reshape(target.shape).to(ce.dtype).flatten()
        else:
            mask = torch.ones_like(ce)
        count = mask.sum().clamp_min(1.0)
        weight = mask
        if self.class_weighting == "balanced":
            flat = target.flatten()
            per_class = torch.zeros(logits.shape[-1], dtype=ce.dtype, device=ce.device).index_add_(0, flat, mask)
            present = (per_class > 0).sum().clamp_min(1)
            weight = mask * count / (present * per_class.clamp_min(1.0))[flat]
        loss = (ce * weight).sum() / weight.sum().clamp_min(torch.finfo(ce.dtype).tiny)
        with torch.no_grad():
            accuracy = ((logits.flatten(0, -2).argmax(-1) == target.flatten()).to(ce.dtype) * mask).sum() / count
        return TensorDict({"loss_imitation": self.coeff * loss, "imitation_accuracy": accuracy}, batch_size=[])

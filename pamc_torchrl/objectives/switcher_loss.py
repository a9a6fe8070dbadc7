"""SwitcherLoss: binary cross-entropy of the learned switcher against the visibility label."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey
from torchrl.objectives import LossModule

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switcher import LearnedSwitcher

__all__ = ["SwitcherLoss"]


class SwitcherLoss(LossModule):
    """BCE of :class:`~pamc_torchrl.modules.switcher.LearnedSwitcher` against ``("agents", "gt_visible")``.

    The loss recomputes the switcher's logit from psi (``tensor_keys.features``) so that its
    gradient reaches the switcher (and, unless the switcher detaches psi, the vision encoder).
    With ``feature_network`` (e.g. the :class:`~pamc_torchrl.modules.vision.VisionController`)
    psi itself is recomputed first, in sequence mode for a ``(B, T)`` batch; without it psi is
    read from the TensorDict as it is (a caller that already ran the vision controller with
    gradients passes that TensorDict).

    Per camera-step the loss is ``w_y * BCE(logit, y)`` with ``w_1 = positive_weight`` and
    ``w_0 = negative_weight``; ``loss_switcher`` is the weighted mean
    ``sum(w_y * BCE) / sum(w_y)``, so the weights only change the balance of the classes, not the
    loss scale. ``class_weighting="balanced"`` sets ``w_y`` to the inverse frequency of class
    ``y`` in the batch (each class then counts half).

    Args:
        switcher: the learned switcher.
        feature_network: module writing psi from the observations, or ``None``.
        positive_weight: weight of the visible class (``class_weighting="fixed"``).
        negative_weight: weight of the not-visible class (``class_weighting="fixed"``).
        class_weighting: ``"fixed"`` (the two weights above) or ``"balanced"``.
        coeff: factor of ``loss_switcher``.

    Returns (``forward``): ``loss_switcher`` and the detached metrics ``switcher_accuracy``
    (thresholded label vs ground truth), ``switcher_recall`` (on visible camera-steps) and
    ``visible_fraction``.

    Examples:
        >>> loss = SwitcherLoss(LearnedSwitcher(feature_size=8))
        >>> td = TensorDict({keys.VISION_FEATURES: torch.randn(2, 3, 8),
        ...                  keys.GT_VISIBLE: torch.ones(2, 3, 1, dtype=torch.bool)}, batch_size=[2])
        >>> loss(td)["loss_switcher"].shape
        torch.Size([])
    """

    @dataclass
    class _AcceptedKeys:
        """Tensordict keys of the switcher loss.

        Attributes:
            features: psi, the switcher's input ``(*lead, N, F)``.
            target: the ground-truth visibility ``(*lead, N, 1)`` bool.
        """

        features: NestedKey = keys.VISION_FEATURES
        target: NestedKey = keys.GT_VISIBLE

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys
    CLASS_WEIGHTINGS: tuple[str, ...] = ("fixed", "balanced")

    def __init__(
        self,
        switcher: LearnedSwitcher,
        *,
        feature_network: TensorDictModuleBase | None = None,
        positive_weight: float = 1.0,
        negative_weight: float = 1.0,
        class_weighting: str = "fixed",
        coeff: float = 1.0,
    ) -> None:
        super().__init__()
        if class_weighting not in self.CLASS_WEIGHTINGS:
            raise ValueError(f"class_weighting={class_weighting!r}; valid: {self.CLASS_WEIGHTINGS}")
        if positive_weight <= 0 or negative_weight <= 0:
            raise ValueError(f"class weights must be > 0, got positive={positive_weight}, negative={negative_weight}")
        self.switcher = switcher
        self.feature_network = feature_network
        self.class_weighting = class_weighting
        self.register_buffer("positive_weight", torch.tensor(float(positive_weight)))
        self.register_buffer("negative_weight", torch.tensor(float(negative_weight)))
        self.register_buffer("coeff", torch.tensor(float(coeff)))

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    @property
    def in_keys(self) -> list[NestedKey]:
        extra = list(self.feature_network.in_keys) if self.feature_network is not None else [self.tensor_keys.features]
        return [*extra, self.tensor_keys.target]

    @property
    def out_keys(self) -> list[str]:
        return ["loss_switcher", "switcher_accuracy", "switcher_recall", "visible_fraction"]

    def class_weights(self, target: torch.Tensor) -> torch.Tensor:
        """Per-element weights ``w_y`` of a float ``{0, 1}`` target."""
        if self.class_weighting == "balanced":
            positives = target.sum()
            negatives = target.numel() - positives
            # Inverse class frequency; an absent class gets weight 0 (it has no elements anyway).
            pos_w = torch.where(positives > 0, target.numel() / (2 * positives.clamp_min(1)), 0.0)
            neg_w = torch.where(negatives > 0, target.numel() / (2 * negatives.clamp_min(1)), 0.0)
        else:
            pos_w, neg_w = self.positive_weight, self.negative_weight
        return torch.where(target > 0.5, pos_w, neg_w)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.feature_network is not None:
            td = tensordict.select(*self.feature_network.in_keys, strict=False).copy()
            features = self.feature_network(td).get(self.tensor_keys.features)
        else:
            features = tensordict.get(self.tensor_keys.features)
        target = tensordict.get(self.tensor_keys.target).to(features.dtype)
        logit = self.switcher.logit(features)
        target = target.reshape(logit.shape)
        weight = self.class_weights(target)
        bce = torch.nn.functional.binary_cross_entropy_with_logits(logit, target, reduction="none")
        loss = (weight * bce).sum() / weight.sum().clamp_min(torch.finfo(bce.dtype).tiny)
        with torch.no_grad():
            label = (torch.sigmoid(logit) > self.switcher.threshold).to(target.dtype)
            correct = (label == target).to(target.dtype)
            positives = target.sum()
            recall = (correct * target).sum() / positives if positives > 0 else torch.tensor(float("nan"))
        return TensorDict({
            "loss_switcher": self.coeff * loss,
            "switcher_accuracy": correct.mean(),
            "switcher_recall": recall,
            "visible_fraction": target.mean(),
        }, batch_size=[])

"""SwitcherLoss: binary cross-entropy of a switcher's logit against the visibility label.

The switcher is any ``TensorDictModule`` that writes a logit of "the target is visible"
(:class:`~pamc_torchrl.modules.switchers.LearnedSwitcher` writes ``("agents", "switch_logit")``
from the vision features; yours may read anything). The loss is an auxiliary objective: sum
its ``loss_switcher`` with the ``loss_*`` entries of TorchRL's ``A2CLoss`` / ``ClipPPOLoss``
or of :class:`~pamc_torchrl.objectives.GatedA2CLoss`.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey
from torchrl.objectives import LossModule

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.metrics import switcher_scores
from pamc_torchrl.modules.switchers import SWITCH_PROB_THRESHOLD
from pamc_torchrl.validation import check_choice, check_float, check_positive

__all__ = ["SwitcherLoss"]


class SwitcherLoss(LossModule):
    """BCE of a switcher's logit against ``("agents", "gt_visible")``, reduced by TorchRL's rules.

    Per camera-step the loss is ``w_y * BCE(logit, y)`` with ``w_1 = positive_weight`` and
    ``w_0 = negative_weight`` (``class_weighting="balanced"``: the inverse frequency of each class
    among the counted camera-steps, so each class counts half). ``reduction="mean"`` (default)
    gives the weighted mean ``sum(w * BCE) / sum(w)``, so the weights change the balance of the
    classes, not the loss scale; ``"sum"`` and ``"none"`` work as in TorchRL's losses.

    Camera-steps are left out where TorchRL's validity masks say so (``loss_mask_key="auto"``:
    ``("collector", "mask")`` of padded trajectories, ``"shifted_valid"``), or where the entry
    named by ``loss_mask_key`` is ``False``, as in every TorchRL loss.

    The switcher runs inside the loss so that its gradient flows. Give the TensorDict the
    features computed with gradients (e.g. by the vision controller in your A2C / PPO step) and
    the CNN runs once; or pass ``feature_network`` to have the loss recompute them.

    Args:
        switcher_network: a module writing ``tensor_keys.logit`` (``(*lead, N, 1)``), e.g.
            :class:`~pamc_torchrl.modules.switchers.LearnedSwitcher` or your own
            ``TensorDictModule``.
        feature_network: module that writes the switcher's inputs from the observations, run
            first (``None``: the inputs are read from the TensorDict as they are).
        positive_weight: weight of the visible class (``class_weighting="fixed"``).
        negative_weight: weight of the not-visible class (``class_weighting="fixed"``).
        class_weighting: ``"fixed"`` (the two weights above) or ``"balanced"``.
        coeff: factor of ``loss_switcher`` (a buffer: ``loss.coeff = 0.5`` schedules it).
        threshold: probability above which the metrics count a "visible" answer; ``None``:
            the switcher's own ``threshold`` attribute, else
            :data:`~pamc_torchrl.modules.switchers.SWITCH_PROB_THRESHOLD`.
        reduction: ``"mean"`` (default), ``"sum"`` or ``"none"``.

    Returns (``forward``): ``loss_switcher`` and the detached metrics ``switcher_accuracy``,
    ``switcher_recall`` (on visible camera-steps), ``switcher_specificity`` (on hidden ones) and
    ``visible_fraction``, all over the counted camera-steps.

    Examples:
        >>> from tensordict.nn import TensorDictModule
        >>> mine = TensorDictModule(torch.nn.Linear(6, 1), in_keys=[keys.POSE], out_keys=[keys.SWITCH_LOGIT])
        >>> loss = SwitcherLoss(mine)
        >>> td = TensorDict({keys.POSE: torch.randn(2, 3, 6),
        ...                  keys.GT_VISIBLE: torch.ones(2, 3, 1, dtype=torch.bool)}, batch_size=[2])
        >>> loss(td)["loss_switcher"].shape
        torch.Size([])
    """

    @dataclass
    class _AcceptedKeys:
        """Tensordict keys of the switcher loss.

        Attributes:
            logit: the switcher's logit ``(*lead, N, 1)`` (what ``switcher_network`` writes).
            target: the ground-truth visibility ``(*lead, N, 1)`` bool.
        """

        logit: NestedKey = keys.SWITCH_LOGIT
        target: NestedKey = keys.GT_VISIBLE

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys
    CLASS_WEIGHTINGS: tuple[str, ...] = ("fixed", "balanced")
    _schedulable_buffers = frozenset({"coeff"})

    def __init__(
        self,
        switcher_network: TensorDictModuleBase,
        *,
        feature_network: TensorDictModuleBase | None = None,
        positive_weight: float = 1.0,
        negative_weight: float = 1.0,
        class_weighting: str = "fixed",
        coeff: float = 1.0,
        threshold: float | None = None,
        reduction: str | None = None,
    ) -> None:
        super().__init__()
        check_choice("class_weighting", class_weighting, self.CLASS_WEIGHTINGS)
        check_positive("positive_weight", positive_weight)
        check_positive("negative_weight", negative_weight)
        self.switcher_network = switcher_network
        self.feature_network = feature_network
        self.class_weighting = class_weighting
        self.reduction = "mean" if reduction is None else check_choice("reduction", reduction, ("mean", "sum", "none"))
        threshold = getattr(switcher_network, "threshold", SWITCH_PROB_THRESHOLD) if threshold is None else threshold
        self.threshold = check_float("threshold", threshold, minimum=0.0, maximum=1.0)
        self.register_buffer("positive_weight", torch.tensor(float(positive_weight)))
        self.register_buffer("negative_weight", torch.tensor(float(negative_weight)))
        self.register_buffer("coeff", torch.tensor(float(coeff)))
        if self.tensor_keys.logit not in switcher_network.out_keys:
            self.tensor_keys.logit = _single_logit_key(switcher_network)

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    @property
    def in_keys(self) -> list[NestedKey]:
        source = self.feature_network if self.feature_network is not None else self.switcher_network
        return [*source.in_keys, self.tensor_keys.target]

    @property
    def out_keys(self) -> list[str]:
        return ["loss_switcher", "switcher_accuracy", "switcher_recall", "switcher_specificity", "visible_fraction"]

    def class_weights(self, target: torch.Tensor, valid: torch.Tensor | None = None) -> torch.Tensor | None:
        """Per-element weights ``w_y`` of a float ``{0, 1}`` target (``None``: all equal).

        Args:
            target: the labels.
            valid: the counted elements (``None``: all); "balanced" counts class frequencies there.
        """
        if self.class_weighting == "balanced":
            counted = torch.ones_like(target) if valid is None else valid.to(target.dtype)
            total = counted.sum()
            positives = (target * counted).sum()
            negatives = total - positives
            # Inverse class frequency; an absent class gets weight 0 (it has no elements anyway).
            pos_w = torch.where(positives > 0, total / (2 * positives.clamp_min(1)), 0.0)
            neg_w = torch.where(negatives > 0, total / (2 * negatives.clamp_min(1)), 0.0)
        elif float(self.positive_weight) == float(self.negative_weight):
            return None
        else:
            pos_w, neg_w = self.positive_weight, self.negative_weight
        return torch.where(target > 0.5, pos_w, neg_w)

    def _valid(self, tensordict: TensorDictBase, like: torch.Tensor) -> torch.Tensor | None:
        """The AND of the validity masks found in ``tensordict`` (``None`` when there are none)."""
        valid = None
        for key in self._loss_mask_keys():
            mask = tensordict.get(key, default=None)
            if mask is not None:
                mask = self._expand_loss_mask(mask.bool(), like)
                valid = mask if valid is None else valid & mask
        return valid

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.feature_network is not None:
            td = self.feature_network(tensordict.select(*self.feature_network.in_keys, strict=False).copy())
        else:
            td = tensordict.select(*self.switcher_network.in_keys, strict=False).copy()
        logit = self.switcher_network(td).get(self.tensor_keys.logit)
        target = tensordict.get(self.tensor_keys.target).to(logit.dtype).reshape(logit.shape)
        valid = self._valid(tensordict, logit)
        bce = torch.nn.functional.binary_cross_entropy_with_logits(logit, target, reduction="none")
        loss = self._reduce_loss(bce, tensordict, weights=self.class_weights(target, valid))
        with torch.no_grad():
            metrics = switcher_scores(torch.sigmoid(logit) > self.threshold, target > 0.5, valid)
        return TensorDict({"loss_switcher": self.coeff * loss, **metrics}, batch_size=[])


def _single_logit_key(module: TensorDictModuleBase) -> NestedKey:
    """The logit key of a switcher that writes one output (or a ``*logit*`` one among several)."""
    out_keys = list(module.out_keys)
    named = [k for k in out_keys if "logit" in (k[-1] if isinstance(k, tuple) else k)]
    if len(out_keys) == 1:
        return out_keys[0]
    if len(named) == 1:
        return named[0]
    raise ValueError(f"SwitcherLoss: the switcher writes {out_keys}; none is {keys.SWITCH_LOGIT} and none is the one "
                     "logit. Set it with loss.set_keys(logit=<key>) after construction, or give the module one out_key")

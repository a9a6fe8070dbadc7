"""SwitcherLoss: binary cross-entropy of a switcher's logit against the visibility label.

The switcher is any ``TensorDictModule`` that writes a logit of "the target is visible"
(:class:`~pamc_torchrl.modules.switchers.LearnedSwitcher` writes ``("agents", "switch_logit")``
from the vision features; yours may read anything). The loss is an auxiliary objective: sum
its ``loss_switcher`` with the ``loss_*`` entries of TorchRL's ``A2CLoss`` / ``ClipPPOLoss``
or of :class:`~pamc_torchrl.objectives.GatedA2CLoss`. :class:`MaskSwitcherLoss` adds the terms of a
:class:`~pamc_torchrl.modules.switchers.MaskSwitcher`'s fit (its per-cell mask and its pixel count).

One class-weighting rule serves every switcher fit (:func:`balanced_class_weights`): each class
weighs half of the counted camera-steps, shared within the class in proportion to the camera-steps'
``sample_weight`` (1 when absent).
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
from pamc_torchrl.modules.switchers import SWITCH_PROB_THRESHOLD, MaskSwitcher, fraction_target
from pamc_torchrl.objectives.loss_mask import REDUCTIONS
from pamc_torchrl.validation import check_choice, check_float, check_positive

__all__ = ["SwitcherLoss", "MaskSwitcherLoss", "balanced_class_weights"]


def balanced_class_weights(target: torch.Tensor, sample_weight: torch.Tensor | None = None,
                           valid: torch.Tensor | None = None) -> torch.Tensor:
    """Per-element weights under which each class weighs half of the counted elements.

    Within a class the half is shared in proportion to ``sample_weight`` (all 1: the inverse class
    frequency, ``n / (2 n_y)``); a class with no counted element gets nothing, and the weights of the
    present class then sum to half the count. Uncounted elements (``valid`` False) weigh 0.

    Args:
        target: the ``{0, 1}`` (or bool) labels.
        sample_weight: relative weights within a class, ``> 0`` (``None``: 1), the shape of ``target``.
        valid: the counted elements (``None``: all).

    Examples:
        >>> [round(w, 3) for w in balanced_class_weights(torch.tensor([1.0, 0.0, 0.0, 0.0])).tolist()]
        [2.0, 0.667, 0.667, 0.667]
    """
    positive = target > 0.5
    dtype = torch.promote_types(target.dtype, torch.float32) if target.is_floating_point() else torch.float32
    counted = torch.ones(target.shape, dtype=dtype, device=target.device) if valid is None else valid.to(dtype)
    share = counted if sample_weight is None else sample_weight.to(dtype).reshape(target.shape) * counted
    half = counted.sum() / 2
    pos_sum, neg_sum = (share * positive).sum(), (share * ~positive).sum()
    tiny = torch.finfo(dtype).tiny
    pos_w = torch.where(pos_sum > 0, half / pos_sum.clamp_min(tiny), 0.0)
    neg_w = torch.where(neg_sum > 0, half / neg_sum.clamp_min(tiny), 0.0)
    return share * torch.where(positive, pos_w, neg_w)


class SwitcherLoss(LossModule):
    """BCE of a switcher's logit against ``("agents", "gt_visible")``, reduced by TorchRL's rules.

    Per camera-step the loss is ``w * BCE(logit, y)``. ``class_weighting="fixed"``: ``w = w_y * s`` with
    ``w_1 = positive_weight``, ``w_0 = negative_weight``; ``"balanced"``: :func:`balanced_class_weights`
    (each class weighs half of the counted camera-steps). ``s`` is the camera-step's
    ``tensor_keys.sample_weight`` when the batch has one (1 otherwise), e.g. more weight on the hidden
    camera-steps that show a sliver of the person. ``reduction="mean"`` (default) gives the weighted mean
    ``sum(w * BCE) / sum(w)``, so the weights change the balance, not the loss scale; ``"sum"`` and
    ``"none"`` work as in TorchRL's losses.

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
        fraction_coeff: > 0: ``loss_fraction``, this times the weighted squared error of the switcher's
            fraction head (:meth:`~pamc_torchrl.modules.switchers.CropSwitcher.heads`) against
            :func:`~pamc_torchrl.modules.switchers.fraction_target` of ``tensor_keys.fraction``
            (with the BCE's weights); needs a ``CropSwitcher(fraction_head=True)``.
        threshold: probability above which the metrics count a "visible" answer; ``None``:
            the switcher's own ``threshold`` attribute, else
            :data:`~pamc_torchrl.modules.switchers.SWITCH_PROB_THRESHOLD`.
        reduction: ``"mean"`` (default), ``"sum"`` or ``"none"``.

    Returns (``forward``): ``loss_switcher`` (and ``loss_fraction``) and the detached metrics
    ``switcher_accuracy``, ``switcher_recall`` (on visible camera-steps), ``switcher_specificity`` (on
    hidden ones) and ``visible_fraction``, all over the counted camera-steps.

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
            sample_weight: a camera-step's weight within its class (read when present).
            fraction: the visible mask's share of the image (the fraction head's target).
        """

        logit: NestedKey = keys.SWITCH_LOGIT
        target: NestedKey = keys.GT_VISIBLE
        sample_weight: NestedKey = keys.SWITCH_SAMPLE_WEIGHT
        fraction: NestedKey = keys.GT_VISIBLE_FRACTION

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
        fraction_coeff: float = 0.0,
        threshold: float | None = None,
        reduction: str = "mean",
    ) -> None:
        super().__init__()
        check_choice("class_weighting", class_weighting, self.CLASS_WEIGHTINGS)
        check_positive("positive_weight", positive_weight)
        check_positive("negative_weight", negative_weight)
        check_float("fraction_coeff", fraction_coeff, minimum=0.0)
        if fraction_coeff > 0 and getattr(switcher_network, "fraction", None) is None:
            raise ValueError(f"fraction_coeff={fraction_coeff} needs a switcher with a fraction head "
                             f"(CropSwitcher(fraction_head=True)); got {type(switcher_network).__name__} without one")
        self.switcher_network = switcher_network
        self.feature_network = feature_network
        self.class_weighting = class_weighting
        self.reduction = check_choice("reduction", reduction, REDUCTIONS)
        threshold = getattr(switcher_network, "threshold", SWITCH_PROB_THRESHOLD) if threshold is None else threshold
        self.threshold = check_float("threshold", threshold, minimum=0.0, maximum=1.0)
        self.register_buffer("positive_weight", torch.tensor(float(positive_weight)))
        self.register_buffer("negative_weight", torch.tensor(float(negative_weight)))
        self.register_buffer("coeff", torch.tensor(float(coeff)))
        self.register_buffer("fraction_coeff", torch.tensor(float(fraction_coeff)))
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
        extra = ["loss_fraction"] if float(self.fraction_coeff) > 0 else []
        return ["loss_switcher", *extra, "switcher_accuracy", "switcher_recall", "switcher_specificity",
                "visible_fraction"]

    def class_weights(self, target: torch.Tensor, valid: torch.Tensor | None = None,
                      sample_weight: torch.Tensor | None = None) -> torch.Tensor | None:
        """Per-element weights ``w`` of a float ``{0, 1}`` target (``None``: all equal).

        Args:
            target: the labels.
            valid: the counted elements (``None``: all); "balanced" shares the classes' halves there.
            sample_weight: the weights within a class (``None``: 1).
        """
        if self.class_weighting == "balanced":
            return balanced_class_weights(target, sample_weight, valid)
        if float(self.positive_weight) == float(self.negative_weight) and sample_weight is None:
            return None
        weights = torch.where(target > 0.5, self.positive_weight, self.negative_weight)
        return weights if sample_weight is None else weights * sample_weight.to(weights.dtype).reshape(target.shape)

    def _valid(self, tensordict: TensorDictBase, like: torch.Tensor) -> torch.Tensor | None:
        """The AND of the validity masks found in ``tensordict`` (``None`` when there are none)."""
        valid = None
        for key in self._loss_mask_keys():
            mask = tensordict.get(key, default=None)
            if mask is not None:
                mask = self._expand_loss_mask(mask.bool(), like)
                valid = mask if valid is None else valid & mask
        return valid

    def _inputs(self, tensordict: TensorDictBase) -> TensorDictBase:
        """The switcher's inputs (computed by ``feature_network`` when there is one), a new TensorDict."""
        if self.feature_network is not None:
            return self.feature_network(tensordict.select(*self.feature_network.in_keys, strict=False).copy())
        return tensordict.select(*self.switcher_network.in_keys, strict=False).copy()

    def heads(self, tensordict: TensorDictBase) -> dict[str, torch.Tensor]:
        """The switcher's outputs the loss reads: ``{"logit": (*lead, N, 1)}`` (and ``"fraction"``, the
        fraction head's estimate, with ``fraction_coeff > 0``)."""
        td = self._inputs(tensordict)
        if float(self.fraction_coeff) > 0:
            switcher = self.switcher_network
            crop = td.get(switcher.in_keys[-1])
            features = td.get(switcher.in_keys[0]) if switcher.feature_size else None
            logit, fraction = switcher.heads(crop, features)
            return {"logit": logit, "fraction": fraction}
        return {"logit": self.switcher_network(td).get(self.tensor_keys.logit)}

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        heads = self.heads(tensordict)
        logit = heads["logit"]
        target = tensordict.get(self.tensor_keys.target).to(logit.dtype).reshape(logit.shape)
        valid = self._valid(tensordict, logit)
        weights = self.class_weights(target, valid, tensordict.get(self.tensor_keys.sample_weight, None))
        bce = torch.nn.functional.binary_cross_entropy_with_logits(logit, target, reduction="none")
        out = {"loss_switcher": self.coeff * self._reduce_loss(bce, tensordict, weights=weights)}
        out.update(self.extra_losses(tensordict, heads, weights))
        with torch.no_grad():
            metrics = switcher_scores(torch.sigmoid(logit) > self.threshold, target > 0.5, valid)
        return TensorDict({**out, **metrics}, batch_size=[])

    def extra_losses(self, tensordict: TensorDictBase, heads: dict[str, torch.Tensor],
                     weights: torch.Tensor | None) -> dict[str, torch.Tensor]:
        """The ``loss_*`` terms beside the BCE, from :meth:`heads`' outputs and the BCE's ``weights``."""
        if "fraction" not in heads:
            return {}
        estimate = heads["fraction"]
        truth = fraction_target(tensordict.get(self.tensor_keys.fraction).to(estimate.dtype)).reshape(estimate.shape)
        return {"loss_fraction": self.fraction_coeff * self._reduce_loss((estimate - truth).square(), tensordict,
                                                                         weights=weights)}


class MaskSwitcherLoss(SwitcherLoss):
    """:class:`SwitcherLoss` of a :class:`~pamc_torchrl.modules.switchers.MaskSwitcher`, with the terms of its fit.

    The switcher's label is read from its expected count of the person's pixels in the view, which
    it sums from per-cell estimates; beside the label's BCE the loss has

    * ``loss_mask``: ``mask_coeff`` times the per-cell BCE against the person's mask
      (``tensor_keys.mask``, :meth:`~pamc_torchrl.modules.switchers.MaskSwitcher.cell_targets`), summed
      over a view's cells and reduced over the views (unweighted);
    * ``loss_count`` (``count_coeff > 0``): ``count_coeff`` times the absolute error of the log expected
      pixel count, ``|log(1 + count) - log(1 + true count)|``, with the BCE's weights: the per-cell BCE
      leaves the count's sum of small errors free.

    Args:
        switcher_network: the :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` (it reads ``in_keys[0]``,
            the views ``(*lead, H, W, 3)``).
        mask_coeff: weight of ``loss_mask``.
        count_coeff: weight of ``loss_count`` (0: no such term).
        **kwargs: :class:`SwitcherLoss`'s (``class_weighting``, ``coeff``, ``reduction``...).

    Examples:
        >>> switcher = MaskSwitcher(image_size=(16, 16))
        >>> td = TensorDict({keys.PIXELS: torch.zeros(4, 16, 16, 3, dtype=torch.uint8),
        ...                  keys.GT_MASK: torch.zeros(4, 16, 16, dtype=torch.bool),
        ...                  keys.GT_VISIBLE: torch.zeros(4, 1, dtype=torch.bool)}, batch_size=[4])
        >>> sorted(k for k in MaskSwitcherLoss(switcher, count_coeff=1.0)(td).keys() if k.startswith("loss_"))
        ['loss_count', 'loss_mask', 'loss_switcher']
    """

    @dataclass
    class _AcceptedKeys(SwitcherLoss._AcceptedKeys):
        """:class:`SwitcherLoss`'s keys and the person's mask.

        Attributes:
            mask: the person's visible pixels in the view ``(*lead, H, W)`` bool.
        """

        mask: NestedKey = keys.GT_MASK

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys

    def __init__(self, switcher_network: MaskSwitcher, *, mask_coeff: float = 0.1, count_coeff: float = 0.0,
                 **kwargs) -> None:
        if not isinstance(switcher_network, MaskSwitcher):
            raise TypeError(f"MaskSwitcherLoss fits a MaskSwitcher, got {type(switcher_network).__name__}")
        check_float("mask_coeff", mask_coeff, minimum=0.0)
        check_float("count_coeff", count_coeff, minimum=0.0)
        super().__init__(switcher_network, **kwargs)
        self.register_buffer("mask_coeff", torch.tensor(float(mask_coeff)))
        self.register_buffer("count_coeff", torch.tensor(float(count_coeff)))

    @property
    def in_keys(self) -> list[NestedKey]:
        return [*super().in_keys, self.tensor_keys.mask]

    @property
    def out_keys(self) -> list[str]:
        extra = ["loss_mask"] + (["loss_count"] if float(self.count_coeff) > 0 else [])
        return [*super().out_keys[:1], *extra, *super().out_keys[1:]]

    def heads(self, tensordict: TensorDictBase) -> dict[str, torch.Tensor]:
        """``{"logit": (*lead, 1), "cells": (*lead, H / 2, W / 2)}``: the label's logit from the cell logits."""
        switcher = self.switcher_network
        cells = switcher.cell_logits(self._inputs(tensordict).get(switcher.in_keys[0]))
        return {"logit": switcher.count_logit(cells), "cells": cells}

    def extra_losses(self, tensordict: TensorDictBase, heads: dict[str, torch.Tensor],
                     weights: torch.Tensor | None) -> dict[str, torch.Tensor]:
        cells, logit = heads["cells"], heads["logit"]
        mask = tensordict.get(self.tensor_keys.mask)
        cell_bce = torch.nn.functional.binary_cross_entropy_with_logits(
            cells, MaskSwitcher.cell_targets(mask), reduction="none").sum((-1, -2)).reshape(logit.shape)
        out = {"loss_mask": self.mask_coeff * self._reduce_loss(cell_bce, tensordict)}
        if float(self.count_coeff) > 0:
            true_count = mask.flatten(-2).sum(-1).to(cells.dtype).reshape(logit.shape)
            count = self.switcher_network.count(cells).reshape(logit.shape)
            error = (torch.log1p(count) - torch.log1p(true_count)).abs()
            out["loss_count"] = self.count_coeff * self._reduce_loss(error, tensordict, weights=weights)
        return out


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

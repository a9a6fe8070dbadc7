"""ImitationLoss: cross-entropy of a controller's logits to a teacher's action (DAgger's objective)."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.utils import NestedKey
from tensordict.nn import TensorDictModuleBase
from torchrl.objectives import LossModule

from pamc_torchrl.envs import keys
from pamc_torchrl.objectives.loss_mask import REDUCTIONS, ControllerMask
from pamc_torchrl.validation import check_choice

__all__ = ["ImitationLoss"]


class ImitationLoss(LossModule):
    """Cross-entropy of a controller's logits to a teacher's action, on the camera-steps that count.

    DAgger's objective, in both phases of the project (not in the paper):

    * phase 2 (``recipes/train_vision.py``): the vision logits against the VirtualTracker's
      action ``("agents", "oracle_action")`` written by
      :class:`~pamc_torchrl.modules.DAggerPolicy`, on the camera-steps where the target is
      visible (``only_visible``): elsewhere the image holds no information about where the target
      is, and the pose controller drives those cameras. The caller has run the vision controller
      (the logits are in the batch, with gradients).
    * phase 1 (``recipes/train_pose.py``): the pose controller's logits against the
      VirtualTracker's proposal ``("agents", "vision_action")``, on the camera-steps the pose side
      drove (``mask``); ``logits_network`` computes the logits from the batch.

    The oracle's labels are dominated by "keep still" once a camera is centred on the target, and
    a plain cross-entropy then first learns that prior (its argmax is "keep still" everywhere);
    ``class_weighting="balanced"`` weights each counted camera-step by the inverse frequency of
    its label in the batch (every present action counts equally), which makes the rarer, informative
    corrections count from the start. With ``"none"`` the loss is the mean over the counted
    camera-steps.

    Args:
        logits_network: a module writing ``tensor_keys.logits`` from the batch; ``None`` (default):
            the batch already holds the logits.
        only_visible: count only camera-steps with ``gt_visible``.
        coeff: factor of ``loss_imitation`` (a buffer: ``loss.coeff.fill_(w)`` anneals it).
        class_weighting: ``"none"`` or ``"balanced"``.
        mask: a :class:`~pamc_torchrl.objectives.ControllerMask`: count only the camera-steps
            of its controller (and TorchRL's valid steps).
        reduction: ``"mean"`` (default: the weighted mean over the counted camera-steps), ``"sum"``
            or ``"none"`` (per camera-step, zero where not counted), through TorchRL's ``_reduce_loss``.

    Returns (``forward``): ``loss_imitation`` and the detached ``imitation_accuracy``
    (argmax of the logits equals the label, on the counted camera-steps).

    Examples:
        >>> from tensordict import TensorDict
        >>> td = TensorDict({keys.VISION_LOGITS: torch.zeros(2, 3, 11), keys.ORACLE_ACTION: torch.zeros(2, 3).long(),
        ...                  keys.GT_VISIBLE: torch.ones(2, 3, 1, dtype=torch.bool)}, batch_size=[2])
        >>> round(float(ImitationLoss()(td)["loss_imitation"]), 4)  # log(11): uniform logits
        2.3979
    """

    @dataclass
    class _AcceptedKeys:
        """Keys.

        Attributes:
            logits: the controller's logits ``(*lead, N, A)``.
            target: the teacher's action ``(*lead, N)``.
            visible: ground-truth visibility ``(*lead, N, 1)``.
        """

        logits: NestedKey = keys.VISION_LOGITS
        target: NestedKey = keys.ORACLE_ACTION
        visible: NestedKey = keys.GT_VISIBLE

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys
    CLASS_WEIGHTINGS: tuple[str, ...] = ("none", "balanced")

    def __init__(self, logits_network: TensorDictModuleBase | None = None, *, only_visible: bool = True,
                 coeff: float = 1.0, class_weighting: str = "none", mask: ControllerMask | None = None,
                 reduction: str = "mean") -> None:
        super().__init__()
        if class_weighting not in self.CLASS_WEIGHTINGS:
            raise ValueError(f"class_weighting={class_weighting!r}; valid: {self.CLASS_WEIGHTINGS}")
        self.reduction = check_choice("reduction", reduction, REDUCTIONS)
        self.logits_network = logits_network
        self.class_weighting = class_weighting
        self.only_visible = bool(only_visible)
        self.controller_mask = mask
        self.register_buffer("coeff", torch.tensor(float(coeff)))

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    def counted(self, tensordict: TensorDictBase, shape: torch.Size) -> torch.Tensor:
        """``shape`` float mask of the camera-steps that count (visible and / or gated)."""
        mask = torch.ones(shape, dtype=torch.bool, device=tensordict.device)
        if self.only_visible:
            mask = mask & tensordict.get(self.tensor_keys.visible).reshape(shape).bool()
        if self.controller_mask is not None:
            gated = self.controller_mask(tensordict.select(*self.controller_mask.in_keys, *self.controller_mask.valid_keys, strict=False))
            mask = mask & gated.get(self.controller_mask.out_keys[0]).reshape(shape)
        return mask

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.logits_network is not None:
            computed = self.logits_network(tensordict.select(*self.logits_network.in_keys, strict=False).copy())
            logits = computed.get(self.tensor_keys.logits)
        else:
            logits = tensordict.get(self.tensor_keys.logits)
        target = tensordict.get(self.tensor_keys.target).reshape(logits.shape[:-1])
        ce = torch.nn.functional.cross_entropy(logits.flatten(0, -2), target.flatten(), reduction="none")
        mask = self.counted(tensordict, target.shape).to(ce.dtype).flatten()
        count = mask.sum().clamp_min(1.0)
        weight = mask
        if self.class_weighting == "balanced":
            flat = target.flatten()
            per_class = torch.zeros(logits.shape[-1], dtype=ce.dtype, device=ce.device).index_add_(0, flat, mask)
            present = (per_class > 0).sum().clamp_min(1)
            weight = mask * count / (present * per_class.clamp_min(1.0))[flat]
        if self.reduction == "mean" and not bool(mask.any()):
            loss = (ce * 0.0).sum()  # nothing counted: a zero that keeps the graph (the weighted mean is 0 / 0)
        else:
            loss = self._reduce_loss(ce.reshape(target.shape), weights=weight.reshape(target.shape))
        with torch.no_grad():
            accuracy = ((logits.flatten(0, -2).argmax(-1) == target.flatten()).to(ce.dtype) * mask).sum() / count
        return TensorDict({"loss_imitation": self.coeff * loss, "imitation_accuracy": accuracy}, batch_size=[])

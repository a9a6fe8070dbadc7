"""Auxiliary loss for the pose controller: where is the target? (not in the paper).

The pose controller's ray readout (:class:`~pamc_torchrl.modules.pose.PoseNet`) estimates the
target's position from the seeing cameras' optical axes. :class:`TargetEstimateLoss` regresses
that estimate on the privileged ground truth ``gt_target_position`` (horizontal coordinates, in
the camera set's normalised frame), which gives the Bi-GRU a dense geometric training signal.
Like the switcher's BCE on ``gt_visible``, the ground truth enters only the loss, never the
controller's inputs.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.utils import NestedKey
from torchrl.objectives import LossModule

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.pose import PoseController, to_set_frame
from pamc_torchrl.objectives.loss_mask import REDUCTIONS
from pamc_torchrl.validation import check_choice

__all__ = ["TargetEstimateLoss"]


class TargetEstimateLoss(LossModule):
    """``coeff * |estimate_xy - target_xy|^2`` in set-radius units, reduced over the world-steps.

    Args:
        controller: a :class:`PoseController` with ``ray_readout=True``.
        coeff: weight of ``loss_target``.
        reduction: ``"mean"`` (default: over the worlds and steps), ``"sum"`` or ``"none"`` (per world-step),
            through TorchRL's ``_reduce_loss`` (which leaves out the steps TorchRL's validity masks mark).

    Returns (``forward``): ``loss_target`` and ``target_error_rel`` (mean horizontal distance
    between estimate and target, in set radii, detached).

    Examples:
        >>> controller = PoseController(embed_size=8, hidden_size=8, head_size=8)
        >>> loss = TargetEstimateLoss(controller, coeff=1.0)
        >>> # loss(rollout)["loss_target"].backward()
    """

    @dataclass
    class _AcceptedKeys:
        """Tensordict keys.

        Attributes:
            pose: the cameras' poses ``(*batch, N, 6)``.
            label: switcher labels ``(*batch, N, 1)``.
            target_position: privileged target feet position ``(*batch, 3)`` in metres.
        """

        pose: NestedKey = keys.POSE
        label: NestedKey = keys.SWITCH_LABEL
        target_position: NestedKey = keys.GT_TARGET_POSITION

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys

    def __init__(self, controller: PoseController, coeff: float = 1.0, *, reduction: str = "mean") -> None:
        super().__init__()
        self.reduction = check_choice("reduction", reduction, REDUCTIONS)
        if controller.module.ray is None:
            raise ValueError("TargetEstimateLoss needs a PoseController with ray_readout=True")
        self.controller = controller
        self.register_buffer("coeff", torch.tensor(float(coeff)))

    @property
    def in_keys(self) -> list[NestedKey]:
        return [self.tensor_keys.pose, self.tensor_keys.label, self.tensor_keys.target_position]

    @property
    def out_keys(self) -> list[str]:
        return ["loss_target", "target_error_rel"]

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass  # no value estimator

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        pose = tensordict.get(self.tensor_keys.pose)
        estimate = self.controller.module.target_estimate(pose, tensordict.get(self.tensor_keys.label))
        target = to_set_frame(tensordict.get(self.tensor_keys.target_position), pose)
        squared = ((estimate[..., :2] - target[..., :2]) ** 2).sum(-1)
        return TensorDict({"loss_target": self.coeff * self._reduce_loss(squared, tensordict),
                           "target_error_rel": squared.detach().sqrt().mean()}, batch_size=[])

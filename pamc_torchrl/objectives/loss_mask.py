"""The paper's gate as a loss mask: which camera-steps a controller's loss counts.

In the switch-gated policy each camera-step is driven by one controller
(``("agents", "controller")``: 1 vision side, 0 pose side). The loss of the controller being
trained counts only its own camera-steps. :class:`ControllerMask` writes that as a boolean loss
mask, AND-ed with the validity masks TorchRL writes (``("collector", "mask")`` of padded
trajectories), so that any TorchRL loss reading it through ``loss_mask_key`` is gated:
:class:`~pamc_torchrl.objectives.GatedA2CLoss` and :class:`~pamc_torchrl.objectives.GatedPPOLoss`
use it, and so can your own.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.policy import POSE_SIDE

__all__ = ["ControllerMask", "ControllerMaskedLoss", "GatedLossKeys", "REDUCTIONS", "TORCHRL_VALID_KEYS"]

REDUCTIONS: tuple[str, ...] = ("mean", "sum", "none")
"""The ``reduction`` every loss of :mod:`pamc_torchrl.objectives` takes (TorchRL's three, applied by
``LossModule._reduce_loss``)."""

TORCHRL_VALID_KEYS: tuple[NestedKey, ...] = (("collector", "mask"),)
"""Validity masks TorchRL writes into batches (padded trajectory steps are ``False``)."""


@dataclass
class GatedLossKeys:
    """The multi-agent defaults of a gated loss's keys (mixed into its ``_AcceptedKeys``).

    Attributes:
        advantage: GAE advantage, written by the value estimator, per camera.
        value_target: GAE return, written by the value estimator, per camera.
        value: the trained controller's value (the pose controller's by default).
        action: the executed action (its log-probability under the trained controller counts).
        reward: per-camera reward ``(B, T, N, 1)``.
        done: per-camera done ``(B, T, N, 1)``.
        terminated: per-camera terminated ``(B, T, N, 1)``.
        sample_log_prob: log-probability of the executed action at collection time.
        controller: ``(B, T, N)`` id of the controller that acted.
        loss_mask: where :class:`ControllerMask` writes its ``(B, T, N, 1)`` mask.
    """

    advantage: NestedKey = keys.ADVANTAGE
    value_target: NestedKey = keys.VALUE_TARGET
    value: NestedKey = keys.POSE_STATE_VALUE
    action: NestedKey = keys.ACTION
    reward: NestedKey = keys.REWARD
    done: NestedKey = keys.GROUP_DONE
    terminated: NestedKey = keys.GROUP_TERMINATED
    sample_log_prob: NestedKey = keys.SAMPLE_LOG_PROB
    controller: NestedKey = keys.CONTROLLER
    loss_mask: NestedKey = keys.LOSS_MASK


class ControllerMask(TensorDictModuleBase):
    """Writes ``out_key`` = (``controller_key`` == ``trained_controller``) AND TorchRL's validity masks.

    Args:
        trained_controller: the controller id that counts (0 = pose side, 1 = vision side).
        controller_key: ``(*batch, N)`` id of the controller that acted.
        out_key: where the ``(*batch, N, 1)`` bool mask goes (a loss's ``loss_mask_key``).
        valid_keys: validity masks to AND in when present (``(*batch)`` or ``(*batch, 1)``).

    Examples:
        >>> from tensordict import TensorDict
        >>> td = TensorDict({keys.CONTROLLER: torch.tensor([[0, 1, 0]])}, batch_size=[1])
        >>> ControllerMask()(td)[keys.LOSS_MASK].flatten().tolist()
        [True, False, True]
    """

    def __init__(self, trained_controller: int = POSE_SIDE, *, controller_key: NestedKey = keys.CONTROLLER,
                 out_key: NestedKey = keys.LOSS_MASK, valid_keys: Sequence[NestedKey] = TORCHRL_VALID_KEYS) -> None:
        super().__init__()
        self.trained_controller = int(trained_controller)
        self.controller_key = controller_key
        self.valid_keys = tuple(valid_keys)
        self.in_keys = [controller_key]
        self.out_keys = [out_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        mask = (tensordict.get(self.controller_key) == self.trained_controller).unsqueeze(-1)
        for key in self.valid_keys:
            valid = tensordict.get(key, None)
            if valid is not None:
                valid = valid.bool()
                while valid.ndim > tensordict.batch_dims and valid.shape[-1] == 1:  # (*batch, 1) -> (*batch)
                    valid = valid.squeeze(-1)
                mask = mask & valid.reshape(*valid.shape, *(1,) * (mask.ndim - valid.ndim))
        return tensordict.set(self.out_keys[0], mask)


class ControllerMaskedLoss:
    """Mixin of the gated TorchRL losses (:class:`~pamc_torchrl.objectives.GatedA2CLoss`,
    :class:`~pamc_torchrl.objectives.GatedPPOLoss`): put it before the TorchRL loss in the bases.

    The TorchRL loss reads its mask from ``loss_mask_key``; this keeps that attribute on
    ``tensor_keys.loss_mask`` through ``set_keys`` and builds the :class:`ControllerMask` that writes it
    for ``trained_controller`` on the current keys.
    """

    trained_controller: int

    def set_keys(self, **kwargs) -> None:
        """The TorchRL loss's ``set_keys``; ``loss_mask_key`` follows ``tensor_keys.loss_mask``."""
        super().set_keys(**kwargs)
        self.loss_mask_key = self.tensor_keys.loss_mask

    @property
    def controller_mask(self) -> ControllerMask:
        """The gate as a loss mask, on the current ``controller`` and ``loss_mask`` keys."""
        return ControllerMask(self.trained_controller, controller_key=self.tensor_keys.controller,
                              out_key=self.tensor_keys.loss_mask)

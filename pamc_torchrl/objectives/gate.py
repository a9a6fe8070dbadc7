"""The paper's gate as data: which camera-steps a controller's loss counts.

In the switch-gated policy each camera-step is driven by one controller
(``("agents", "controller")``: 1 vision side, 0 pose side). The loss of the controller being
trained counts only its own camera-steps. :class:`ControllerGate` writes that as a boolean loss
mask, AND-ed with the validity masks TorchRL writes (``("collector", "mask")`` of padded
trajectories), so that any TorchRL loss reading it through ``loss_mask_key`` is gated:
:class:`~pamc_torchrl.objectives.GatedA2CLoss` and :class:`~pamc_torchrl.objectives.GatedPPOLoss`
use it, and so can your own.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.policy import POSE_SIDE

__all__ = ["ControllerGate", "TORCHRL_VALID_KEYS"]

TORCHRL_VALID_KEYS: tuple[NestedKey, ...] = (("collector", "mask"),)
"""Validity masks TorchRL writes into batches (padded trajectory steps are ``False``)."""


class ControllerGate(TensorDictModuleBase):
    """Writes ``out_key`` = (``controller_key`` == ``trained_controller``) AND TorchRL's validity masks.

    Args:
        trained_controller: the controller id that counts (0 = pose side, 1 = vision side).
        controller_key: ``(*batch, N)`` id of the controller that acted.
        out_key: where the ``(*batch, N, 1)`` bool mask goes (a loss's ``loss_mask_key``).
        valid_keys: validity masks to AND in when present (``(*batch)`` or ``(*batch, 1)``).

    Examples:
        >>> from tensordict import TensorDict
        >>> td = TensorDict({keys.CONTROLLER: torch.tensor([[0, 1, 0]])}, batch_size=[1])
        >>> ControllerGate()(td)[keys.LOSS_MASK].flatten().tolist()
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

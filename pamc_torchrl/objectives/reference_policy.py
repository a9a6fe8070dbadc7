"""ReferencePolicyLoss: KL(reference || current) toward a frozen reference policy, where the trained controller acted.

An RL stage that starts from imitation-learned weights (the DAgger vision controller) can lose in its first
updates what imitation taught, while its critic is still poor. This loss keeps the policy near a frozen copy
of itself taken as the stage's updates begin (not in the paper): ``KL(reference || current)`` of the two
Categorical action distributions, analytic, as TorchRL's ``KLPENPPOLoss`` computes its penalty
(``torch.distributions.kl_divergence(previous_dist, current_dist)``). It is 0 where the two policies agree and
its gradient pulls only where they differ (the other pull, DAgger's imitation term toward the VirtualTracker's
labels, is :class:`~pamc_torchrl.objectives.ImitationLoss`).

It is counted where the trained controller acted (:class:`~pamc_torchrl.objectives.loss_mask.ControllerMask`
through ``loss_mask_key``, as :class:`~pamc_torchrl.objectives.GatedA2CLoss` counts its terms) and reduced by
TorchRL's ``_reduce_loss``. Its ``coeff`` is a schedulable buffer (``loss.coeff = 0.5``): the recipe decays it
to 0 (``a2c.regularizer_decay``), so the first updates are held and the later ones free.

As an auxiliary loss of :class:`~pamc_torchrl.objectives.VisionA2CLoss` it reads the logits of the A2C's own
pass (with gradients) and runs the reference once more, without gradients.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey
from torchrl.objectives import LossModule

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.policy import VISION_SIDE
from pamc_torchrl.objectives.loss_mask import REDUCTIONS, ControllerMaskedLoss
from pamc_torchrl.validation import check_choice, check_float

__all__ = ["ReferencePolicyLoss"]


class ReferencePolicyLoss(ControllerMaskedLoss, LossModule):
    """``coeff`` times KL(reference || current) of the action distributions, where the trained controller acted.

    Args:
        reference_network: the frozen reference (e.g. a copy of the
            :class:`~pamc_torchrl.modules.VisionController` taken at the start of the stage); it runs on a copy of
            the batch's inputs, without gradients, and writes ``tensor_keys.logits`` there (the key the current
            controller writes: it is a copy of it). Under ``set_recurrent_mode(True)`` it runs the ``(B, T)``
            sequences from the recurrent state stored in the batch at ``t = 0`` (the current controller's, at
            collection). ``None``: the batch holds the reference's logits at ``tensor_keys.reference_logits``.
        trained_controller: the ``("agents", "controller")`` id that counts (1 = vision side).
        coeff: factor of ``loss_reference`` (a buffer, schedulable: ``loss.coeff = 0.5``).
        reduction: ``"mean"`` (default: the mean over the counted camera-steps), ``"sum"`` or ``"none"`` (per
            camera-step, zero where not counted), through TorchRL's ``_reduce_loss``.

    Returns (``forward``): ``loss_reference``, and the detached ``reference_kl`` (mean KL(reference || current)
    over the counted camera-steps, whatever the reduction and ``coeff``) and ``reference_agreement`` (share of them
    where both policies' greedy actions agree).

    Examples:
        >>> import copy
        >>> from tensordict.nn import TensorDictModule
        >>> policy = TensorDictModule(torch.nn.Linear(6, 11), in_keys=[keys.POSE], out_keys=[keys.VISION_LOGITS])
        >>> loss = ReferencePolicyLoss(copy.deepcopy(policy).requires_grad_(False))  # the policy at the start
        >>> td = policy(TensorDict({keys.POSE: torch.randn(2, 3, 6),
        ...                         keys.CONTROLLER: torch.ones(2, 3, dtype=torch.long)}, batch_size=[2]))
        >>> float(loss(td)["loss_reference"].detach())
        0.0
    """

    @dataclass
    class _AcceptedKeys:
        """Tensordict keys of the reference loss.

        Attributes:
            logits: the current controller's logits ``(*lead, N, A)`` (with gradients).
            reference_logits: the reference's logits, read when there is no ``reference_network``.
            controller: ``(*lead, N)`` id of the controller that acted.
            loss_mask: where the :class:`~pamc_torchrl.objectives.ControllerMask` writes its ``(*lead, N, 1)`` mask.
        """

        logits: NestedKey = keys.VISION_LOGITS
        reference_logits: NestedKey = keys.REFERENCE_LOGITS
        controller: NestedKey = keys.CONTROLLER
        loss_mask: NestedKey = keys.LOSS_MASK

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys
    _schedulable_buffers = frozenset({"coeff"})

    def __init__(self, reference_network: TensorDictModuleBase | None = None, *, trained_controller: int = VISION_SIDE,
                 coeff: float = 1.0, reduction: str = "mean") -> None:
        super().__init__()
        self.reduction = check_choice("reduction", reduction, REDUCTIONS)
        self.reference_network = reference_network
        self.trained_controller = int(trained_controller)
        self.register_buffer("coeff", torch.tensor(check_float("coeff", coeff, minimum=0.0)))
        self.set_keys(**{name: getattr(self.default_keys(), name) for name in self.default_keys.__dataclass_fields__})

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    @property
    def in_keys(self) -> list[NestedKey]:
        source = (list(self.reference_network.in_keys) if self.reference_network is not None
                  else [self.tensor_keys.reference_logits])
        return list(dict.fromkeys([self.tensor_keys.logits, *source, self.tensor_keys.controller]))

    @property
    def out_keys(self) -> list[str]:
        return ["loss_reference", "reference_kl", "reference_agreement"]

    @out_keys.setter
    def out_keys(self, value) -> None:
        self._out_keys = value

    def reference_logits(self, tensordict: TensorDictBase) -> torch.Tensor:
        """The reference's logits on ``tensordict``'s inputs (no gradients)."""
        if self.reference_network is None:
            return tensordict.get(self.tensor_keys.reference_logits).detach()
        with torch.no_grad():
            inputs = tensordict.select(*self.reference_network.in_keys, strict=False).copy()
            return self.reference_network(inputs).get(self.tensor_keys.logits)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        logits = tensordict.get(self.tensor_keys.logits)
        reference = self.reference_logits(tensordict).to(logits.dtype)
        mask = self.controller_mask
        counted = mask(tensordict.select(*mask.in_keys, *mask.valid_keys, strict=False))
        kl = torch.distributions.kl_divergence(torch.distributions.Categorical(logits=reference),
                                               torch.distributions.Categorical(logits=logits)).unsqueeze(-1)
        loss = self.coeff * self._reduce_loss(kl, counted)
        with torch.no_grad():
            where = counted.get(self.tensor_keys.loss_mask).reshape(kl.shape)
            count = where.sum().clamp_min(1)
            agree = (logits.argmax(-1) == reference.argmax(-1)).unsqueeze(-1)
            metrics = {"reference_kl": torch.where(where, kl, 0.0).sum() / count,
                       "reference_agreement": (agree & where).sum().to(kl.dtype) / count}
        return TensorDict({"loss_reference": loss, **metrics}, batch_size=[])

"""Gated A2C: TorchRL's ``A2CLoss`` counted only on the camera-steps of the trained controller.

In the paper's training strategy each camera is driven by one of two controllers at every
step (``("agents", "controller")``, written by
:class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy`). The policy-gradient, value and
entropy terms of the controller being trained must only count where *that* controller acted:
in phase 1 the pose controller is trained on the blind cameras while the virtual tracker
drives the others; in phase 2 the vision controller is trained where the switcher chose it.

:class:`GatedA2CLoss` is :class:`torchrl.objectives.A2CLoss` with

* the multi-agent keys of :mod:`pamc_torchrl.envs.keys` as defaults (reward, done and
  terminated ``(B, T, N, 1)`` under ``"agents"``, the pose controller's value), and a GAE
  value estimator (``gamma``, ``lmbda``) computed per camera;
* a per-camera mask ``controller == trained_controller`` (AND TorchRL's validity masks), written
  to ``("agents", "loss_mask")`` by :class:`~pamc_torchrl.objectives.loss_mask.ControllerMask` and
  handed to ``A2CLoss`` through its ``loss_mask_key``, so each ``loss_*`` term is the mean over
  the masked camera-steps only;
* optional advantage standardisation over the masked camera-steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, ProbabilisticTensorDictSequential
from tensordict.utils import NestedKey
from torchrl.objectives import A2CLoss, LossModule
from torchrl.objectives.utils import ValueEstimators, distance_loss

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.policy import POSE_SIDE, VISION_SIDE
from pamc_torchrl.objectives.loss_mask import ControllerMask, GatedLossKeys

__all__ = ["GatedA2CLoss", "VisionA2CLoss"]

_ADVANTAGE_STD_EPS = 1e-8
"""Added to the advantage's standard deviation when standardising."""


class GatedA2CLoss(A2CLoss):
    """A2C over a camera group, counted only where ``trained_controller`` acted.

    Args:
        actor_network: the trained controller's probabilistic actor (e.g.
            :func:`~pamc_torchrl.modules.pose.make_pose_actor`); its distribution is evaluated at
            the *executed* action (``tensor_keys.action``).
        critic_network: the module writing the trained controller's value
            (``tensor_keys.value``), e.g. the :class:`~pamc_torchrl.modules.pose.PoseController`.
        trained_controller: the ``("agents", "controller")`` id that counts (0 = pose side).
        gamma: discount (authors, phase 1: 0.9).
        lmbda: GAE lambda (1 = the n-step return over the rollout, as the authors' A3C).
        normalize_advantage: standardise the advantage over the masked camera-steps.
        entropy_coeff: entropy bonus weight (authors, phase 1: 0.01).
        critic_coeff: value loss weight.
        loss_critic_type: ``"l2"``, ``"l1"`` or ``"smooth_l1"``.
        functional: see ``A2CLoss``; ``False`` (default) uses the modules as they are, which
            suits an actor and critic that share the GRU trunk.
        reuse_rollout_values: use the values the policy wrote at collection time (``tensor_keys.value``
            at the rollout's steps) instead of recomputing them; exact for A2C, which makes one
            update per batch, so the parameters have not changed since collection. Only the
            values of the ``"next"`` observations are computed.
        auxiliary_losses: losses evaluated on the outputs of the same actor forward pass, merged
            into the output (e.g. :class:`~pamc_torchrl.objectives.SwitcherLoss` on the vision
            features): the vision CNN then runs once per update instead of once per loss.
            Each sees the batch updated with everything the actor wrote (with gradients).
        **a2c_kwargs: passed to :class:`torchrl.objectives.A2CLoss`.

    Returns (``forward``): a TensorDict with ``loss_objective``, ``loss_critic``,
    ``loss_entropy`` (each a mean over the masked camera-steps), ``entropy`` (masked mean, for
    logging), ``advantage_mean`` and ``masked_fraction`` (share of camera-steps counted). Sum its
    ``loss_*`` entries with those of other losses (:class:`~pamc_torchrl.objectives.SwitcherLoss`,
    :class:`~pamc_torchrl.objectives.ImitationLoss` with the same
    :class:`~pamc_torchrl.objectives.ControllerMask` for DAgger).

    Examples:
        >>> from pamc_torchrl.modules.pose import PoseController, make_pose_actor
        >>> controller = PoseController()
        >>> loss = GatedA2CLoss(make_pose_actor(controller), controller)
        >>> # losses = loss(rollout); sum(v for k, v in losses.items() if k.startswith("loss_")).backward()
    """

    @dataclass
    class _AcceptedKeys(GatedLossKeys, A2CLoss._AcceptedKeys):
        """``A2CLoss``'s keys with the multi-agent defaults of
        :class:`~pamc_torchrl.objectives.loss_mask.GatedLossKeys`."""

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys

    def __init__(
        self,
        actor_network: ProbabilisticTensorDictSequential,
        critic_network: TensorDictModule,
        *,
        trained_controller: int = POSE_SIDE,
        gamma: float = 0.9,
        lmbda: float = 1.0,
        normalize_advantage: bool = False,
        entropy_coeff: float = 0.01,
        critic_coeff: float = 0.5,
        loss_critic_type: str = "l2",
        functional: bool = False,
        reuse_rollout_values: bool = True,
        auxiliary_losses: Sequence[LossModule] = (),
        **a2c_kwargs,
    ) -> None:
        if not 0.0 <= gamma <= 1.0 or not 0.0 <= lmbda <= 1.0:
            raise ValueError(f"gamma={gamma} and lmbda={lmbda} must be in [0, 1]")
        super().__init__(actor_network, critic_network, entropy_coeff=entropy_coeff, critic_coeff=critic_coeff,
                         loss_critic_type=loss_critic_type, functional=functional, **a2c_kwargs)
        # A2CLoss points ``action`` at the actor's own sample key; the gated loss scores the
        # executed action, and every key defaults to the multi-agent layout.
        self.set_keys(**{name: getattr(self.default_keys(), name) for name in self.default_keys.__dataclass_fields__})
        self.trained_controller = int(trained_controller)
        self.normalize_advantage = bool(normalize_advantage)
        self.gamma = float(gamma)
        self.lmbda = float(lmbda)
        self.reuse_rollout_values = bool(reuse_rollout_values)
        self.make_value_estimator(ValueEstimators.GAE, gamma=self.gamma, lmbda=self.lmbda)
        self.loss_mask_key = self.tensor_keys.loss_mask
        self._shares_trunk = (not self.functional and isinstance(actor_network, ProbabilisticTensorDictSequential)
                              and actor_network.module[0] is critic_network)
        self._shared_value: torch.Tensor | None = None
        self.auxiliary_losses = torch.nn.ModuleList(auxiliary_losses)
        self._actor_outputs: TensorDictBase | None = None
        self.controller_mask = ControllerMask(self.trained_controller, controller_key=self.tensor_keys.controller,
                                   out_key=self.tensor_keys.loss_mask)

    def make_value_estimator(self, value_type: ValueEstimators | None = None, **hyperparams) -> "GatedA2CLoss":
        """Builds the value estimator (GAE by default); it reads the values :meth:`forward` provides."""
        super().make_value_estimator(value_type, **hyperparams)
        # forward() writes the values at t and t+1 itself (reusing the rollout's values at t),
        # so the estimator must not call the critic again.
        self.value_estimator.value_network = None
        return self

    @torch.no_grad()
    def _write_values(self, tensordict: TensorDictBase) -> None:
        """Writes the critic's values at ``t`` and at ``t + 1`` (under ``"next"``).

        With ``reuse_rollout_values`` and a ``(B, T)`` rollout that carries the policy's values,
        the value at ``t + 1`` of a step that did not end its episode *is* the rollout's value at
        ``t + 1`` (same observation, same parameters), so the critic only runs on the ``"next"``
        observations of the last step and of the episode ends.
        """
        critic, key = self.critic_network, self.tensor_keys.value
        next_td = tensordict.get("next")
        reuse = self.reuse_rollout_values and tensordict.batch_dims == 2 and key in tensordict.keys(True)
        if not reuse:
            tensordict.set(key, critic(tensordict.select(*critic.in_keys).copy()).get(key))
            next_td.set(key, critic(next_td.select(*critic.in_keys).copy()).get(key))
            return
        value = tensordict.get(key).detach()  # a rollout collected with grad enabled must not leak its graph
        tensordict.set(key, value)
        done = next_td.get(self.tensor_keys.done)
        batch, steps = tensordict.batch_size
        needed = done.reshape(batch, steps, -1).any(-1)
        needed[:, -1] = True
        next_value = torch.cat([value[:, 1:], torch.zeros_like(value[:, :1])], dim=1)
        where = needed.nonzero(as_tuple=True)
        computed = critic(next_td[where].select(*critic.in_keys).copy()).get(key)
        next_value[where] = computed.to(next_value.dtype)
        next_td.set(key, next_value)

    # -------------------------------------------------------------- shared actor-critic trunk

    def _log_probs(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, torch.distributions.Distribution]:
        """Log-probability of the executed action; keeps the value when the trunk is shared.

        Same computation as ``A2CLoss._log_probs`` for a single (non-composite) action; when
        the critic is the actor's own first module (the PoseController writes logits *and*
        value), the value computed in the same forward pass is kept for :meth:`loss_critic`,
        which then needs no second pass through the GRU.
        """
        td = tensordict.select(*self.actor_network.in_keys, strict=False).copy()
        dist = self.actor_network.get_dist(td)
        action = tensordict.get(self.tensor_keys.action)
        if action.requires_grad:
            raise RuntimeError(f"tensordict stored {self.tensor_keys.action} requires grad.")
        self._shared_value = td.get(self.tensor_keys.value, None) if self._shares_trunk else None
        self._actor_outputs = td if len(self.auxiliary_losses) else None
        return dist.log_prob(action).unsqueeze(-1), dist

    def loss_critic(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, float | None]:
        """``critic_coeff * distance(value_target, value)`` per element (see ``A2CLoss.loss_critic``)."""
        value, self._shared_value = self._shared_value, None
        if value is None or self.clip_value:
            return super().loss_critic(tensordict)
        loss = distance_loss(tensordict.get(self.tensor_keys.value_target), value,
                             loss_function=self.loss_critic_type)
        return self.critic_coeff * loss, None

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        super()._forward_value_estimator_keys(**kwargs)
        if "loss_mask" in kwargs or "controller" in kwargs:
            self.loss_mask_key = self.tensor_keys.loss_mask
            if hasattr(self, "controller_mask"):
                self.controller_mask = ControllerMask(self.trained_controller, controller_key=self.tensor_keys.controller,
                                           out_key=self.tensor_keys.loss_mask)

    @property
    def in_keys(self) -> list[NestedKey]:
        return list(dict.fromkeys([*super().in_keys, self.tensor_keys.controller]))

    @property
    def out_keys(self) -> list[str]:
        extra = [k for loss in self.auxiliary_losses for k in getattr(loss, "out_keys", ())]
        return [*super().out_keys, "advantage_mean", "masked_fraction", *extra]

    @out_keys.setter
    def out_keys(self, value) -> None:
        self._out_keys = value

    def gate_mask(self, tensordict: TensorDictBase) -> torch.Tensor:
        """``(B, T, N, 1)`` bool: the camera-steps driven by the trained controller (and valid)."""
        return self.controller_mask(tensordict.select(*self.controller_mask.in_keys, *self.controller_mask.valid_keys, strict=False)).get(
            self.tensor_keys.loss_mask)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Masked A2C losses of a ``(B, T)`` rollout (see the class docstring for the outputs)."""
        tensordict = tensordict.copy()
        tensordict.set("next", tensordict.get("next").copy())
        mask = self.gate_mask(tensordict)
        tensordict.set(self.tensor_keys.loss_mask, mask)
        advantage = tensordict.get(self.tensor_keys.advantage, None)
        if advantage is None:
            self._write_values(tensordict)
            self.value_estimator(tensordict)
            advantage = tensordict.get(self.tensor_keys.advantage)
        count = mask.sum().clamp_min(1)
        advantage_mean = torch.where(mask, advantage, 0.0).sum() / count
        if self.normalize_advantage:
            var = torch.where(mask, (advantage - advantage_mean) ** 2, 0.0).sum() / count
            tensordict.set(self.tensor_keys.advantage, (advantage - advantage_mean) / (var.sqrt() + _ADVANTAGE_STD_EPS))
        out = super().forward(tensordict)
        actor_outputs, self._actor_outputs = self._actor_outputs, None
        if actor_outputs is not None:
            merged = tensordict.copy().update(actor_outputs)
            for loss in self.auxiliary_losses:
                out.update(loss(merged))
        if "loss_entropy" in out.keys():
            out.set("entropy", (-out.get("loss_entropy") / self.entropy_coeff).detach())
        out.set("advantage_mean", advantage_mean.detach())
        out.set("masked_fraction", mask.float().mean())
        return out


class VisionA2CLoss(GatedA2CLoss):
    """:class:`~pamc_torchrl.objectives.GatedA2CLoss` for the vision controller.

    The same gated A2C, counted where the vision side acted (``trained_controller=1``), with the
    vision controller's value key as default (``GatedA2CLoss`` sets its default keys, the pose
    controller's value among them, before it builds the value estimator, so the key is changed
    here, in the keys dataclass, rather than with ``set_keys`` afterwards).
    """

    @dataclass
    class _AcceptedKeys(GatedA2CLoss._AcceptedKeys):
        """``GatedA2CLoss``'s keys with the vision controller's value.

        Attributes:
            value: the vision controller's value head.
        """

        value: NestedKey = keys.VISION_STATE_VALUE

    default_keys = _AcceptedKeys

    def __init__(self, actor_network, critic_network, *, trained_controller: int = VISION_SIDE, **kwargs) -> None:
        super().__init__(actor_network, critic_network, trained_controller=trained_controller, **kwargs)

"""Gated A2C: TorchRL's ``A2CLoss`` counted only on the camera-steps of the trained controller.

In the paper's training strategy each camera is driven by one of two controllers at every
step (``("agents", "controller")``, written by
:class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy`). The policy-gradient, value and
entropy terms of the controller being trained must only count where *that* controller acted:
in phase 1 the pose controller is trained on the blind cameras while the virtual tracker
drives the others; in phase 2 the vision controller is trained where the switcher chose it.

:class:`GatedA2CLoss` is :class:`torchrl.objectives.A2CLoss` through its public hooks only:

* the multi-agent keys of :mod:`pamc_torchrl.envs.keys` as defaults (reward, done and
  terminated ``(B, T, N, 1)`` under ``"agents"``, the pose controller's value), and a GAE
  value estimator (``gamma``, ``lmbda``) computed per camera (:meth:`GatedA2CLoss.compute_advantage`);
* the gate as a loss mask: :class:`~pamc_torchrl.objectives.loss_mask.ControllerMask` writes
  ``controller == trained_controller`` (AND TorchRL's validity masks) to ``("agents", "loss_mask")``,
  which ``A2CLoss`` reads through ``loss_mask_key`` and its ``reduction``;
* one pass of the actor's trunk (the modules before its distribution) per update: the trunk
  writes the logits and, when the critic is part of it (the pose controller writes logits *and*
  value from one GRU pass), the value; ``A2CLoss``'s actor is then the distribution over those
  logits and its critic reads that value;
* optional advantage standardisation over the masked camera-steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import (ProbabilisticTensorDictSequential, TensorDictModule, TensorDictModuleBase,
                           TensorDictSequential)
from tensordict.utils import NestedKey
from torchrl.objectives import A2CLoss, LossModule
from torchrl.objectives.utils import ValueEstimators

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.policy import POSE_SIDE, VISION_SIDE
from pamc_torchrl.objectives.loss_mask import REDUCTIONS, ControllerMaskedLoss, GatedLossKeys
from pamc_torchrl.validation import check_choice, check_float

__all__ = ["GatedA2CLoss", "VisionA2CLoss"]

_ADVANTAGE_STD_EPS = 1e-8
"""Added to the advantage's standard deviation when standardising."""

def _trunk(actor_network: ProbabilisticTensorDictSequential) -> TensorDictModuleBase:
    """The actor's modules before its distribution module (what writes the logits)."""
    modules = list(actor_network.module)[:-1]
    if not modules:
        raise ValueError("GatedA2CLoss needs an actor whose modules before the distribution write its parameters "
                         "(e.g. make_pose_actor(controller)); got a distribution module alone")
    return modules[0] if len(modules) == 1 else TensorDictSequential(*modules)


class GatedA2CLoss(ControllerMaskedLoss, A2CLoss):
    """A2C over a camera group, counted only where ``trained_controller`` acted.

    Args:
        actor_network: the trained controller's probabilistic actor (e.g.
            :func:`~pamc_torchrl.modules.pose.make_pose_actor`); its distribution is evaluated at
            the *executed* action (``tensor_keys.action``).
        critic_network: the module writing the trained controller's value
            (``tensor_keys.value``), e.g. the :class:`~pamc_torchrl.modules.pose.PoseController`.
            When it is one of the actor's modules (the controller writes logits and value), the
            value comes from the actor's pass and the critic does not run again.
        trained_controller: the ``("agents", "controller")`` id that counts (0 = pose side).
        gamma: discount (authors, phase 1: 0.9).
        lmbda: GAE lambda (1 = the n-step return over the rollout, as the authors' A3C).
        normalize_advantage: standardise the advantage over the masked camera-steps.
        entropy_coeff: entropy bonus weight (authors, phase 1: 0.01).
        critic_coeff: value loss weight.
        loss_critic_type: ``"l2"``, ``"l1"`` or ``"smooth_l1"``.
        reuse_rollout_values: use the values the policy wrote at collection time (``tensor_keys.value``
            at the rollout's steps) instead of recomputing them; exact for A2C, which makes one
            update per batch, so the parameters have not changed since collection. Only the
            values of the ``"next"`` observations are computed (see :meth:`compute_advantage`).
        auxiliary_losses: losses evaluated on the outputs of the same actor pass, merged into the
            output (e.g. :class:`~pamc_torchrl.objectives.SwitcherLoss` on the vision features): the
            vision CNN then runs once per update instead of once per loss. Each sees the batch
            updated with everything the actor's trunk wrote (with gradients).
        reduction: ``"mean"`` (default: the mean over the masked camera-steps), ``"sum"`` or
            ``"none"`` (per camera-step, zero where the mask is ``False``), TorchRL's ``_reduce_loss``.
        **a2c_kwargs: passed to :class:`torchrl.objectives.A2CLoss` (``entropy_bonus``, ``samples_mc_entropy``...).

    Returns (``forward``): a TensorDict with ``loss_objective``, ``loss_critic``,
    ``loss_entropy`` (each reduced over the masked camera-steps), ``entropy`` (masked mean, for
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
        reuse_rollout_values: bool = True,
        auxiliary_losses: Sequence[LossModule] = (),
        reduction: str = "mean",
        **a2c_kwargs,
    ) -> None:
        check_float("gamma", gamma, minimum=0.0, maximum=1.0)
        check_float("lmbda", lmbda, minimum=0.0, maximum=1.0)
        check_choice("reduction", reduction, REDUCTIONS)
        if a2c_kwargs.get("clip_value") or a2c_kwargs.pop("functional", False):
            raise ValueError("GatedA2CLoss evaluates the modules as they are (functional=False) and reads the value "
                             "of the actor's pass, which clip_value would take for the rollout's")
        trunk = _trunk(actor_network)
        value_key = self.default_keys().value
        shares_trunk = value_key in trunk.out_keys
        # A2CLoss's actor is the distribution over the logits the trunk writes; its critic reads the value
        # the trunk wrote when the critic is part of the trunk (one GRU pass for both), else it runs.
        head = ProbabilisticTensorDictSequential(actor_network.module[-1])
        critic = (TensorDictModule(torch.nn.Identity(), in_keys=[value_key], out_keys=[value_key])
                  if shares_trunk else critic_network)
        super().__init__(head, critic, entropy_coeff=entropy_coeff, critic_coeff=critic_coeff,
                         loss_critic_type=loss_critic_type, functional=False, reduction=reduction, **a2c_kwargs)
        # A2CLoss points ``action`` at the actor's own sample key; the gated loss scores the
        # executed action, and every key defaults to the multi-agent layout.
        self.set_keys(**{name: getattr(self.default_keys(), name) for name in self.default_keys.__dataclass_fields__})
        self.trunk = trunk
        self.value_network = critic_network  # what computes the values GAE reads (not run when they are reused)
        self.trained_controller = int(trained_controller)
        self.normalize_advantage = bool(normalize_advantage)
        self.gamma = float(gamma)
        self.lmbda = float(lmbda)
        self.reuse_rollout_values = bool(reuse_rollout_values)
        self.auxiliary_losses = torch.nn.ModuleList(auxiliary_losses)
        self.make_value_estimator(ValueEstimators.GAE, gamma=self.gamma, lmbda=self.lmbda)

    def make_value_estimator(self, value_type: ValueEstimators | None = None, **hyperparams) -> "GatedA2CLoss":
        """Builds the value estimator (GAE by default) over ``value_network``.

        With ``reuse_rollout_values`` the estimator is built without a value network
        (``value_network=None``): :meth:`compute_advantage` writes the values at ``t`` and ``t + 1``
        and the estimator reads them. Otherwise it calls ``value_network`` itself, sequentially
        over the root and ``"next"`` observations (``deactivate_vmap``: the Bi-GRU has no ``vmap`` rule).
        """
        hyperparams.setdefault("value_network", None if self.reuse_rollout_values else self.value_network)
        hyperparams.setdefault("deactivate_vmap", True)
        return super().make_value_estimator(value_type, **hyperparams)

    @torch.no_grad()
    def compute_advantage(self, tensordict: TensorDictBase) -> TensorDictBase:
        """A copy of a ``(B, T)`` rollout with GAE's advantage and value target (:meth:`forward` calls it
        when the advantage is missing).

        With ``reuse_rollout_values`` and a ``(B, T)`` rollout that carries the policy's values, the value
        at ``t + 1`` of a step that did not end its episode *is* the rollout's value at ``t + 1`` (same
        observation, same parameters), so ``value_network`` only runs on the ``"next"`` observations of
        the last step and of the episode ends; the estimator reads the values written here.
        """
        critic, key = self.value_network, self.tensor_keys.value
        if not self.reuse_rollout_values:  # the estimator computes the values at t and t + 1 (stacked: drop the rollout's)
            tensordict = tensordict.exclude(key, ("next", *key) if isinstance(key, tuple) else ("next", key))
        tensordict = tensordict.copy()
        tensordict.set("next", tensordict.get("next").copy())  # the estimator writes there
        if self.reuse_rollout_values:
            next_td = tensordict.get("next")
            if tensordict.batch_dims == 2 and key in tensordict.keys(True):
                value = tensordict.get(key).detach()  # a rollout collected with grad enabled must not leak its graph
                done = next_td.get(self.tensor_keys.done)
                batch, steps = tensordict.batch_size
                needed = done.reshape(batch, steps, -1).any(-1)
                needed[:, -1] = True
                next_value = torch.cat([value[:, 1:], torch.zeros_like(value[:, :1])], dim=1)
                where = needed.nonzero(as_tuple=True)
                computed = critic(next_td[where].select(*critic.in_keys).copy()).get(key)
                next_value[where] = computed.to(next_value.dtype)
            else:
                value = critic(tensordict.select(*critic.in_keys).copy()).get(key)
                next_value = critic(next_td.select(*critic.in_keys).copy()).get(key)
            tensordict.set(key, value)
            next_td.set(key, next_value)
        self.value_estimator(tensordict)
        return tensordict

    @property
    def in_keys(self) -> list[NestedKey]:
        return list(dict.fromkeys([*super().in_keys, *self.trunk.in_keys, *self.value_network.in_keys,
                                   self.tensor_keys.controller]))

    @property
    def out_keys(self) -> list[str]:
        extra = [k for loss in self.auxiliary_losses for k in getattr(loss, "out_keys", ())]
        return [*super().out_keys, "advantage_mean", "masked_fraction", *extra]

    @out_keys.setter
    def out_keys(self, value) -> None:
        self._out_keys = value

    def gate_mask(self, tensordict: TensorDictBase) -> torch.Tensor:
        """``(B, T, N, 1)`` bool: the camera-steps driven by the trained controller (and valid)."""
        mask = self.controller_mask
        return mask(tensordict.select(*mask.in_keys, *mask.valid_keys, strict=False)).get(self.tensor_keys.loss_mask)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Masked A2C losses of a ``(B, T)`` rollout (see the class docstring for the outputs)."""
        if self.tensor_keys.advantage not in tensordict.keys(True):
            tensordict = self.compute_advantage(tensordict)
        else:
            tensordict = tensordict.copy()
        mask = self.gate_mask(tensordict)
        tensordict.set(self.tensor_keys.loss_mask, mask)
        advantage = tensordict.get(self.tensor_keys.advantage)
        count = mask.sum().clamp_min(1)
        advantage_mean = torch.where(mask, advantage, 0.0).sum() / count
        if self.normalize_advantage:
            var = torch.where(mask, (advantage - advantage_mean) ** 2, 0.0).sum() / count
            tensordict.set(self.tensor_keys.advantage, (advantage - advantage_mean) / (var.sqrt() + _ADVANTAGE_STD_EPS))
        # the actor's trunk, once, with gradients: logits (and the value, when the critic is in it)
        trunk_out = self.trunk(tensordict.select(*self.trunk.in_keys, strict=False).copy())
        tensordict.update(trunk_out.select(*self.trunk.out_keys, strict=False))
        out = super().forward(tensordict)
        for loss in self.auxiliary_losses:
            out.update(loss(tensordict))
        if "loss_entropy" in out.keys():
            entropy = -out.get("loss_entropy").detach() / self.entropy_coeff
            out.set("entropy", entropy if self.reduction == "mean" else entropy.sum() / count)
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

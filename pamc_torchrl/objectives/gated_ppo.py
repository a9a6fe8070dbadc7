"""Gated PPO: TorchRL's ``ClipPPOLoss`` counted only on the camera-steps of the trained controller.

Not in the paper (which trains with A3C, see :class:`~pamc_torchrl.objectives.GatedA2CLoss`);
for users who prefer PPO's several epochs per batch. Two things make ``ClipPPOLoss`` work on
the switch-gated rollouts, and this class does both:

* the critic (the pose controller's bidirectional GRU over the cameras) has no ``vmap`` rule,
  so GAE runs with ``deactivate_vmap=True``;
* the value the policy wrote at collection time is dropped before GAE, which computes the
  values at ``t`` and ``t + 1`` itself (the rollout carries the value at ``t`` but not under
  ``"next"``, and GAE stacks the two).

The loss mask is :class:`~pamc_torchrl.objectives.loss_mask.ControllerMask`, read through
``loss_mask_key``, AND-ed with TorchRL's validity masks.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import ProbabilisticTensorDictSequential, TensorDictModule
from tensordict.utils import NestedKey
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.utils import ValueEstimators

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.policy import POSE_SIDE
from pamc_torchrl.objectives.loss_mask import REDUCTIONS, ControllerMaskedLoss, GatedLossKeys
from pamc_torchrl.validation import check_choice, check_float

__all__ = ["GatedPPOLoss"]


class GatedPPOLoss(ControllerMaskedLoss, ClipPPOLoss):
    """``ClipPPOLoss`` over a camera group, counted only where ``trained_controller`` acted.

    Args:
        actor_network: the trained controller's probabilistic actor (e.g. ``policy.pose`` of
            :func:`~pamc_torchrl.modules.make_phase1_policy`); evaluated at the executed action.
        critic_network: the module writing ``tensor_keys.value`` (e.g. the ``PoseController``).
        trained_controller: the ``("agents", "controller")`` id that counts (0 = pose side).
        gamma: discount.
        lmbda: GAE lambda.
        reduction: ``"mean"`` (default: over the masked camera-steps), ``"sum"`` or ``"none"``, through
            TorchRL's ``_reduce_loss``.
        **ppo_kwargs: passed to :class:`torchrl.objectives.ClipPPOLoss` (``clip_epsilon``,
            ``entropy_coeff``, ``critic_coeff``, ``normalize_advantage``...).

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> from pamc_torchrl.modules import PoseController, make_phase1_policy
        >>> from pamc_torchrl.evaluation import make_tracking_env
        >>> base = PoseTrackingEnv("garden", num_envs=2, seed=0)
        >>> controller = PoseController()
        >>> policy = make_phase1_policy(base, controller, seed=0)
        >>> import torch
        >>> with torch.no_grad():  # collected as a collector does, without gradients
        ...     batch = make_tracking_env(base, policy).rollout(5, policy)
        >>> losses = GatedPPOLoss(policy.pose, controller)(batch)
        >>> sorted(k for k in losses.keys() if k.startswith("loss_"))
        ['loss_critic', 'loss_entropy', 'loss_objective']
    """

    @dataclass
    class _AcceptedKeys(GatedLossKeys, ClipPPOLoss._AcceptedKeys):
        """``ClipPPOLoss``'s keys with the multi-agent defaults of
        :class:`~pamc_torchrl.objectives.loss_mask.GatedLossKeys`."""

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys

    def __init__(self, actor_network: ProbabilisticTensorDictSequential, critic_network: TensorDictModule, *,
                 trained_controller: int = POSE_SIDE, gamma: float = 0.9, lmbda: float = 0.95,
                 reduction: str = "mean", **ppo_kwargs) -> None:
        super().__init__(actor_network, critic_network, reduction=check_choice("reduction", reduction, REDUCTIONS),
                         **ppo_kwargs)
        self.set_keys(**{name: getattr(self.default_keys(), name) for name in self.default_keys.__dataclass_fields__})
        self.trained_controller = int(trained_controller)
        self.make_value_estimator(ValueEstimators.GAE, gamma=check_float("gamma", gamma, minimum=0.0, maximum=1.0),
                                  lmbda=check_float("lmbda", lmbda, minimum=0.0, maximum=1.0), deactivate_vmap=True)

    @torch.no_grad()
    def compute_advantage(self, tensordict: TensorDictBase) -> TensorDictBase:
        """A copy of a ``(B, T)`` rollout with GAE's advantage and value target (call it once per
        batch before PPO's epochs of minibatches; :meth:`forward` calls it when they are missing).

        The rollout's own values are dropped first: GAE computes them at ``t`` and ``t + 1``.
        """
        value = self.tensor_keys.value
        next_value = ("next", *value) if isinstance(value, tuple) else ("next", value)
        tensordict = tensordict.exclude(value, next_value)
        tensordict.set("next", tensordict.get("next").copy())  # GAE writes there; the input stays as it was
        self.value_estimator(tensordict, params=self.critic_network_params,
                             target_params=self.target_critic_network_params)
        return tensordict

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """The gated PPO losses of a ``(B, T)`` rollout, or of a minibatch of :meth:`compute_advantage`'s output."""
        if self.tensor_keys.advantage not in tensordict.keys(True):
            tensordict = self.compute_advantage(tensordict)
        return super().forward(self.controller_mask(tensordict.copy()))

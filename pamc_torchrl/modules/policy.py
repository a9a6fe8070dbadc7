"""SwitchGatedPolicy: ``a_i = a_i^v if g_i = 1 else a_i^p`` over a camera group.

The policy runs three parts in order and combines their proposals:

1. the **vision side** writes ``a^v`` at ``("agents", "vision_action")`` (and, when it is
   stochastic, its log-probability at ``("agents", "vision_action_log_prob")``); phase 1 uses
   the :class:`~pamc_torchrl.modules.VirtualTracker`, phase 2 the learned vision controller;
2. the **switcher** writes the labels ``g`` at ``("agents", "switch_label")`` (it runs after
   the vision side because the learned switcher reads the vision features);
3. the **pose side** reads poses and labels and writes ``a^p`` at ``("agents", "pose_action")``
   (the :class:`~pamc_torchrl.modules.pose.PoseController` actor, or a baseline of
   :mod:`pamc_torchrl.modules.baselines`).

It then writes the executed ``("agents", "action")``, the acting controller
``("agents", "controller")`` (1 = vision side, 0 = pose side) and the log-probability of the
executed action ``("agents", "action_log_prob")`` (a deterministic side contributes 0).
Exploration follows tensordict's interaction type: collectors sample the stochastic sides
(``"random"``), ``env.rollout`` and evaluation take the mode unless told otherwise.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.oracle import VirtualTracker
from pamc_torchrl.modules.pose import PoseController, make_pose_actor
from pamc_torchrl.modules.switchers import RandomSwitcher

__all__ = ["SwitchGatedPolicy", "VISION_SIDE", "POSE_SIDE", "make_phase1_policy"]

VISION_SIDE = 1
"""``("agents", "controller")`` id of a camera-step driven by the vision side."""
POSE_SIDE = 0
"""``("agents", "controller")`` id of a camera-step driven by the pose side."""

_VISION_LABEL_ABOVE = 0.5
"""Switch labels are 0 (pose side) or 1 (vision side); this only decodes them. Where a switcher
turns a probability into a label, the threshold is its own (``LearnedSwitcher.threshold``)."""


class SwitchGatedPolicy(TensorDictModuleBase):
    """Composes a vision-side controller, a switcher and a pose-side controller into one policy.

    Args:
        vision: module writing ``vision_action_key`` (optionally ``vision_log_prob_key``).
        switcher: module writing ``label_key``.
        pose: module reading ``label_key`` and writing ``pose_action_key`` (optionally
            ``pose_log_prob_key``).
        vision_refiner: optional module run after the three parts that may rewrite ``vision_action_key`` on the
            cameras the switcher calls seeing (an evaluation-time part, e.g.
            :class:`~pamc_torchrl.modules.zoom_governor.ZoomGovernor`; the executed action keeps the vision
            controller's log-probability).
        action_key: executed action (the env's action key).
        controller_key: which side acted per camera.
        log_prob_key: log-probability of the executed action.
        label_key, vision_action_key, pose_action_key, vision_log_prob_key, pose_log_prob_key:
            where the parts write.

    Examples:
        >>> from torchrl.envs import TransformedEnv
        >>> from torchrl.modules.utils import get_env_transforms_from_module
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> base = PoseTrackingEnv("garden", num_envs=2, num_cameras=4, seed=0)
        >>> policy = make_phase1_policy(base, PoseController(), seed=0)
        >>> env = TransformedEnv(base, get_env_transforms_from_module(policy))
        >>> td = env.rollout(5, policy)
        >>> td[keys.CONTROLLER].shape
        torch.Size([2, 5, 4])
    """

    def __init__(
        self,
        vision: TensorDictModuleBase,
        switcher: TensorDictModuleBase,
        pose: TensorDictModuleBase,
        *,
        vision_refiner: TensorDictModuleBase | None = None,
        action_key=keys.ACTION,
        controller_key=keys.CONTROLLER,
        log_prob_key=keys.SAMPLE_LOG_PROB,
        label_key=keys.SWITCH_LABEL,
        vision_action_key=keys.VISION_ACTION,
        pose_action_key=keys.POSE_ACTION,
        vision_log_prob_key=keys.VISION_LOG_PROB,
        pose_log_prob_key=keys.POSE_LOG_PROB,
    ) -> None:
        super().__init__()
        self.vision = vision
        self.switcher = switcher
        self.pose = pose
        self.vision_refiner = vision_refiner
        self.action_key = action_key
        self.controller_key = controller_key
        self.log_prob_key = log_prob_key
        self.label_key = label_key
        self.vision_action_key = vision_action_key
        self.pose_action_key = pose_action_key
        self.vision_log_prob_key = vision_log_prob_key
        self.pose_log_prob_key = pose_log_prob_key
        parts = (vision, switcher, pose) + (() if vision_refiner is None else (vision_refiner,))
        produced = {k for part in parts for k in part.out_keys}
        external = [k for part in parts for k in part.in_keys if k not in produced]
        self.in_keys = list(dict.fromkeys(external))
        self.out_keys = list(dict.fromkeys([*vision.out_keys, *switcher.out_keys, *pose.out_keys, action_key,
                                            controller_key, log_prob_key]))
        for part, key in ((vision, vision_action_key), (switcher, label_key), (pose, pose_action_key)):
            if key not in part.out_keys:
                raise ValueError(f"{type(part).__name__} must write {key}; its out_keys are {part.out_keys}")

    def _log_prob(self, tensordict: TensorDictBase, key, like: torch.Tensor) -> torch.Tensor:
        value = tensordict.get(key, None)
        if value is None:  # deterministic side: the executed action had probability 1
            return torch.zeros(like.shape, dtype=torch.float32, device=like.device)
        return value

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.vision(tensordict)
        tensordict = self.switcher(tensordict)
        tensordict = self.pose(tensordict)
        if self.vision_refiner is not None:
            tensordict = self.vision_refiner(tensordict)
        vision_action = tensordict.get(self.vision_action_key)
        pose_action = tensordict.get(self.pose_action_key)
        label = tensordict.get(self.label_key)
        sees = label.reshape(pose_action.shape) > _VISION_LABEL_ABOVE
        controller = torch.where(sees, VISION_SIDE, POSE_SIDE).to(torch.long)
        action = torch.where(sees, vision_action, pose_action)
        log_prob = torch.where(sees, self._log_prob(tensordict, self.vision_log_prob_key, vision_action),
                               self._log_prob(tensordict, self.pose_log_prob_key, pose_action))
        tensordict.set(self.action_key, action)
        tensordict.set(self.controller_key, controller)
        tensordict.set(self.log_prob_key, log_prob)
        return tensordict


def make_phase1_policy(
    env,
    pose_side: PoseController | TensorDictModuleBase,
    *,
    switcher: TensorDictModuleBase | None = None,
    mode: str = "episode",
    seed: int | None = None,
) -> SwitchGatedPolicy:
    """The paper's phase-1 system: VirtualTracker on seeing cameras, ``pose_side`` on blind ones.

    Args:
        env: a tracking env (its rig, reward constants and number of cameras are used).
        pose_side: a :class:`PoseController` (wrapped into its Categorical actor) or any module
            writing ``("agents", "pose_action")``, e.g. a baseline.
        switcher: labels; ``None``: a :class:`RandomSwitcher` with ``mode`` and ``seed``.
        mode: random switcher mode (``"episode"`` or ``"step"``).
        seed: which labels the random switcher draws. Either way it follows the env's generator
            (``None``: it draws from it; a seed: each draw mixes the seed with one number of it,
            see :class:`RandomSwitcher`), so ``env.set_seed(s)`` makes the whole rollout repeat
            (labels included), as TorchRL users expect of ``set_seed``. A ``switcher`` passed in
            keeps its own generator: ``RandomSwitcher(N, seed=s)`` alone goes on between rollouts
            until its ``set_seed`` restarts it.
    """
    base = getattr(env, "base_env", env)
    vision = VirtualTracker.from_env(base, out_keys=[keys.VISION_ACTION])
    if switcher is None:
        switcher = RandomSwitcher(num_cameras=base.num_cameras, mode=mode, seed=seed,
                                  generator=getattr(base, "generator", None))
    if isinstance(pose_side, PoseController):
        pose_side = make_pose_actor(pose_side)
    return SwitchGatedPolicy(vision, switcher, pose_side)

"""Label sources: switchers that write ``("agents", "switch_label")`` from a draw or from ground truth.

* :class:`RandomSwitcher` (phase 1) draws the labels at random. Its state (the current labels) lives in the
  TensorDict, not in Python: it reads ``"is_init"`` from TorchRL's :class:`~torchrl.envs.transforms.InitTracker`
  and its previous labels, which a :class:`~torchrl.envs.transforms.TensorDictPrimer`
  (:meth:`RandomSwitcher.make_tensordict_primer`) carries from step to step. It therefore works in
  ``env.rollout`` and in collectors alike.
* :class:`GroundTruthSwitcher` copies the env's ``gt_visible``: the ideal switcher, an evaluation reference.
* :class:`FalseSeeingSwitcher` (phase 1) gives the ground-truth labels plus false "seeing" episodes of the kind
  a learned switcher makes, so that the pose controller learns to live with them.

They read privileged ground truth or nothing at all, so none of them is a deployable part of a policy.
"""

from __future__ import annotations

from typing import Literal

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Bounded, Composite, TensorSpec, Unbounded
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.validation import check_seed
from pamc_torchrl.world.rig import ACTION_NAMES, NUM_ACTIONS

__all__ = ["SWITCH_MODES", "RandomSwitcher", "GroundTruthSwitcher", "FalseSeeingSwitcher"]

#: ``"episode"``: labels drawn at each reset and kept for the episode (authors' code);
#: ``"step"``: labels redrawn at every step (the paper's text);
#: ``"occlusion"``: the env's ground-truth visibility at every step (not random: the blind cameras
#: are the occluded ones, as a perfect phase-2 switcher would say).
SWITCH_MODES: tuple[str, ...] = ("episode", "step", "occlusion")

_ROOT_RESET_KEY = "_reset"
"""The envs have reset flags at the root and in the group; the labels follow the root (per world) one."""


_KEEP_STILL = ACTION_NAMES.index("keep_still")
"""The action a falsely seeing camera takes when it does not drift."""


_MIX_MULTIPLIER = 0x9E3779B97F4A7C15
"""Odd 64-bit constant (2**64 / golden ratio) that spreads a switcher's seed over its draws' seeds."""


def _reseed(generator: torch.Generator, seed: int | None) -> None:
    """Seeds ``generator`` with ``seed`` (``None``: a random seed)."""
    seed = check_seed("seed", seed)
    if seed is None:
        generator.seed()
    else:
        generator.manual_seed(seed)


def _group_spec(key, leaf: TensorSpec, num_cameras: int) -> tuple[str, TensorSpec]:
    """``(root name, spec)`` of a per-camera leaf at ``key``, nested in Composites that carry the camera
    dimension, so that the group sub-TensorDict keeps its ``(*batch, N)`` batch size (a flat nested key
    would not)."""
    key = (key,) if isinstance(key, str) else tuple(key)
    spec = leaf
    for name in reversed(key[1:]):
        spec = Composite({name: spec}, shape=(num_cameras,))
    return key[0], spec


class RandomSwitcher(TensorDictModuleBase):
    """Random switcher labels for phase-1 training and evaluation.

    * ``mode="episode"``: at each reset of a world, ``k`` of its cameras are blind (``g = 0``),
      the others see (``g = 1``); ``k`` is uniform in ``[min_blind, max_blind]`` (default
      ``1 .. N-1``: at least one camera to follow, at least one to train) and the blind cameras
      are a uniformly random subset. The labels stay until the world's next reset.
    * ``mode="step"``: every step each camera sees with probability ``see_probability``
      independently; if none sees, one random camera is made to see.
    * ``mode="occlusion"``: the label is the env's ``gt_visible`` at every step, so the blind
      cameras are those that cannot see the target (behind an obstacle, out of view). This
      trains the pose side on the occlusions of the maps, long and correlated with the target's
      place, which the random modes do not produce; every camera may be blind at once.

    Args:
        num_cameras: cameras per world ``N`` (the primer's shape).
        mode: one of :data:`SWITCH_MODES`.
        min_blind: fewest blind cameras per episode (episode mode).
        max_blind: most blind cameras per episode (episode mode); ``None``: ``N - 1``.
        see_probability: probability that a camera sees at a step (step mode).
        seed: seed of the switcher's own ``torch.Generator`` (``None``: random); with ``generator``,
            which labels the switcher draws from it (see below).
        generator: draw from this generator instead of an own one, e.g. the env's
            :attr:`~pamc_torchrl.envs.base.TrackingEnvBase.generator`: ``env.set_seed(s)`` then
            re-seeds the labels too, and a rollout after it repeats. With a ``seed`` as well (as
            :func:`~pamc_torchrl.modules.policy.make_phase1_policy` builds it), every draw takes one
            number from ``generator`` and mixes it with ``seed``: the labels still repeat after
            ``env.set_seed(s)``, and two seeds give two label streams on the same env.
        label_key: output key.
        init_key: the root ``(*batch, 1)`` episode-start flag written by ``InitTracker``.
        visible_key: the env's ``(*batch, N, 1)`` bool visibility (occlusion mode).

    Repeatability: TorchRL's ``env.set_seed`` seeds the env's generator only. A switcher with
    a ``generator`` (the env's) follows it, so two rollouts after ``env.set_seed(s)`` get the same
    labels. A switcher with only a ``seed`` keeps its own stream, independent of the env (as
    :func:`~pamc_torchrl.evaluation.runners.evaluate_gated_system` wants: the same blind cameras
    whatever the pose side is): it goes on between rollouts, and only :meth:`set_seed` restarts it.

    Examples:
        >>> from torchrl.envs import TransformedEnv, InitTracker
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> switcher = RandomSwitcher(num_cameras=4, seed=0)
        >>> env = TransformedEnv(PoseTrackingEnv("garden", num_envs=2, seed=0),
        ...                      InitTracker()).append_transform(switcher.make_tensordict_primer())
        >>> switcher(env.reset())[keys.SWITCH_LABEL].shape
        torch.Size([2, 4, 1])
    """

    def __init__(
        self,
        num_cameras: int,
        mode: Literal["episode", "step", "occlusion"] = "episode",
        min_blind: int = 1,
        max_blind: int | None = None,
        see_probability: float = 0.5,
        seed: int | None = None,
        label_key=keys.SWITCH_LABEL,
        init_key=keys.IS_INIT,
        generator: torch.Generator | None = None,
        visible_key=keys.GT_VISIBLE,
    ) -> None:
        super().__init__()
        if int(num_cameras) < 2:
            raise ValueError(f"num_cameras={num_cameras} must be >= 2")
        if mode not in SWITCH_MODES:
            raise ValueError(f"mode={mode!r} is not a switcher mode; valid modes: {SWITCH_MODES}")
        max_blind = num_cameras - 1 if max_blind is None else int(max_blind)
        if not 0 <= min_blind <= max_blind <= num_cameras - 1:
            raise ValueError(f"need 0 <= min_blind <= max_blind <= num_cameras - 1 (at least one camera sees), "
                             f"got min_blind={min_blind}, max_blind={max_blind}, num_cameras={num_cameras}")
        if not 0.0 <= see_probability <= 1.0:
            raise ValueError(f"see_probability={see_probability} must be in [0, 1]")
        self.num_cameras = int(num_cameras)
        self.mode = mode
        self.min_blind = int(min_blind)
        self.max_blind = max_blind
        self.see_probability = float(see_probability)
        self.label_key = label_key
        self.init_key = init_key
        self.visible_key = visible_key
        self.in_keys = {"episode": [init_key, label_key], "step": [], "occlusion": [visible_key]}[mode]
        self.out_keys = [label_key]
        self._follow: torch.Generator | None = None
        """The generator a seeded switcher mixes into every draw (``generator`` and ``seed``)."""
        self._mix_seed = 0
        if generator is not None and seed is not None:
            self._follow = generator
            self._generator = torch.Generator(device=generator.device)
            self.set_seed(seed)
        else:
            self._generator = generator if generator is not None else torch.Generator()
            if generator is None:
                self.set_seed(seed)

    def set_seed(self, seed: int | None) -> None:
        """Re-seeds the switcher's own generator (``None``: a random seed).

        A switcher that follows a ``generator`` with a ``seed`` takes ``seed`` as its new mixing
        seed instead: its labels still follow ``generator``.
        """
        if self._follow is None:
            _reseed(self._generator, seed)
            return
        seed = check_seed("seed", seed)
        self._mix_seed = torch.Generator().seed() if seed is None else int(seed)

    def _next_generator(self) -> torch.Generator:
        """The generator of the next draw: the own or shared one, or (following) one seeded from both."""
        if self._follow is not None:
            g = self._follow
            drawn = int(torch.randint(0, 2**62, (), generator=g, device=g.device))
            self._generator.manual_seed((self._mix_seed * _MIX_MULTIPLIER + drawn) % 2**64)
        return self._generator

    # ------------------------------------------------------------------ drawing

    def _draw_episode(self, batch: int) -> torch.Tensor:
        n, g = self.num_cameras, self._next_generator()
        blind = torch.randint(self.min_blind, self.max_blind + 1, (batch, 1), generator=g, device=g.device)
        rank = torch.rand(batch, n, generator=g, device=g.device).argsort(dim=-1).argsort(dim=-1)
        return (rank >= blind).float()

    def _draw_step(self, batch: int) -> torch.Tensor:
        n, g = self.num_cameras, self._next_generator()
        sees = torch.rand(batch, n, generator=g, device=g.device) < self.see_probability
        forced = torch.nn.functional.one_hot(torch.randint(0, n, (batch,), generator=g, device=g.device), n).bool()
        sees = torch.where(sees.any(-1, keepdim=True), sees, forced)
        return sees.float()

    def draw(self, batch: int) -> torch.Tensor:
        """``(batch, N)`` fresh labels (on the generator's device) according to ``mode``."""
        return self._draw_episode(batch) if self.mode == "episode" else self._draw_step(batch)

    # ------------------------------------------------------------------ module API

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.mode == "occlusion":
            return tensordict.set(self.label_key, tensordict.get(self.visible_key).float())
        batch_shape = tensordict.batch_size
        flat = batch_shape.numel()
        device = tensordict.device
        fresh = self.draw(flat).reshape(*batch_shape, self.num_cameras, 1)
        if device is not None:
            fresh = fresh.to(device)
        if self.mode == "step":
            return tensordict.set(self.label_key, fresh)
        previous = tensordict.get(self.label_key, None)
        is_init = tensordict.get(self.init_key, None)
        if previous is None:
            return tensordict.set(self.label_key, fresh)
        if is_init is None:
            raise KeyError(
                f"RandomSwitcher(mode='episode') found previous labels at {self.label_key} but no {self.init_key!r} "
                "flag, so it cannot tell where episodes start. Add torchrl.envs.InitTracker() and "
                "switcher.make_tensordict_primer() to the env (torchrl.modules.utils.get_env_transforms_from_module(policy) "
                "builds both)."
            )
        if previous.shape[-2] != self.num_cameras:
            raise ValueError(f"{self.label_key} has {previous.shape[-2]} cameras; this switcher was made for "
                             f"num_cameras={self.num_cameras}")
        init = is_init.reshape(*batch_shape, 1, 1).to(torch.bool)
        return tensordict.set(self.label_key, torch.where(init, fresh, previous.to(fresh.dtype)))

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the labels in the env's specs and carries them across steps."""
        root, spec = _group_spec(self.label_key, Bounded(0.0, 1.0, shape=(self.num_cameras, 1)), self.num_cameras)
        return TensorDictPrimer({root: spec}, expand_specs=True, reset_key=_ROOT_RESET_KEY)

    def extra_repr(self) -> str:
        return (f"num_cameras={self.num_cameras}, mode={self.mode!r}, blind={self.min_blind}..{self.max_blind}, "
                f"see_probability={self.see_probability}")


class GroundTruthSwitcher(TensorDictModuleBase):
    """The ideal switcher: the label is the env's ground-truth visibility ``gt_visible``.

    It reads privileged ground truth, like the VirtualTracker, so it is an evaluation
    reference (the "ours with a ground-truth gate" row), never a deployable component.

    Args:
        visible_key: the env's ``(*batch, N, 1)`` bool visibility.
        label_key: output key.

    Examples:
        >>> from tensordict import TensorDict
        >>> td = TensorDict({keys.GT_VISIBLE: torch.tensor([[True], [False]])}, batch_size=[2])
        >>> GroundTruthSwitcher()(td)[keys.SWITCH_LABEL].squeeze(-1)
        tensor([1., 0.])
    """

    def __init__(self, visible_key=keys.GT_VISIBLE, label_key=keys.SWITCH_LABEL) -> None:
        super().__init__()
        self.in_keys = [visible_key]
        self.out_keys = [label_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return tensordict.set(self.out_keys[0], tensordict.get(self.in_keys[0]).float())


class FalseSeeingSwitcher(TensorDictModuleBase):
    """Phase-1 labels that err like a learned switcher: occlusion labels plus false "seeing" episodes.

    The learned switcher of phase 2 sometimes calls a camera seeing while it is not: for a few steps
    after the person slips behind something (the label lags), and sometimes for a hundred steps,
    while the vision controller stares at a distractor. Such a camera is vision-driven, so its pose
    points away from the person while its label says "here", and the pose controller, trained only
    with honest labels, trusts it: on the rendered ``corridor`` validation worlds the honestly blind
    cameras are 3.6 deg off when no camera of their world is falsely seeing and 14-32 deg off when one
    is (``docs/runs/families/false_seeing/``). This switcher trains the pose controller with that error
    in its inputs.

    The label is the env's ``gt_visible`` (``RandomSwitcher(mode="occlusion")``), except for cameras in
    a false "seeing" episode: they are labelled 1 while hidden, and their vision-side action
    (``("agents", "vision_action")``, which the phase-1 VirtualTracker has already written) is replaced
    by that of a vision controller that lost the person: keep still, or with probability ``drift`` a
    uniformly random action. An episode starts on a hidden camera-step with probability
    ``start_on_loss`` on the step the camera loses the target and ``start_probability`` on any other;
    it is long (mean ``long_mean_steps``) with probability ``long_fraction``, else short (mean
    ``short_mean_steps``), and ends when the camera sees again. The defaults follow what the shipped
    switcher does on the validation families (about 0.4-0.7 of losses are answered late, median
    length 1 step, and in ``corridor`` 62 % of the false camera-steps lie in episodes longer than 20).

    The state lives in the TensorDict at ``state_key`` (``(*batch, N, 3)``), carried from step to step
    by :meth:`make_tensordict_primer` (``get_env_transforms_from_module(policy)`` finds it) and
    cleared by ``"is_init"``. Place it after the vision side (as
    :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy` does).

    Args:
        num_cameras: cameras per world ``N`` (the primer's shape).
        start_on_loss: probability that a false episode starts on the step a camera loses the target.
        start_probability: probability that one starts on any other hidden camera-step.
        short_mean_steps: mean length of a short episode (geometric, >= 1).
        long_mean_steps: mean length of a long episode (geometric, >= 1).
        long_fraction: share of the episodes that are long.
        drift: per-step probability that a falsely seeing camera takes a random action instead of
            keeping still.
        seed: seed of the switcher's own generator (``None``: random).
        visible_key, init_key, vision_action_key, label_key, state_key: keys read and written.

    Examples:
        >>> from tensordict import TensorDict
        >>> switcher = FalseSeeingSwitcher(num_cameras=2, start_on_loss=1.0, seed=0)
        >>> td = TensorDict({keys.GT_VISIBLE: torch.tensor([[[True], [False]]]),
        ...                  keys.VISION_ACTION: torch.tensor([[3, 4]])}, batch_size=[1])
        >>> switcher(td)[keys.SWITCH_LABEL].squeeze(-1)
        tensor([[1., 0.]])
    """

    def __init__(
        self,
        num_cameras: int,
        start_on_loss: float = 0.5,
        start_probability: float = 0.03,
        short_mean_steps: float = 2.0,
        long_mean_steps: float = 60.0,
        long_fraction: float = 0.1,
        drift: float = 0.2,
        seed: int | None = None,
        visible_key=keys.GT_VISIBLE,
        init_key=keys.IS_INIT,
        vision_action_key=keys.VISION_ACTION,
        label_key=keys.SWITCH_LABEL,
        state_key=keys.FALSE_SEEING_STATE,
    ) -> None:
        super().__init__()
        if int(num_cameras) < 2:
            raise ValueError(f"num_cameras={num_cameras} must be >= 2")
        self.num_cameras = int(num_cameras)
        for name, value in (("start_on_loss", start_on_loss), ("start_probability", start_probability),
                            ("long_fraction", long_fraction), ("drift", drift)):
            if not 0.0 <= float(value) <= 1.0:
                raise ValueError(f"{name}={value} must be in [0, 1]")
        for name, value in (("short_mean_steps", short_mean_steps), ("long_mean_steps", long_mean_steps)):
            if not float(value) >= 1.0:
                raise ValueError(f"{name}={value} must be >= 1 (a geometric length in steps)")
        self.start_on_loss = float(start_on_loss)
        self.start_probability = float(start_probability)
        self.short_mean_steps = float(short_mean_steps)
        self.long_mean_steps = float(long_mean_steps)
        self.long_fraction = float(long_fraction)
        self.drift = float(drift)
        self.state_key = state_key
        self.in_keys = [visible_key, init_key, vision_action_key, state_key]
        self.out_keys = [label_key, vision_action_key, state_key]
        self._generator = torch.Generator()
        self.set_seed(seed)

    def set_seed(self, seed: int | None) -> None:
        """Re-seeds the switcher's generator (``None``: a random seed)."""
        _reseed(self._generator, seed)

    def _uniform(self, like: torch.Tensor) -> torch.Tensor:
        return torch.rand(like.shape, generator=self._generator).to(like.device)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        visible_key, init_key, action_key, state_key = self.in_keys
        visible = tensordict.get(visible_key).bool()  # (*batch, N, 1)
        state = tensordict.get(state_key, None)
        if state is None:
            state = torch.zeros(*visible.shape[:-1], 3, device=visible.device)
        is_init = tensordict.get(init_key, None)
        if is_init is not None:
            init = is_init.reshape(*visible.shape[:-2], 1, 1).bool()
            state = torch.where(init, torch.zeros_like(state), state)
        was_false, saw, end_probability = state[..., 0:1] > 0.5, state[..., 1:2] > 0.5, state[..., 2:3]
        start_p = torch.where(saw, self.start_on_loss, self.start_probability)
        start = ~visible & ~was_false & (self._uniform(visible) < start_p)
        long = self._uniform(visible) < self.long_fraction
        fresh_end = torch.where(long, 1.0 / self.long_mean_steps, 1.0 / self.short_mean_steps)
        keep = ~visible & was_false & (self._uniform(visible) >= end_probability)
        false = start | keep
        end_probability = torch.where(start, fresh_end, torch.where(keep, end_probability, 0.0))
        action = tensordict.get(action_key)
        lost_action = torch.where(self._uniform(action) < self.drift,
                                  torch.randint(0, NUM_ACTIONS, action.shape, generator=self._generator).to(action),
                                  torch.full_like(action, _KEEP_STILL))
        tensordict.set(action_key, torch.where(false[..., 0], lost_action, action))
        tensordict.set(state_key, torch.cat([false.float(), visible.float(), end_probability], dim=-1))
        return tensordict.set(self.out_keys[0], (visible | false).float())

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the state in the env's specs and carries it across steps."""
        n = self.num_cameras
        specs: dict[str, TensorSpec] = {}
        # the labels too (as RandomSwitcher's primer): a critic reads them at "next"
        for key, leaf in ((self.out_keys[0], Bounded(0.0, 1.0, shape=(n, 1))), (self.state_key, Unbounded(shape=(n, 3)))):
            root, spec = _group_spec(key, leaf, n)
            if root in specs:
                specs[root].update(spec)
            else:
                specs[root] = spec
        return TensorDictPrimer(specs, expand_specs=True, reset_key=_ROOT_RESET_KEY)

    def extra_repr(self) -> str:
        return (f"num_cameras={self.num_cameras}, start_on_loss={self.start_on_loss}, "
                f"start_probability={self.start_probability}, short_mean_steps={self.short_mean_steps}, "
                f"long_mean_steps={self.long_mean_steps}, long_fraction={self.long_fraction}, drift={self.drift}")

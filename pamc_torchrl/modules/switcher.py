"""Switchers: which cameras see the target (label ``g = 1``) and so follow the vision side.

A switcher is a ``TensorDictModule`` that writes ``("agents", "switch_label")``, float
``(*batch, N, 1)`` in ``{0, 1}``. :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy`
lets a camera with ``g = 1`` act with the vision-side controller and a camera with ``g = 0``
with the pose controller, and feeds every label to the pose controller.

* :class:`RandomSwitcher` (phase 1) draws the labels at random. Its state (the current
  labels) lives in the TensorDict, not in Python: it reads ``"is_init"`` from TorchRL's
  :class:`~torchrl.envs.transforms.InitTracker` and its previous labels, which a
  :class:`~torchrl.envs.transforms.TensorDictPrimer` (:meth:`RandomSwitcher.make_tensordict_primer`)
  carries from step to step. It therefore works in ``env.rollout`` and in collectors alike.
* The learned switcher of phase 2 (a classifier on the vision features) implements the same
  interface: it writes ``switch_label`` (and ``switch_prob``) and nothing else.
* :class:`CropSwitcher` is a learned switcher that also looks at the centre of the view at a
  higher resolution (``("agents", "crop")``, rendered when the env has ``crop_zoom``), through
  its own CNN: the tracked person is near the centre and often only a few pixels tall.
* :class:`EnsembleSwitcher` combines the probabilities of several learned switchers.
* :class:`FalseSeeingSwitcher` (phase 1) gives the ground-truth labels plus false "seeing" episodes
  of the kind a learned switcher makes, so that the pose controller learns to live with them.
"""

from __future__ import annotations

import math
from typing import Literal

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Bounded, Composite, TensorSpec, Unbounded
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.validation import check_seed
from pamc_torchrl.world.rig import ACTION_NAMES, NUM_ACTIONS
from pamc_torchrl.world.simulation import WorldConfig

__all__ = ["RandomSwitcher", "SWITCH_MODES", "LearnedSwitcher", "CropSwitcher", "MaskSwitcher", "EnsembleSwitcher",
           "ENSEMBLE_REDUCTIONS", "SwitcherGate", "GroundTruthSwitcher", "FalseSeeingSwitcher", "SWITCH_PROB_THRESHOLD", "switcher_from_config"]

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
    :func:`~pamc_torchrl.training.rollouts.evaluate_gated_system` wants: the same blind cameras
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


SWITCH_PROB_THRESHOLD = 0.5
"""A learned switcher probability above this gives the label ``g = 1`` (the camera sees)."""


def _logit_mlp(width: int, hidden_sizes: tuple[int, ...]) -> torch.nn.Sequential:
    """Linear + ReLU per hidden width, then one logit."""
    layers: list[torch.nn.Module] = []
    for h in hidden_sizes:
        layers += [torch.nn.Linear(width, h), torch.nn.ReLU()]
        width = h
    layers.append(torch.nn.Linear(width, 1))
    return torch.nn.Sequential(*layers)


def _write_outputs(tensordict: TensorDictBase, logit: torch.Tensor, out_keys, threshold: float) -> TensorDictBase:
    """Writes a learned switcher's logit, probability and thresholded label (``out_keys`` in that order)."""
    prob = torch.sigmoid(logit)
    logit_key, prob_key, label_key = out_keys
    tensordict.set(logit_key, logit)
    tensordict.set(prob_key, prob)
    return tensordict.set(label_key, (prob > threshold).to(prob.dtype))


class LearnedSwitcher(TensorDictModuleBase):
    """The phase-2 switcher: an MLP on the vision features psi predicting "target visible".

    Reads ``("agents", "vision_features")`` ``(*lead, N, F)`` (written by
    :class:`~pamc_torchrl.modules.vision.VisionController`), writes the logit
    ``("agents", "switch_logit")``, the probability ``("agents", "switch_prob")`` and the
    thresholded label ``("agents", "switch_label")`` ``(*lead, N, 1)``, the interface
    :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy` consumes (so it replaces the
    :class:`RandomSwitcher` as it is). It keeps no state; its input psi is recurrent.

    Args:
        feature_size: width of psi (the vision controller's ``hidden_size``).
        hidden_sizes: hidden layer widths (authors: 256-256, then 2 classes; one logit here,
            which is the same classifier with one degree of freedom fewer).
        threshold: probability above which the label is 1.
        detach_features: stop the switcher's gradient at psi (the BCE then trains the MLP only);
            ``False`` lets the BCE shape the vision encoder too.
        in_keys: ``[features]``.
        out_keys: ``[logit, prob, label]``.

    Examples:
        >>> from tensordict import TensorDict
        >>> switcher = LearnedSwitcher(feature_size=256)
        >>> td = TensorDict({keys.VISION_FEATURES: torch.zeros(2, 4, 256)}, batch_size=[2])
        >>> switcher(td)[keys.SWITCH_LABEL].shape
        torch.Size([2, 4, 1])
    """

    def __init__(
        self,
        feature_size: int = 256,
        hidden_sizes: tuple[int, ...] = (256, 256),
        threshold: float = SWITCH_PROB_THRESHOLD,
        detach_features: bool = False,
        in_keys=(keys.VISION_FEATURES,),
        out_keys=(keys.SWITCH_LOGIT, keys.SWITCH_PROB, keys.SWITCH_LABEL),
    ) -> None:
        super().__init__()
        if int(feature_size) < 1 or any(int(h) < 1 for h in hidden_sizes):
            raise ValueError(f"feature_size={feature_size} and hidden_sizes={hidden_sizes} must be >= 1")
        if not 0.0 < threshold < 1.0:
            raise ValueError(f"threshold={threshold} must be in (0, 1)")
        self.feature_size = int(feature_size)
        self.hidden_sizes = tuple(int(h) for h in hidden_sizes)
        self.threshold = float(threshold)
        self.detach_features = bool(detach_features)
        self.in_keys = list(in_keys)
        self.out_keys = list(out_keys)
        if len(self.in_keys) != 1 or len(self.out_keys) != 3:
            raise ValueError(f"LearnedSwitcher needs 1 in_key (features) and 3 out_keys (logit, prob, label), "
                             f"got in_keys={self.in_keys}, out_keys={self.out_keys}")
        self.net = _logit_mlp(self.feature_size, self.hidden_sizes)

    @property
    def config(self) -> dict:
        """The architecture, as stored in checkpoints."""
        return {"feature_size": self.feature_size, "hidden_sizes": list(self.hidden_sizes),
                "threshold": self.threshold, "detach_features": self.detach_features}

    def logit(self, features: torch.Tensor) -> torch.Tensor:
        """``(*lead, N, F)`` psi -> ``(*lead, N, 1)`` logit of "target visible"."""
        return self.net(features.detach() if self.detach_features else features)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return _write_outputs(tensordict, self.logit(tensordict.get(self.in_keys[0])), self.out_keys, self.threshold)

    def extra_repr(self) -> str:
        return f"feature_size={self.feature_size}, hidden_sizes={self.hidden_sizes}, threshold={self.threshold}"


class CropSwitcher(TensorDictModuleBase):
    """A learned switcher that reads psi and a centred crop of the view at higher resolution.

    The crop ``("agents", "crop")`` ``(*lead, N, H, W, 3)`` uint8 (TorchRL's pixel layout) comes from the env
    (:class:`~pamc_torchrl.envs.SapienTrackingEnv` with ``crop_zoom``): the centre ``1 / crop_zoom``
    of each camera's view at ``crop_zoom`` times the pixels, where a tracked person sits. Its own
    CNN (the vision controller's layout, :func:`~pamc_torchrl.modules.vision.conv_encoder`) turns
    the crop into features; those and psi, the vision controller's recurrent features (detached:
    the switcher never trains the controller), feed an MLP that predicts "target visible". The
    outputs are those of :class:`LearnedSwitcher`, so it drops into
    :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy` in its place. It keeps no state.

    Args:
        feature_size: width of psi (the vision controller's ``hidden_size``); 0: the crop only.
        crop_zoom: the env's ``crop_zoom`` this switcher was trained with (stored, so evaluation
            builds the env to match).
        image_size: ``(height, width)`` of the crop.
        channels, kernel_sizes, strides, pools: the crop CNN (default: the vision controller's).
        crop_feature_size: width of the linear layer after the crop CNN.
        hidden_sizes: the MLP's hidden widths.
        threshold: probability above which the label is 1.
        fraction_head: a second output on the MLP's last hidden layer that regresses how much of the
            person shows (:func:`fraction_target` of the visible mask fraction), trained beside the BCE
            as an auxiliary target (``fit.fraction_weight`` in ``recipes/train_switcher.py``) so that
            the features grade a sliver against the label's line instead of only learning its sign;
            :meth:`heads` returns it, the env outputs are unchanged.
        in_keys: ``[features, crop]`` (``[crop]`` when ``feature_size`` is 0).
        out_keys: ``[logit, prob, label]``.

    Examples:
        >>> from tensordict import TensorDict
        >>> switcher = CropSwitcher(feature_size=256, image_size=(32, 32))
        >>> td = TensorDict({keys.VISION_FEATURES: torch.zeros(2, 4, 256),
        ...                  keys.CROP: torch.zeros(2, 4, 32, 32, 3, dtype=torch.uint8)}, batch_size=[2])
        >>> switcher(td)[keys.SWITCH_LABEL].shape
        torch.Size([2, 4, 1])
    """

    def __init__(
        self,
        feature_size: int = 256,
        crop_zoom: float = 2.0,
        image_size: tuple[int, int] = (80, 80),
        channels: tuple[int, ...] = (32, 32, 64, 64),
        kernel_sizes: tuple[int, ...] = (5, 3, 3, 3),
        strides: tuple[int, ...] = (2, 1, 1, 1),
        pools: tuple[int, ...] = (2, 2, 2, 1),
        crop_feature_size: int = 256,
        hidden_sizes: tuple[int, ...] = (256, 256),
        threshold: float = SWITCH_PROB_THRESHOLD,
        fraction_head: bool = False,
        in_keys=None,
        out_keys=(keys.SWITCH_LOGIT, keys.SWITCH_PROB, keys.SWITCH_LABEL),
    ) -> None:
        super().__init__()
        from pamc_torchrl.modules.vision import conv_encoder

        if int(feature_size) < 0 or int(crop_feature_size) < 1 or any(int(h) < 1 for h in hidden_sizes):
            raise ValueError(f"feature_size={feature_size} must be >= 0, crop_feature_size={crop_feature_size} and "
                             f"hidden_sizes={hidden_sizes} >= 1")
        if not (isinstance(crop_zoom, (int, float)) and crop_zoom >= 1.0):
            raise ValueError(f"crop_zoom={crop_zoom!r} must be a number >= 1")
        if not 0.0 < threshold < 1.0:
            raise ValueError(f"threshold={threshold} must be in (0, 1)")
        self.feature_size = int(feature_size)
        self.crop_zoom = float(crop_zoom)
        self.image_size = tuple(int(s) for s in image_size)
        self.cnn_layout = {"channels": [int(c) for c in channels], "kernel_sizes": [int(k) for k in kernel_sizes],
                           "strides": [int(s) for s in strides], "pools": [int(p) for p in pools]}
        self.crop_feature_size = int(crop_feature_size)
        self.hidden_sizes = tuple(int(h) for h in hidden_sizes)
        self.threshold = float(threshold)
        default_in = (keys.VISION_FEATURES, keys.CROP) if self.feature_size else (keys.CROP,)
        self.in_keys = list(default_in if in_keys is None else in_keys)
        self.out_keys = list(out_keys)
        if len(self.in_keys) != len(default_in) or len(self.out_keys) != 3:
            raise ValueError(f"CropSwitcher(feature_size={self.feature_size}) needs in_keys like {list(default_in)} "
                             f"and 3 out_keys (logit, prob, label), got in_keys={self.in_keys}, out_keys={self.out_keys}")
        self.cnn, flat = conv_encoder(self.image_size, **self.cnn_layout)
        self.project = torch.nn.Sequential(torch.nn.Linear(flat, self.crop_feature_size), torch.nn.ReLU())
        self.net = _logit_mlp(self.feature_size + self.crop_feature_size, self.hidden_sizes)
        self.fraction_head = bool(fraction_head)
        self.fraction = torch.nn.Linear(self.net[-1].in_features, 1) if self.fraction_head else None

    @property
    def config(self) -> dict:
        """The architecture, as stored in checkpoints (``kind`` picks the class: :func:`switcher_from_config`)."""
        extra = {"fraction_head": True} if self.fraction_head else {}
        return {"kind": "crop", "feature_size": self.feature_size, "crop_zoom": self.crop_zoom,
                "image_size": list(self.image_size), **self.cnn_layout, "crop_feature_size": self.crop_feature_size,
                "hidden_sizes": list(self.hidden_sizes), "threshold": self.threshold, **extra}

    def logit(self, crop: torch.Tensor, features: torch.Tensor | None = None) -> torch.Tensor:
        """``(*lead, N, H, W, 3)`` crops (and ``(*lead, N, F)`` psi) -> ``(*lead, N, 1)`` logit of "visible"."""
        return self.net(self._inputs(crop, features))

    def heads(self, crop: torch.Tensor, features: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """The logit of "visible" and the fraction head's :func:`fraction_target` estimate, ``(*lead, N, 1)`` each.

        Raises:
            ValueError: the switcher was built without ``fraction_head``.
        """
        if self.fraction is None:
            raise ValueError("this CropSwitcher has no fraction head (build it with fraction_head=True)")
        hidden = self.net[:-1](self._inputs(crop, features))
        return self.net[-1](hidden), self.fraction(hidden)

    def _inputs(self, crop: torch.Tensor, features: torch.Tensor | None) -> torch.Tensor:
        """The MLP's input: the crop CNN's features, after psi when the switcher reads it."""
        from pamc_torchrl.modules.vision import PIXEL_CENTRE, PIXEL_SCALE

        if tuple(crop.shape[-3:-1]) != self.image_size or crop.shape[-1] != 3:
            raise ValueError(f"crops are {tuple(crop.shape[-3:])}, this switcher was built for "
                             f"({self.image_size[0]}, {self.image_size[1]}, 3) (H, W, 3: the env's pixel layout)")
        lead = crop.shape[:-3]
        # the CNN is channels-first: a contiguous (M, 3, H, W) copy, made while still uint8
        x = crop.reshape(-1, *crop.shape[-3:]).permute(0, 3, 1, 2).contiguous()
        x = x.to(self.project[0].weight.dtype) * PIXEL_SCALE - PIXEL_CENTRE
        z = self.project(self.cnn(x)).reshape(*lead, self.crop_feature_size)
        if self.feature_size:
            if features is None:
                raise ValueError(f"this switcher reads psi too (feature_size={self.feature_size}); pass features")
            z = torch.cat([features.detach().to(z.dtype), z], dim=-1)
        return z

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.feature_size:
            logit = self.logit(tensordict.get(self.in_keys[1]), tensordict.get(self.in_keys[0]))
        else:
            logit = self.logit(tensordict.get(self.in_keys[0]))
        return _write_outputs(tensordict, logit, self.out_keys, self.threshold)

    def extra_repr(self) -> str:
        return (f"feature_size={self.feature_size}, crop_zoom={self.crop_zoom}, image_size={self.image_size}, "
                f"hidden_sizes={self.hidden_sizes}, threshold={self.threshold}, fraction_head={self.fraction_head}")


FRACTION_LINE: float = WorldConfig.min_visible_fraction
"""The visible mask fraction at the label's line (:class:`~pamc_torchrl.world.simulation.WorldConfig`'s
``min_visible_fraction`` default, 0.001: 6.4 px of an 80 x 80 view)."""


def fraction_target(fraction: torch.Tensor, line: float = FRACTION_LINE) -> torch.Tensor:
    """``log(1 + fraction / line)``: what :class:`CropSwitcher`'s fraction head regresses.

    0 for a fully hidden person and ``log 2`` at the label's line; logarithmic, so that a sliver of a
    few pixels and a person filling the view both count in the loss.
    """
    if not line > 0:
        raise ValueError(f"line={line} must be > 0")
    return torch.log1p(fraction.float().clamp_min(0.0) / line)


class MaskSwitcher(TensorDictModuleBase):
    """A learned switcher that finds the person's pixels in the full view and counts them.

    The label it predicts, ``gt_visible``, is a pixel count: the person's visible mask covers more than
    :data:`FRACTION_LINE` of the image (6.4 pixels of an 80 x 80 view). Instead of learning that one bit
    per image, this switcher learns the mask itself (a small encoder-decoder on the camera's own image,
    ``("agents", "pixels")``, supervised per cell by the env's ``gt_mask``, see
    :meth:`~pamc_torchrl.envs.SapienTrackingEnv` with ``target_mask``) and says "visible" when the
    expected number of the person's pixels it finds is above the line:

    ``logit = scale * (log(1 + count) - log(1 + line_pixels)) + bias``, ``count = cell_area * sum(sigmoid(cell logits))``.

    The cells are ``2 x 2`` pixel blocks (the decoder stops at half resolution); each cell's target is the
    share of its pixels that show the person. Its convolutions are batch-normalised, so run it in eval mode
    outside training (``load_switcher`` returns it so). It keeps no state and reads no psi. The outputs are
    those of :class:`LearnedSwitcher`.

    Args:
        image_size: ``(height, width)`` of the view (both even).
        channels: widths of the full-, half- and quarter-resolution stages.
        threshold: probability above which the label is 1.
        in_keys: ``[pixels]``.
        out_keys: ``[logit, prob, label]``.

    Examples:
        >>> from tensordict import TensorDict
        >>> switcher = MaskSwitcher(image_size=(32, 32))
        >>> td = TensorDict({keys.PIXELS: torch.zeros(2, 4, 32, 32, 3, dtype=torch.uint8)}, batch_size=[2])
        >>> switcher(td)[keys.SWITCH_LABEL].shape, switcher.cell_logits(td[keys.PIXELS]).shape
        (torch.Size([2, 4, 1]), torch.Size([2, 4, 16, 16]))
    """

    cell: int = 2
    """Side of a cell in pixels."""

    def __init__(self, image_size: tuple[int, int] = (80, 80), channels: tuple[int, int, int] = (8, 16, 32),
                 threshold: float = SWITCH_PROB_THRESHOLD, in_keys=(keys.PIXELS,),
                 out_keys=(keys.SWITCH_LOGIT, keys.SWITCH_PROB, keys.SWITCH_LABEL)) -> None:
        super().__init__()
        nn = torch.nn
        self.image_size = tuple(int(s) for s in image_size)
        self.channels = tuple(int(c) for c in channels)
        if len(self.image_size) != 2 or any(s < 4 or s % 4 for s in self.image_size):
            raise ValueError(f"image_size={image_size!r} must be (height, width), both multiples of 4")
        if len(self.channels) != 3 or any(c < 1 for c in self.channels):
            raise ValueError(f"channels={channels!r} must be three widths >= 1")
        if not 0.0 < threshold < 1.0:
            raise ValueError(f"threshold={threshold} must be in (0, 1)")
        self.threshold = float(threshold)
        self.in_keys, self.out_keys = list(in_keys), list(out_keys)
        if len(self.in_keys) != 1 or len(self.out_keys) != 3:
            raise ValueError(f"MaskSwitcher needs one in_key (pixels) and 3 out_keys (logit, prob, label), got "
                             f"in_keys={self.in_keys}, out_keys={self.out_keys}")
        c1, c2, c3 = self.channels

        def conv(c_in: int, c_out: int, stride: int = 1, dilation: int = 1) -> list[nn.Module]:
            return [nn.Conv2d(c_in, c_out, 3, stride=stride, padding=dilation, dilation=dilation, bias=False),
                    nn.BatchNorm2d(c_out), nn.ReLU()]

        self.stage_full = nn.Sequential(*conv(3, c1))
        self.stage_half = nn.Sequential(*conv(c1, c2, stride=2), *conv(c2, c2))
        # the quarter-resolution context (dilated: a person against a person-sized distractor)
        self.stage_quarter = nn.Sequential(*conv(c2, c3, stride=2), *conv(c3, c3, dilation=2), *conv(c3, c3, dilation=4))
        self.decode = nn.Sequential(*conv(c2 + c3, c2), nn.Conv2d(c2, 1, 1))
        with torch.no_grad():  # start from "no person anywhere": an untrained count is ~2 pixels, not half the view
            self.decode[-1].bias.fill_(-8.0)
        line_pixels = FRACTION_LINE * self.image_size[0] * self.image_size[1]
        self.register_buffer("log_line", torch.tensor(math.log1p(line_pixels)))
        self.scale = nn.Parameter(torch.tensor(4.0))
        self.bias = nn.Parameter(torch.tensor(0.0))
        self.to(memory_format=torch.channels_last)  # about 1.5x faster convolutions on a CPU

    @property
    def crop_zoom(self) -> None:
        """It reads no crop."""
        return None

    @property
    def feature_size(self) -> int:
        """It reads no psi."""
        return 0

    @property
    def config(self) -> dict:
        """The architecture, as stored in checkpoints (:func:`switcher_from_config`)."""
        return {"kind": "mask", "image_size": list(self.image_size), "channels": list(self.channels),
                "threshold": self.threshold}

    def cell_logits(self, pixels: torch.Tensor) -> torch.Tensor:
        """``(*lead, H, W, 3)`` uint8 views (the env's pixel layout) -> ``(*lead, H / 2, W / 2)`` logits of each
        cell's person share."""
        from pamc_torchrl.modules.vision import PIXEL_CENTRE, PIXEL_SCALE

        if tuple(pixels.shape[-3:-1]) != self.image_size or pixels.shape[-1] != 3:
            raise ValueError(f"views are {tuple(pixels.shape[-3:])}, this switcher was built for "
                             f"({self.image_size[0]}, {self.image_size[1]}, 3) (H, W, 3: the env's pixel layout)")
        lead = pixels.shape[:-3]
        # (M, H, W, 3) permuted to (M, 3, H, W) is already channels_last in memory, the layout its convolutions run in
        x = pixels.reshape(-1, *pixels.shape[-3:]).permute(0, 3, 1, 2).to(self.scale.dtype) * PIXEL_SCALE - PIXEL_CENTRE
        x = x.contiguous(memory_format=torch.channels_last)
        half = self.stage_half(self.stage_full(x))
        quarter = torch.nn.functional.interpolate(self.stage_quarter(half), size=half.shape[-2:], mode="nearest")
        out = self.decode(torch.cat([half, quarter], dim=1))[:, 0]
        return out.reshape(*lead, *out.shape[-2:])

    def count(self, cell_logits: torch.Tensor) -> torch.Tensor:
        """``(*lead, h, w)`` cell logits -> ``(*lead,)`` expected number of the person's pixels in the view."""
        return torch.sigmoid(cell_logits).sum((-1, -2)) * self.cell ** 2

    def count_logit(self, cell_logits: torch.Tensor) -> torch.Tensor:
        """``(*lead, h, w)`` cell logits -> ``(*lead, 1)`` logit of "visible" from the expected pixel count."""
        return (self.scale * (torch.log1p(self.count(cell_logits)) - self.log_line) + self.bias)[..., None]

    def logit(self, pixels: torch.Tensor) -> torch.Tensor:
        """``(*lead, N, H, W, 3)`` views -> ``(*lead, N, 1)`` logit of "visible"."""
        return self.count_logit(self.cell_logits(pixels))

    @staticmethod
    def cell_targets(mask: torch.Tensor) -> torch.Tensor:
        """``(*lead, H, W)`` bool person masks -> ``(*lead, H / 2, W / 2)`` share of each cell's pixels."""
        lead = mask.shape[:-2]
        m = mask.reshape(-1, 1, *mask.shape[-2:]).float()
        out = torch.nn.functional.avg_pool2d(m, MaskSwitcher.cell)[:, 0]
        return out.reshape(*lead, *out.shape[-2:])

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return _write_outputs(tensordict, self.logit(tensordict.get(self.in_keys[0])), self.out_keys, self.threshold)

    def extra_repr(self) -> str:
        return f"image_size={self.image_size}, channels={self.channels}, threshold={self.threshold}"


ENSEMBLE_REDUCTIONS: tuple[str, ...] = ("mean", "min", "max")
"""How :class:`EnsembleSwitcher` combines its members' probabilities."""


class EnsembleSwitcher(TensorDictModuleBase):
    """Learned switchers voting: their probabilities of "target visible", combined.

    Each member reads what it reads (psi for :class:`LearnedSwitcher`, the crop and psi for
    :class:`CropSwitcher`, the full view for :class:`MaskSwitcher`); ``reduce`` combines their probabilities (``"mean"``; ``"min"``: visible
    only when every member says so; ``"max"``: when any does), and the outputs are those of
    :class:`LearnedSwitcher` (the logit is that of the combined probability). Members trained on
    different inputs make different mistakes, which is what averaging removes.

    Args:
        members: the switchers (at least two; :class:`LearnedSwitcher`, :class:`CropSwitcher` or
            :class:`MaskSwitcher`).
        reduce: one of :data:`ENSEMBLE_REDUCTIONS`.
        threshold: combined probability above which the label is 1.
        out_keys: ``[logit, prob, label]``.

    Examples:
        >>> from tensordict import TensorDict
        >>> switcher = EnsembleSwitcher([LearnedSwitcher(feature_size=8), CropSwitcher(feature_size=8, image_size=(32, 32))])
        >>> td = TensorDict({keys.VISION_FEATURES: torch.zeros(2, 4, 8),
        ...                  keys.CROP: torch.zeros(2, 4, 32, 32, 3, dtype=torch.uint8)}, batch_size=[2])
        >>> switcher(td)[keys.SWITCH_LABEL].shape, switcher.crop_zoom
        (torch.Size([2, 4, 1]), 2.0)
    """

    def __init__(self, members, reduce: str = "mean", threshold: float = SWITCH_PROB_THRESHOLD,
                 out_keys=(keys.SWITCH_LOGIT, keys.SWITCH_PROB, keys.SWITCH_LABEL)) -> None:
        super().__init__()
        members = list(members)
        if len(members) < 2 or not all(isinstance(m, (LearnedSwitcher, CropSwitcher, MaskSwitcher)) for m in members):
            raise ValueError(f"members={[type(m).__name__ for m in members]}: an ensemble needs two or more "
                             "LearnedSwitcher / CropSwitcher / MaskSwitcher modules")
        if reduce not in ENSEMBLE_REDUCTIONS:
            raise ValueError(f"reduce={reduce!r}; valid: {ENSEMBLE_REDUCTIONS}")
        if not 0.0 < threshold < 1.0:
            raise ValueError(f"threshold={threshold} must be in (0, 1)")
        zooms = {m.crop_zoom for m in members if isinstance(m, CropSwitcher)}
        if len(zooms) > 1:
            raise ValueError(f"the crop members read crops of different zooms {sorted(zooms)}; the env renders one")
        self.members = torch.nn.ModuleList(members)
        self.reduce = reduce
        self.threshold = float(threshold)
        self.crop_zoom: float | None = zooms.pop() if zooms else None
        self.feature_size = max(m.feature_size for m in members)
        self.reads_pixels = any(isinstance(m, MaskSwitcher) for m in members)
        self.in_keys = sorted({k for m in members for k in m.in_keys}, key=str)
        self.out_keys = list(out_keys)

    @property
    def config(self) -> dict:
        """The architecture, as stored in checkpoints (:func:`switcher_from_config`)."""
        return {"kind": "ensemble", "members": [m.config for m in self.members], "reduce": self.reduce,
                "threshold": self.threshold}

    def prob(self, crop: torch.Tensor | None, features: torch.Tensor | None,
             pixels: torch.Tensor | None = None) -> torch.Tensor:
        """The combined ``(*lead, N, 1)`` probability from the crops, psi and the full views (each may be
        ``None`` when no member reads it)."""
        probs = []
        for m in self.members:
            if isinstance(m, CropSwitcher):
                logit = m.logit(crop, features if m.feature_size else None)
            elif isinstance(m, MaskSwitcher):
                if pixels is None:
                    raise ValueError("this ensemble has a MaskSwitcher member: pass the views (pixels)")
                logit = m.logit(pixels)
            else:
                logit = m.logit(features)
            probs.append(torch.sigmoid(logit))
        stacked = torch.stack(probs)
        return {"mean": stacked.mean(0), "min": stacked.amin(0), "max": stacked.amax(0)}[self.reduce]

    def logit(self, crop: torch.Tensor | None, features: torch.Tensor | None = None,
              pixels: torch.Tensor | None = None) -> torch.Tensor:
        """The combined probability's logit (``CropSwitcher.logit``'s signature, and the views)."""
        eps = torch.finfo(torch.float32).eps
        return torch.logit(self.prob(crop, features, pixels).clamp(eps, 1 - eps))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        crop = tensordict.get(keys.CROP) if self.crop_zoom is not None else None
        features = tensordict.get(keys.VISION_FEATURES) if self.feature_size else None
        pixels = tensordict.get(keys.PIXELS) if self.reads_pixels else None
        return _write_outputs(tensordict, self.logit(crop, features, pixels), self.out_keys, self.threshold)

    def extra_repr(self) -> str:
        return f"reduce={self.reduce!r}, threshold={self.threshold}"


def switcher_from_config(config: dict) -> "LearnedSwitcher | CropSwitcher | MaskSwitcher | EnsembleSwitcher":
    """The learned switcher a checkpoint's ``switcher_config`` describes (``kind``: ``"crop"``, ``"mask"``,
    ``"ensemble"``; none: psi only)."""
    config = dict(config)
    kind = config.pop("kind", "features")
    classes = {"features": LearnedSwitcher, "crop": CropSwitcher, "mask": MaskSwitcher, "ensemble": EnsembleSwitcher}
    if kind not in classes:
        raise ValueError(f"switcher_config kind={kind!r} is not known; valid: {sorted(classes)}")
    if kind == "ensemble":
        config["members"] = [switcher_from_config(c) for c in config.get("members", ())]
    return classes[kind](**config)


class SwitcherGate(TensorDictModuleBase):
    """Base of the modules placed after a switcher that take some of its "seeing" labels away.

    It holds the wrapped ``switcher`` and ``label_key`` (which the switcher must write) and passes the
    switcher's ``threshold`` and ``crop_zoom`` through, so that the evaluation code reads them as from
    the switcher itself. Subclasses: :class:`~pamc_torchrl.modules.consensus.ConsensusGate`,
    :class:`~pamc_torchrl.modules.motion.StillViewGate`, :class:`~pamc_torchrl.modules.onset.OnsetGate`.
    """

    def __init__(self, switcher: TensorDictModuleBase, label_key=keys.SWITCH_LABEL) -> None:
        super().__init__()
        if label_key not in switcher.out_keys:
            raise ValueError(f"{type(switcher).__name__} must write {label_key}; its out_keys are {switcher.out_keys}")
        self.switcher = switcher
        self.label_key = label_key

    @property
    def threshold(self) -> float:
        """The wrapped switcher's probability threshold."""
        return getattr(self.switcher, "threshold", SWITCH_PROB_THRESHOLD)

    @property
    def crop_zoom(self) -> float | None:
        """The wrapped switcher's crop zoom (``None``: it reads no crop)."""
        return getattr(self.switcher, "crop_zoom", None)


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

"""VisionController: the paper's vision-based controller (CNN + LSTM + action and value heads).

Every camera's image goes through a CNN appearance encoder, then an LSTM sequence encoder
(one state per camera, carried across steps); the LSTM output ``psi`` is

* the input of the 11-way action head (``("agents", "vision_logits")``) and of the value head
  (``("agents", "vision_state_value")``), and
* exposed as ``("agents", "vision_features")`` for the learned switcher
  (:class:`~pamc_torchrl.modules.switchers.LearnedSwitcher`).

Recurrent state follows TorchRL's ``LSTMModule`` conventions, with the agent dimension:

* the hidden and cell states live in the group, ``("agents", "vision_hidden")`` and
  ``("agents", "vision_cell")``, ``(*batch, N, H)``; :meth:`VisionController.make_tensordict_primer`
  registers them with the env, and ``torchrl.modules.utils.get_env_transforms_from_module``
  finds that primer (with ``InitTracker``);
* the state after the step is written under ``"next"``, which ``step_mdp`` moves to the root
  for the next step (collector and ``env.rollout`` alike);
* the root ``"is_init"`` flag of ``InitTracker`` (``(*batch, 1)``) zeroes the state of a
  world at the start of its episode.

``torchrl.modules.LSTMModule`` cannot be used directly: it accepts 2-D or 3-D input only, so
``(B, N, F)`` with the agent dimension fails. The recurrent step here flattens worlds x cameras.

Step or sequence mode follows TorchRL's ``set_recurrent_mode``, as ``LSTMModule`` does:

* by default every element of ``(*lead, N, H, W, 3)`` is one step from the states stored with
  it (collectors, ``env.rollout``; and a collected ``(B, T)`` batch, step by step from the
  states recorded at collection);
* under ``torchrl.modules.set_recurrent_mode(True)`` the last leading dim is time:
  ``(B, T, ...)`` or ``(T, ...)`` are sequences. The state at ``t = 0`` is read from the
  TensorDict, later states are propagated by ``nn.LSTM`` (one call per stretch between
  episode starts), and ``is_init[..., t]`` zeroes the state where an episode starts inside the
  sequence. As with ``LSTMModule``, the ``"next"`` cell state is written for the last step of
  each sequence only (zeros before it); the ``"next"`` hidden state is psi, at every step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field

import torch
from tensordict import TensorDictBase
from tensordict.nn import ProbabilisticTensorDictModule, ProbabilisticTensorDictSequential, TensorDictModule
from torch import nn
from torchrl.data import Composite, Unbounded
from torchrl.envs.transforms import TensorDictPrimer
from torchrl.modules import recurrent_mode

from pamc_torchrl.envs import keys
from pamc_torchrl.world.rig import NUM_ACTIONS

__all__ = ["VisionControllerConfig", "VisionNet", "conv_encoder", "VisionController", "make_vision_actor", "upgrade_state_dict", "HEADS"]

PIXEL_SCALE = 1.0 / 255.0
"""uint8 -> [0, 1]."""
PIXEL_CENTRE = 0.5
"""Subtracted after scaling, so the CNN sees inputs in [-0.5, 0.5]."""
_POLICY_INIT_GAIN = 0.01
"""Scale of the action head's initial weights: near-uniform initial policy."""
_ROOT_RESET_KEY = "_reset"
_IMAGE_DIMS = 3  # (H, W, 3) per camera
HEADS: tuple[str, ...] = ("own", "mv", "sv_p")
"""``VisionControllerConfig.head`` choices."""


@dataclass
class VisionControllerConfig:
    """Architecture of :class:`VisionNet` (stored in checkpoints to rebuild the model).

    Attributes:
        image_size: ``(height, width)`` of the input images in pixels (authors: 80 x 80).
        channels: output channels of the conv layers (authors: 32-32-64-64).
        kernel_sizes: square kernel size of each conv layer.
        strides: stride of each conv layer (a stride-2 first layer makes 80 x 80 cheap on CPU).
        pools: max-pool size after each conv layer (1 = none).
        feature_size: width of the linear layer after the CNN (the LSTM's input).
        hidden_size: LSTM hidden size (authors: 256); also the size of psi.
        num_actions: size of the action head (the rig's 11 actions).
        head: what turns psi into action logits and a value: ``"own"`` (each camera's own
            linear heads, the paper's vision controller), or an ablation of the paper's
            Table 1 (:mod:`pamc_torchrl.modules.ablations`): ``"mv"`` (all cameras' psi fused by
            a Bi-GRU) or ``"sv_p"`` (own psi + the group's poses; the controller then also reads
            ``("agents", "pose")``).
    """

    image_size: tuple[int, int] = (80, 80)
    channels: tuple[int, ...] = (32, 32, 64, 64)
    kernel_sizes: tuple[int, ...] = (5, 3, 3, 3)
    strides: tuple[int, ...] = (2, 1, 1, 1)
    pools: tuple[int, ...] = (2, 2, 2, 1)
    feature_size: int = 256
    hidden_size: int = 256
    num_actions: int = NUM_ACTIONS
    head: str = "own"

    def __post_init__(self) -> None:
        if self.head not in HEADS:
            raise ValueError(f"head={self.head!r} is not known; valid: {HEADS}")
        self.image_size = tuple(int(s) for s in self.image_size)
        self.channels = tuple(int(c) for c in self.channels)
        self.kernel_sizes = tuple(int(k) for k in self.kernel_sizes)
        self.strides = tuple(int(s) for s in self.strides)
        self.pools = tuple(int(p) for p in self.pools)
        n = len(self.channels)
        if n < 1 or not len(self.kernel_sizes) == len(self.strides) == len(self.pools) == n:
            raise ValueError(f"channels, kernel_sizes, strides and pools need one entry per conv layer, got "
                             f"{self.channels}, {self.kernel_sizes}, {self.strides}, {self.pools}")
        values = (*self.image_size, *self.channels, *self.kernel_sizes, *self.strides, *self.pools,
                  self.feature_size, self.hidden_size, self.num_actions)
        if len(self.image_size) != 2 or min(values) < 1:
            raise ValueError(f"every size of {self} must be an integer >= 1 (image_size = (height, width))")


def conv_encoder(image_size: Sequence[int], channels: Sequence[int], kernel_sizes: Sequence[int],
                 strides: Sequence[int], pools: Sequence[int]) -> tuple[nn.Sequential, int]:
    """The appearance CNN: conv -> max-pool -> ReLU per layer, then flatten.

    Args:
        image_size: ``(height, width)`` of the ``(M, 3, H, W)`` input.
        channels, kernel_sizes, strides, pools: one entry per conv layer (pool 1 = none).

    Returns:
        The ``nn.Sequential`` and the width of its flat output.
    """
    layers: list[nn.Module] = []
    in_channels = 3
    for out_channels, kernel, stride, pool in zip(channels, kernel_sizes, strides, pools, strict=True):
        # max-pool, then ReLU: the same function as ReLU then max-pool (both are monotone), on
        # a quarter of the elements. Neither has parameters: the state_dict keys stay those of
        # the conv -> ReLU -> pool order the shipped weights were saved with.
        layers.append(nn.Conv2d(in_channels, out_channels, kernel, stride=stride, padding=kernel // 2))
        if pool > 1:
            layers.append(nn.MaxPool2d(pool))
        layers.append(nn.ReLU(inplace=True))
        in_channels = out_channels
    layers.append(nn.Flatten())
    cnn = nn.Sequential(*layers)
    with torch.no_grad():
        flat = cnn(torch.zeros(1, 3, *image_size)).shape[-1]
    return cnn, int(flat)


class VisionNet(nn.Module):
    """Plain ``nn.Module``: images and LSTM states -> logits, value, psi and the next states.

    Args:
        config: architecture.

    Examples:
        >>> net = VisionNet(VisionControllerConfig(image_size=(32, 32)))
        >>> pixels = torch.zeros(6, 3, 32, 32, dtype=torch.uint8)
        >>> h = c = torch.zeros(6, 256)
        >>> logits, value, psi, h, c = net.step(pixels, h, c)
        >>> logits.shape, value.shape, psi.shape
        (torch.Size([6, 11]), torch.Size([6, 1]), torch.Size([6, 256]))
    """

    def __init__(self, config: VisionControllerConfig | None = None) -> None:
        super().__init__()
        self.config = config or VisionControllerConfig()
        c = self.config
        self.cnn, flat = conv_encoder(c.image_size, c.channels, c.kernel_sizes, c.strides, c.pools)
        self.project = nn.Sequential(nn.Linear(flat, c.feature_size), nn.ReLU())
        self.lstm = nn.LSTM(c.feature_size, c.hidden_size, batch_first=True)
        self._register_load_state_dict_pre_hook(_lstm_cell_keys_to_lstm)
        self.policy_head = nn.Linear(c.hidden_size, c.num_actions)
        self.value_head = nn.Linear(c.hidden_size, 1)
        with torch.no_grad():
            self.policy_head.weight.mul_(_POLICY_INIT_GAIN)
            self.policy_head.bias.zero_()
        # An ablation head works across the cameras of a world, so VisionController applies it
        # to psi once the camera dimension is back (the own heads above are then unused).
        self.ablation_head: nn.Module | None = None
        self._channels_last = False
        self._autocast_dtype: torch.dtype | None = None
        if c.head != "own":
            from pamc_torchrl.modules.ablations import ABLATION_HEADS

            self.ablation_head = ABLATION_HEADS[c.head](c.hidden_size, num_actions=c.num_actions)

    def set_compute(self, *, channels_last: bool = False, autocast_dtype: torch.dtype | None = None) -> "VisionNet":
        """How the CNN computes (not part of the architecture, not stored in checkpoints).

        Args:
            channels_last: NHWC images (oneDNN's fast layout on CPUs). The weights keep their
                contiguous layout, which weight-sync schemes (Ray, shared memory) and
                checkpoints need; NHWC weights would add about 10 % more speed on CPU.
            autocast_dtype: run the CNN and the projection under ``torch.autocast`` with this
                dtype (``torch.bfloat16``: about 2x faster on CPUs with AVX-512 BF16 / AMX); the
                weights stay float32, the features are returned as float32 and the LSTM and the
                heads run in float32. ``None``: float32 throughout (the default).
        """
        self._channels_last = bool(channels_last)
        self._autocast_dtype = autocast_dtype
        return self

    def encode(self, pixels: torch.Tensor) -> torch.Tensor:
        """``(M, 3, H, W)`` uint8 (or float in [0, 255]) -> ``(M, feature_size)`` appearance features.

        The CNN is channels-first, as torch's convolutions are; :class:`VisionController` permutes the env's
        ``(..., H, W, 3)`` pixels into this view (no copy: its memory is then ``channels_last``).
        """
        if tuple(pixels.shape[-2:]) != self.config.image_size:
            raise ValueError(f"images are {tuple(pixels.shape[-2:])}, the CNN was built for "
                             f"image_size={self.config.image_size}")
        # channels_last compute takes a permuted view as it is; the default compute runs on contiguous NCHW
        # (copied here while still uint8), the layout the shipped weights' figures were computed in.
        pixels = pixels.contiguous(memory_format=torch.channels_last if self._channels_last else torch.contiguous_format)
        x = pixels.to(self.project[0].weight.dtype) * PIXEL_SCALE - PIXEL_CENTRE
        if self._channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        if self._autocast_dtype is None:
            return self.project(self.cnn(x))
        with torch.autocast(x.device.type, dtype=self._autocast_dtype):
            features = self.project(self.cnn(x))
        return features.float()

    def heads(self, psi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Logits and value of the features ``psi``."""
        return self.policy_head(psi), self.value_head(psi)

    def step(self, pixels: torch.Tensor, hidden: torch.Tensor, cell: torch.Tensor
             ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """One recurrent step over ``M`` flattened camera images.

        Returns:
            ``logits (M, A)``, ``value (M, 1)``, ``psi (M, H)``, next ``hidden`` and ``cell`` ``(M, H)``.
        """
        psi, (hidden, cell) = self.lstm(self.encode(pixels)[:, None], (hidden[None], cell[None]))
        hidden, cell = hidden[0], cell[0]
        logits, value = self.heads(hidden)
        return logits, value, hidden, hidden, cell

    def sequence(self, pixels: torch.Tensor, is_init: torch.Tensor, hidden: torch.Tensor, cell: torch.Tensor
                 ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Sequences of ``M`` flattened cameras over ``T`` steps.

        Args:
            pixels: ``(M, T, 3, H, W)``.
            is_init: ``(M, T)`` bool; the state is zeroed before a step that starts an episode.
            hidden, cell: ``(M, H)`` states at the input of ``t = 0``.

        Returns:
            ``logits (M, T, A)``, ``value (M, T, 1)``, ``psi (M, T, H)`` and the states after
            every step: ``hidden`` ``(M, T, H)`` (= psi), ``cell`` ``(M, T, H)`` (after the last
            step; zeros before it, TorchRL's ``LSTMModule`` convention).
        """
        m, t = pixels.shape[:2]
        # The CNN runs once over every image of the batch; only the LSTM is sequential, and
        # nn.LSTM runs each stretch between episode starts (of any sequence) in one call.
        features = self.encode(pixels.reshape(m * t, *pixels.shape[2:])).reshape(m, t, -1)
        is_init = is_init.bool()
        starts = [0, *(is_init[:, 1:].any(0).nonzero().flatten() + 1).tolist(), t]
        hidden, cell = hidden[None], cell[None]
        pieces = []
        for begin, end in zip(starts[:-1], starts[1:]):
            keep = (~is_init[:, begin]).to(hidden.dtype)[None, :, None]
            out, (hidden, cell) = self.lstm(features[:, begin:end], (hidden * keep, cell * keep))
            pieces.append(out)
        psi = torch.cat(pieces, 1)
        cell_seq = torch.cat([torch.zeros_like(psi[:, :-1]), cell[0][:, None]], 1)
        logits, value = self.heads(psi)
        return logits, value, psi, psi, cell_seq


class VisionController(TensorDictModule):
    """The vision controller as a recurrent ``TensorDictModule`` over a camera group.

    Reads ``("agents", "pixels")`` ``(*lead, N, H, W, 3)`` uint8 (the env's, TorchRL's pixel layout; the CNN
    runs channels-first on a permuted view), the root ``"is_init"`` and the
    LSTM states ``("agents", "vision_hidden" | "vision_cell")`` ``(*lead, N, H)`` (zeros when
    absent); writes the logits, the value, psi, and the next states under ``"next"``. See the
    module docstring for step and sequence mode. Sampling is left to :func:`make_vision_actor`.

    Args:
        config: architecture (:class:`VisionControllerConfig`); keyword overrides below win.
        in_keys: ``[pixels, is_init, hidden, cell]``.
        out_keys: ``[logits, state_value, features, ("next", hidden), ("next", cell)]``.
        **overrides: fields of :class:`VisionControllerConfig`.

    Examples:
        >>> from torchrl.envs import TransformedEnv
        >>> from torchrl.modules.utils import get_env_transforms_from_module
        >>> from pamc_torchrl.envs import SapienTrackingEnv
        >>> base = SapienTrackingEnv("garden", resolution=(32, 32), seed=0)  # doctest: +SKIP
        >>> actor = make_vision_actor(VisionController(image_size=(32, 32)))  # doctest: +SKIP
        >>> env = TransformedEnv(base, get_env_transforms_from_module(actor))  # doctest: +SKIP
        >>> env.rollout(5, actor)[keys.VISION_FEATURES].shape  # doctest: +SKIP
        torch.Size([1, 5, 4, 256])
    """

    def __init__(
        self,
        config: VisionControllerConfig | None = None,
        in_keys: Sequence = (keys.PIXELS, keys.IS_INIT, keys.VISION_HIDDEN, keys.VISION_CELL),
        out_keys: Sequence | None = None,
        **overrides,
    ) -> None:
        base = asdict(config) if config is not None else {}
        config = VisionControllerConfig(**{**base, **overrides})
        in_keys = list(in_keys)
        if len(in_keys) != 4:
            raise ValueError(f"VisionController needs 4 in_keys (pixels, is_init, hidden, cell), got {in_keys}")
        if out_keys is None:
            out_keys = [keys.VISION_LOGITS, keys.VISION_STATE_VALUE, keys.VISION_FEATURES,
                        ("next", *_as_tuple(in_keys[2])), ("next", *_as_tuple(in_keys[3]))]
        out_keys = list(out_keys)
        if len(out_keys) != 5:
            raise ValueError(f"VisionController needs 5 out_keys (logits, value, features, next hidden, next cell), "
                             f"got {out_keys}")
        if config.head == "sv_p":
            in_keys.append(keys.POSE)  # SV+P fuses the group's poses
        super().__init__(VisionNet(config), in_keys=in_keys, out_keys=out_keys)

    @property
    def config(self) -> VisionControllerConfig:
        """The architecture, as stored in checkpoints."""
        return self.module.config

    def value_parameters(self) -> list[nn.Parameter]:
        """The parameters of the value head alone (the own head's, or an ablation head's critic): what a critic
        warm-up trains while the rest is frozen."""
        net: VisionNet = self.module
        head = net.ablation_head.critic if net.ablation_head is not None else net.value_head
        return list(head.parameters())

    @classmethod
    def from_env(cls, env, **kwargs) -> "VisionController":
        """A controller whose image size and action head match ``env``'s specs."""
        base = getattr(env, "base_env", env)
        pixels = base.full_observation_spec[keys.PIXELS]
        num_actions = int(base.full_action_spec[keys.ACTION].space.n)
        return cls(image_size=tuple(pixels.shape[-3:-1]), num_actions=num_actions, **kwargs)

    def forward(self, tensordict: TensorDictBase, *args, **kwargs) -> TensorDictBase:
        pixels_key, init_key, hidden_key, cell_key = self.in_keys[:4]
        pixels = tensordict.get(pixels_key)
        if pixels.ndim < 4 or pixels.shape[-1] != 3:
            raise ValueError(f"{pixels_key} must be (*lead, N, H, W, 3) (TorchRL's pixel layout, as SapienTrackingEnv "
                             f"emits it), got shape {tuple(pixels.shape)}")
        lead = pixels.shape[:-4]
        num_cameras = pixels.shape[-4]
        size = self.config.hidden_size
        hidden = tensordict.get(hidden_key, None)
        cell = tensordict.get(cell_key, None)
        if hidden is None or cell is None:
            hidden = cell = pixels.new_zeros((*lead, num_cameras, size), dtype=torch.float32)
        is_init = tensordict.get(init_key, None)
        if is_init is None:
            if tensordict.get(hidden_key, None) is not None:
                raise KeyError(
                    f"VisionController found LSTM states at {hidden_key} but no {init_key!r} flag, so it cannot tell "
                    "where episodes start. Add torchrl.envs.InitTracker() and controller.make_tensordict_primer() to "
                    "the env (torchrl.modules.utils.get_env_transforms_from_module(policy) builds both).")
            is_init = torch.zeros((*lead, 1), dtype=torch.bool, device=pixels.device)
        # (*lead, 1) at the root -> (*lead, N): every camera of a world starts together.
        is_init = is_init.reshape(*lead, -1)[..., :1].expand(*lead, num_cameras).bool()
        net: VisionNet = self.module
        sequence = recurrent_mode() and len(lead) in (1, 2)
        if recurrent_mode() and len(lead) not in (1, 2):
            raise ValueError(f"under set_recurrent_mode(True) {pixels_key} must be (B, T, N, H, W, 3) or "
                             f"(T, N, H, W, 3), got shape {tuple(pixels.shape)}")
        if sequence:
            outputs = self._sequence(net, pixels, is_init, hidden, cell, lead, num_cameras)
        else:
            outputs = self._step(net, pixels, is_init, hidden, cell, lead, num_cameras)
        if net.ablation_head is not None:  # (*lead, N, H) psi -> logits and value across the cameras
            extra = [tensordict.get(self.in_keys[4])] if self.config.head == "sv_p" else []
            outputs[0], outputs[1] = net.ablation_head(outputs[2], *extra)
        for key, value in zip(self.out_keys, outputs):
            tensordict.set(key, value)
        return tensordict

    @staticmethod
    def _step(net: VisionNet, pixels, is_init, hidden, cell, lead, num_cameras):
        m = max(lead.numel(), 1) * num_cameras
        keep = (~is_init).reshape(m, 1).to(hidden.dtype)
        out = net.step(pixels.reshape(m, *pixels.shape[-3:]).permute(0, 3, 1, 2), hidden.reshape(m, -1) * keep,
                       cell.reshape(m, -1) * keep)
        return [o.reshape(*lead, num_cameras, -1) for o in out]

    @staticmethod
    def _sequence(net: VisionNet, pixels, is_init, hidden, cell, lead, num_cameras):
        if len(lead) == 1:  # (T, N, ...) under set_recurrent_mode(True)
            pixels, is_init, hidden, cell = pixels[None], is_init[None], hidden[None], cell[None]
        b, t = pixels.shape[:2]
        # (B, T, N, ...) -> (B * N, T, ...): every camera is one sequence.
        flat_pixels = pixels.transpose(1, 2).reshape(b * num_cameras, t, *pixels.shape[-3:]).permute(0, 1, 4, 2, 3)
        flat_init = is_init.transpose(1, 2).reshape(b * num_cameras, t)
        h0 = hidden[:, 0].reshape(b * num_cameras, -1)
        c0 = cell[:, 0].reshape(b * num_cameras, -1)
        out = net.sequence(flat_pixels, flat_init, h0, c0)
        out = [o.reshape(b, num_cameras, t, -1).transpose(1, 2) for o in out]
        return [o[0] for o in out] if len(lead) == 1 else out

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the zero LSTM states in the env's specs (torchrl convention)."""
        return _GroupStatePrimer([_as_tuple(k) for k in self.in_keys[2:4]], self.config.hidden_size)


_NUM_CAMERAS_PLACEHOLDER = 1
"""Camera count used before the primer sees the env (replaced when it is appended)."""


class _GroupStatePrimer(TensorDictPrimer):
    """A ``TensorDictPrimer`` for per-camera states whose camera count comes from the env.

    The states are ``(*batch, N, H)`` leaves inside the camera group; they are nested in
    Composites of shape ``(N,)`` so the group sub-TensorDict keeps its ``(*batch, N)`` batch
    size. ``N`` is read from the parent env's group when the primer is attached, so the same
    controller works with any number of cameras.
    """

    def __init__(self, leaves: Sequence[tuple], size: int) -> None:
        self._leaves = list(leaves)
        self._size = int(size)
        super().__init__(self._nested(_NUM_CAMERAS_PLACEHOLDER), expand_specs=True, reset_key=_ROOT_RESET_KEY)

    def _nested(self, num_cameras: int) -> dict:
        groups: dict[str, dict[str, Unbounded]] = {}
        for key in self._leaves:
            group, *rest = key
            if len(rest) != 1:
                raise ValueError(f"recurrent state keys must be (group, name), got {key}")
            groups.setdefault(group, {})[rest[0]] = Unbounded(shape=(num_cameras, self._size))
        return {g: Composite(leaves, shape=(num_cameras,)) for g, leaves in groups.items()}

    def _size_to(self, observation_spec: Composite) -> None:
        group = self._leaves[0][0]
        if group in observation_spec.keys():
            num_cameras = observation_spec[group].shape[-1]
            if self.primers[group].shape[-1] != num_cameras:
                self.primers = Composite(self._nested(num_cameras))

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        self._size_to(observation_spec)
        return super().transform_observation_spec(observation_spec)

    def set_container(self, container) -> None:
        # Attached to an env: size the states to its cameras now, so that a first ``env.reset()``
        # that comes before anything read the specs already primes (N, H) states.
        super().set_container(container)
        parent = self.parent
        if parent is not None:
            self._size_to(parent.observation_spec)


_LSTM_CELL_TENSORS = ("weight_ih", "weight_hh", "bias_ih", "bias_hh")


def upgrade_state_dict(state_dict: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """A vision controller's weights in today's names, whatever release saved them.

    Releases before the ``nn.LSTM`` had an ``nn.LSTMCell`` (``...lstm.weight_ih``): the same four
    tensors in the same gate order, which ``nn.LSTM`` names with the layer suffix ``_l0``. Works
    on the state dict of a :class:`VisionNet` or of a :class:`VisionController` (``module.`` prefix).
    """
    out = dict(state_dict)
    for key in list(out):
        head, _, name = key.rpartition(".")
        if name in _LSTM_CELL_TENSORS and (head == "lstm" or head.endswith(".lstm")):
            out[f"{key}_l0"] = out.pop(key)
    return out


def _lstm_cell_keys_to_lstm(state_dict, prefix, *args) -> None:
    """``load_state_dict`` pre-hook of :class:`VisionNet`: :func:`upgrade_state_dict` in place."""
    for name in _LSTM_CELL_TENSORS:
        old = f"{prefix}lstm.{name}"
        if old in state_dict:
            state_dict[f"{old}_l0"] = state_dict.pop(old)


def _as_tuple(key) -> tuple:
    return (key,) if isinstance(key, str) else tuple(key)


def make_vision_actor(
    controller: VisionController,
    action_key=keys.VISION_ACTION,
    log_prob_key=keys.VISION_LOG_PROB,
) -> ProbabilisticTensorDictSequential:
    """The vision controller followed by its Categorical action distribution.

    Writes ``action_key`` (a sample in ``"random"`` interaction mode, the argmax otherwise) and
    its log-probability ``log_prob_key``, besides the controller's outputs.

    Args:
        controller: the network.
        action_key: where the proposed action ``a^v`` goes.
        log_prob_key: where its log-probability goes.
    """
    head = ProbabilisticTensorDictModule(
        in_keys={"logits": controller.out_keys[0]},
        out_keys=[action_key],
        distribution_class=torch.distributions.Categorical,
        return_log_prob=True,
        log_prob_key=log_prob_key,
    )
    return ProbabilisticTensorDictSequential(controller, head)

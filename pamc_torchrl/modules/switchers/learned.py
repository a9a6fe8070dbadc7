"""Learned switchers: classifiers of "target visible" on what the cameras see.

Each reads the camera's own inputs and writes the logit ``("agents", "switch_logit")``, the probability
``("agents", "switch_prob")`` and the thresholded label ``("agents", "switch_label")``, ``(*lead, N, 1)``:

* :class:`LearnedSwitcher` (the paper's): an MLP on the vision controller's recurrent features psi;
* :class:`CropSwitcher`: psi and a centred crop of the view at a higher resolution, through its own CNN (the
  tracked person is near the centre and often only a few pixels tall);
* :class:`MaskSwitcher`: the person's pixels found in the full view and counted (the shipped members).

They keep no state. :func:`~pamc_torchrl.modules.switchers.combine.switcher_from_config` rebuilds one from a
checkpoint's ``switcher_config``.
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.vision import PIXEL_CENTRE, PIXEL_SCALE, conv_encoder
from pamc_torchrl.world.simulation import WorldConfig

__all__ = ["SWITCH_PROB_THRESHOLD", "LearnedSwitcher", "CropSwitcher", "MaskSwitcher", "FRACTION_LINE",
           "fraction_target"]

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

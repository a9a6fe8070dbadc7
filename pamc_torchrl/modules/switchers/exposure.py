"""ExposedSwitcher: the switcher reads each view brightened toward a target mean, as a camera's auto gain would.

The learned switchers were fitted on the training families' light. In dim scenes (a covered car park at ambient
0.05-0.3, dusk) the person is a dark patch on a dark floor and the switcher calls the view blind: on the validation
car park its recall is 0.74 at specificity 0.998. A camera's automatic gain is the general remedy: scale each view so
that its mean luminance reaches a target, never darkening it and never by more than a maximum gain.
:class:`ExposedSwitcher` wraps any switcher that reads images and lets it read them so exposed; every other module
(the vision controller, :class:`~pamc_torchrl.modules.switchers.gates.StillViewGate`, recordings) still reads the
env's own pixels. It reads no ground truth: a deployable part of the policy, in the switcher's place. In a system
file it is ``switcher.exposure: {target_mean: ..., max_gain: ...}``.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers.gates.base import SwitcherGate

__all__ = ["EXPOSED_IMAGE_KEYS", "ExposedSwitcher", "auto_exposure"]

EXPOSED_IMAGE_KEYS: tuple[NestedKey, ...] = (keys.PIXELS, keys.CROP)
"""The image keys :class:`ExposedSwitcher` exposes when its switcher reads them (uint8 ``(..., H, W, 3)``)."""


def auto_exposure(images: torch.Tensor, target_mean: float, max_gain: float) -> torch.Tensor:
    """Each image scaled so that its mean luminance (the mean of its pixels' channel means) reaches ``target_mean``.

    The gain is ``clamp(target_mean / mean, 1, max_gain)``: a view brighter than the target is left as it is, a dark
    one is brightened by at most ``max_gain``; values are clipped to 255.

    Args:
        images: uint8 ``(*lead, H, W, 3)`` (the env's pixel layout).
        target_mean: the mean luminance (of 255) a dark view is brought to.
        max_gain: the largest gain (>= 1).

    Returns:
        uint8 ``(*lead, H, W, 3)``.

    Examples:
        >>> dark = torch.full((1, 2, 2, 3), 40, dtype=torch.uint8)
        >>> auto_exposure(dark, 120.0, 4.0)[0, 0, 0].tolist(), auto_exposure(dark, 250.0, 2.0)[0, 0, 0].tolist()
        ([120, 120, 120], [80, 80, 80])
    """
    if images.dtype != torch.uint8 or images.dim() < 3 or images.shape[-1] != 3:
        raise ValueError(f"images must be uint8 (..., H, W, 3), got {images.dtype} {tuple(images.shape)}")
    x = images.float()
    mean = x.mean(dim=(-3, -2, -1), keepdim=True)
    gain = (target_mean / mean.clamp_min(1.0)).clamp(1.0, max_gain)
    return (x * gain).round_().clamp_(0, 255).to(torch.uint8)


class ExposedSwitcher(SwitcherGate):
    """Switcher wrapper: the wrapped switcher reads its images through :func:`auto_exposure`.

    Args:
        switcher: the wrapped switcher; it must read one of :data:`EXPOSED_IMAGE_KEYS` (a
            :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` reads ``pixels``, a
            :class:`~pamc_torchrl.modules.switchers.CropSwitcher` the ``crop``).
        target_mean: the mean luminance (of 255) a darker view is brought to, in ``(0, 255]``.
        max_gain: the largest gain, >= 1 (1: no exposure).
        image_keys: the keys exposed, where the switcher reads them.

    The TensorDict's images are replaced only while the switcher runs, then put back: what the module writes are the
    switcher's own outputs. Its ``threshold`` and ``crop_zoom`` are the switcher's (:class:`SwitcherGate`'s
    pass-through; here setting ``threshold`` sets the switcher's too).
    """

    def __init__(self, switcher: TensorDictModuleBase, target_mean: float = 160.0, max_gain: float = 4.0,
                 image_keys: Sequence[NestedKey] = EXPOSED_IMAGE_KEYS) -> None:
        super().__init__(switcher)
        if isinstance(target_mean, bool) or not isinstance(target_mean, (int, float)) or not 0 < target_mean <= 255:
            raise ValueError(f"target_mean={target_mean!r} must be a number in (0, 255] (a mean luminance of 255)")
        if isinstance(max_gain, bool) or not isinstance(max_gain, (int, float)) or not 1 <= max_gain < float("inf"):
            raise ValueError(f"max_gain={max_gain!r} must be a number >= 1 (the largest brightening)")
        exposed = [k for k in image_keys if k in switcher.in_keys]
        if not exposed:
            raise ValueError(f"{type(switcher).__name__} reads {switcher.in_keys}, none of the image keys "
                             f"{list(image_keys)}: nothing to expose")
        self.target_mean = float(target_mean)
        self.max_gain = float(max_gain)
        self.exposed_keys = exposed
        self.in_keys = list(switcher.in_keys)
        self.out_keys = list(switcher.out_keys)

    @SwitcherGate.threshold.setter
    def threshold(self, value: float) -> None:
        self.switcher.threshold = value

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        raw = {k: tensordict.get(k) for k in self.exposed_keys}
        for k, images in raw.items():
            tensordict.set(k, auto_exposure(images, self.target_mean, self.max_gain))
        try:
            self.switcher(tensordict)
        finally:
            for k, images in raw.items():
                tensordict.set(k, images)
        return tensordict

"""Photometric augmentation of camera images: what a deployed camera sees that rendered training views do not.

:class:`PhotometricAugment` changes a batch of uint8 images ``(B, 3, H, W)`` at random: brightness
(mostly darker: dim car parks and halls), contrast about each image's mean, a colour cast, sensor
noise and a slight blur. Labels and masks are untouched, since none of it moves the person's pixels.
``fit.photometric`` of ``recipes/train_switcher.py`` scales it.

Examples:
    >>> import torch
    >>> images = torch.full((4, 3, 8, 8), 128, dtype=torch.uint8)
    >>> out = PhotometricAugment()(images, torch.Generator().manual_seed(0))
    >>> out.shape, out.dtype
    (torch.Size([4, 3, 8, 8]), torch.uint8)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F

from pamc_torchrl.validation import InvalidValueError

__all__ = ["PhotometricAugment"]


@dataclass(frozen=True)
class PhotometricAugment:
    """Random brightness, contrast, colour, noise and blur, each image on its own.

    Attributes:
        strength: scales every range below (0: the images pass unchanged).
        probability: share of the images that are changed.
        darker_log: brightness factor drawn log-uniform in ``[exp(-darker_log), exp(brighter_log)]``
            (times ``strength``): darker views are the commoner failure.
        brighter_log: see ``darker_log``.
        contrast: contrast factor in ``[1 - contrast, 1 + contrast]`` about each image's mean.
        colour: per-channel gain in ``[1 - colour, 1 + colour]`` (a colour cast, white balance).
        noise_std: the Gaussian noise's standard deviation is drawn in ``[0, noise_std]`` (0-255 units).
        blur_probability: share of the changed images that are also blurred (3x3 box filter).
    """

    strength: float = 1.0
    probability: float = 0.8
    darker_log: float = 1.0
    brighter_log: float = 0.4
    contrast: float = 0.4
    colour: float = 0.15
    noise_std: float = 8.0
    blur_probability: float = 0.25

    def __post_init__(self) -> None:
        for name in ("strength", "darker_log", "brighter_log", "contrast", "colour", "noise_std"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise InvalidValueError(f"PhotometricAugment.{name}={value!r} must be a number >= 0")
        for name in ("probability", "blur_probability"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise InvalidValueError(f"PhotometricAugment.{name}={getattr(self, name)!r} must be in [0, 1]")
        if self.strength * self.contrast >= 1.0 or self.strength * self.colour >= 1.0:
            raise InvalidValueError(f"PhotometricAugment: strength x contrast ({self.strength * self.contrast:g}) and "
                                    f"strength x colour ({self.strength * self.colour:g}) must stay below 1")

    def __call__(self, images: torch.Tensor, generator: torch.Generator, shared_dims: int = 0) -> torch.Tensor:
        """``images`` (uint8 ``(*batch, 3, H, W)``) changed at random; same shape and dtype.

        Args:
            images: uint8 images, any number of leading batch dimensions (at least one).
            generator: the source of every random draw.
            shared_dims: the last this many batch dimensions share one draw of brightness, contrast,
                colour, blur and noise level (e.g. ``1`` for ``(sequences, time, 3, H, W)``: one camera's
                light stays the same through its sequence; the noise itself is drawn per image).
        """
        if images.dtype != torch.uint8 or images.dim() < 4 or images.shape[-3] != 3:
            raise InvalidValueError(f"PhotometricAugment reads uint8 (..., 3, H, W) images; got {images.dtype} "
                                    f"{tuple(images.shape)}")
        batch_dims = images.dim() - 3
        if not (isinstance(shared_dims, int) and 0 <= shared_dims < batch_dims):
            raise InvalidValueError(f"PhotometricAugment: shared_dims={shared_dims!r} must be an int in "
                                    f"[0, {batch_dims - 1}] for images of shape {tuple(images.shape)}")
        if self.strength == 0 or self.probability == 0 or images.numel() == 0:
            return images
        device = images.device
        drawn = tuple(images.shape[:batch_dims - shared_dims])
        ones = (1,) * shared_dims
        s = self.strength

        def uniform(low: float, high: float, *shape: int) -> torch.Tensor:
            draw = low + (high - low) * torch.rand((*drawn, *shape), generator=generator)
            return draw.reshape(*drawn, *ones, *shape).to(device)

        def chance(probability: float) -> torch.Tensor:
            return (torch.rand(drawn, generator=generator) < probability).reshape(*drawn, *ones, 1, 1, 1).to(device)

        x = images.float()
        mean = x.mean((-3, -2, -1), keepdim=True)
        contrast = uniform(1 - s * self.contrast, 1 + s * self.contrast, 1, 1, 1)
        x = mean + (x - mean) * contrast
        x = x * torch.exp(uniform(-s * self.darker_log, s * self.brighter_log, 1, 1, 1))
        x = x * uniform(1 - s * self.colour, 1 + s * self.colour, 3, 1, 1)
        noise = torch.randn(x.shape, generator=generator).to(device) * uniform(0.0, s * self.noise_std, 1, 1, 1)
        x = x + noise
        flat = x.reshape(-1, *x.shape[-3:])
        blurred = F.avg_pool2d(F.pad(flat, (1, 1, 1, 1), mode="replicate"), 3, stride=1).reshape(x.shape)
        x = torch.where(chance(self.blur_probability), blurred, x)
        changed = chance(self.probability)
        return torch.where(changed, x.round().clamp(0, 255).to(torch.uint8), images)

"""Photometric augmentation: shapes kept, labels untouched, darker and brighter views, bad settings refused."""

from __future__ import annotations

import pytest
import torch

from pamc_torchrl.training.augment import PhotometricAugment
from pamc_torchrl.validation import InvalidValueError


def images(n: int = 256) -> torch.Tensor:
    return torch.randint(40, 216, (n, 3, 16, 16), dtype=torch.uint8, generator=torch.Generator().manual_seed(0))


def test_it_changes_most_views_and_spans_dark_to_bright():
    x = images()
    y = PhotometricAugment()(x, torch.Generator().manual_seed(1))
    assert y.shape == x.shape and y.dtype == torch.uint8
    changed = (y != x).flatten(1).any(1).float().mean()
    assert 0.65 < changed < 0.95  # probability 0.8
    ratio = y.float().mean((1, 2, 3)) / x.float().mean((1, 2, 3))
    assert ratio.min() < 0.5 and ratio.max() > 1.3  # a dim car park and a bright square
    # the same generator state gives the same views
    torch.testing.assert_close(PhotometricAugment()(x, torch.Generator().manual_seed(1)), y)


def test_strength_zero_is_the_identity():
    x = images(8)
    assert torch.equal(PhotometricAugment(strength=0.0)(x, torch.Generator()), x)


def test_bad_settings_and_inputs_are_refused():
    with pytest.raises(InvalidValueError, match="probability=1.5"):
        PhotometricAugment(probability=1.5)
    with pytest.raises(InvalidValueError, match="must stay below 1"):
        PhotometricAugment(strength=3.0)
    with pytest.raises(InvalidValueError, match="uint8"):
        PhotometricAugment()(torch.zeros(2, 3, 4, 4), torch.Generator())

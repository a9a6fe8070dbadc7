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


def test_a_sequence_shares_one_draw_of_its_light():
    """``shared_dims=1``: each (camera, time) sequence keeps one brightness; sequences differ."""
    flat = torch.full((6, 5, 3, 8, 8), 128, dtype=torch.uint8)
    augment = PhotometricAugment(noise_std=0.0, blur_probability=0.0, probability=1.0)
    y = augment(flat, torch.Generator().manual_seed(2), shared_dims=1)
    assert y.shape == flat.shape
    means = y.float().mean((2, 3, 4))  # (sequence, time)
    assert torch.equal(means, means[:, :1].expand_as(means))  # the same light through each sequence
    assert means[:, 0].unique().numel() == 6  # a draw of its own for every sequence
    # without sharing, the frames of one sequence differ
    z = augment(flat, torch.Generator().manual_seed(2), shared_dims=0)
    assert z.float().mean((2, 3, 4)).std(1).min() > 0
    # a (B, 3, H, W) batch draws the stream it drew before shared_dims existed (the switchers' fits repeat)
    x = images(16)
    assert int(PhotometricAugment()(x, torch.Generator().manual_seed(1)).long().sum()) == 1302441


def test_shared_dims_out_of_range_is_refused():
    with pytest.raises(InvalidValueError, match=r"shared_dims=1 must be an int in \[0, 0\]"):
        PhotometricAugment()(images(2), torch.Generator(), shared_dims=1)


def test_dagger_photometric_is_checked_by_the_vision_config():
    from pamc_torchrl.training.vision_config import train_vision_config

    assert train_vision_config({"dagger": {"photometric": 0.5}}).dagger.photometric == 0.5
    with pytest.raises(InvalidValueError, match=r"^dagger.photometric=3.0: .*must stay below 1"):
        train_vision_config({"dagger": {"photometric": 3.0}})

"""EnsembleSwitcher: learned switchers whose probabilities are combined."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers import CropSwitcher, EnsembleSwitcher, LearnedSwitcher, switcher_from_config

SMALL = dict(image_size=(16, 16), channels=(4, 4), kernel_sizes=(3, 3), strides=(1, 1), pools=(2, 2),
             crop_feature_size=8, hidden_sizes=(8,))


def _td() -> TensorDict:
    g = torch.Generator().manual_seed(0)
    return TensorDict({keys.VISION_FEATURES: torch.randn(2, 3, 6, generator=g),
                       keys.CROP: torch.randint(0, 256, (2, 3, 16, 16, 3), generator=g, dtype=torch.uint8)},
                      batch_size=[2])


def _members():
    torch.manual_seed(0)
    return LearnedSwitcher(feature_size=6, hidden_sizes=(8,)), CropSwitcher(feature_size=6, crop_zoom=3.0, **SMALL)


@pytest.mark.parametrize("reduce", ["mean", "min", "max"])
def test_the_combined_probability_is_the_members_reduced(reduce):
    psi, crop = _members()
    td = _td()
    p_psi = psi(td.clone())[keys.SWITCH_PROB]
    p_crop = crop(td.clone())[keys.SWITCH_PROB]
    expected = {"mean": (p_psi + p_crop) / 2, "min": torch.minimum(p_psi, p_crop),
                "max": torch.maximum(p_psi, p_crop)}[reduce]
    out = EnsembleSwitcher([psi, crop], reduce=reduce)(td)
    torch.testing.assert_close(out[keys.SWITCH_PROB], expected)
    assert torch.equal(out[keys.SWITCH_LABEL], (out[keys.SWITCH_PROB] > 0.5).float())
    assert not {keys.SWITCH_LOGIT, keys.SWITCH_PROB} - set(out.keys(True))


def test_the_env_renders_the_crop_members_zoom_and_the_config_rebuilds_it():
    psi, crop = _members()
    ensemble = EnsembleSwitcher([psi, crop], reduce="min", threshold=0.4)
    assert ensemble.crop_zoom == 3.0 and ensemble.feature_size == 6
    assert EnsembleSwitcher([psi, LearnedSwitcher(feature_size=6, hidden_sizes=(8,))]).crop_zoom is None
    rebuilt = switcher_from_config(ensemble.config)
    rebuilt.load_state_dict(ensemble.state_dict())
    assert isinstance(rebuilt, EnsembleSwitcher) and rebuilt.reduce == "min" and rebuilt.threshold == 0.4
    torch.testing.assert_close(rebuilt(_td())[keys.SWITCH_PROB], ensemble(_td())[keys.SWITCH_PROB])


def test_invalid_ensembles_are_clear_errors():
    psi, crop = _members()
    with pytest.raises(ValueError, match="two or more"):
        EnsembleSwitcher([psi])
    with pytest.raises(ValueError, match="reduce='median'"):
        EnsembleSwitcher([psi, crop], reduce="median")
    with pytest.raises(ValueError, match="different zooms"):
        EnsembleSwitcher([crop, CropSwitcher(feature_size=6, crop_zoom=2.0, **SMALL)])

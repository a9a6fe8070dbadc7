"""CropSwitcher: the learned switcher that reads psi and a centred crop at higher resolution."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers import CropSwitcher, LearnedSwitcher, switcher_from_config

SMALL = dict(image_size=(16, 16), channels=(4, 4), kernel_sizes=(3, 3), strides=(1, 1), pools=(2, 2),
             crop_feature_size=8, hidden_sizes=(8,))


def _td(batch: int = 2, cameras: int = 3, psi: int = 6, size: int = 16) -> TensorDict:
    g = torch.Generator().manual_seed(0)
    return TensorDict({keys.VISION_FEATURES: torch.randn(batch, cameras, psi, generator=g, requires_grad=True),
                       keys.CROP: torch.randint(0, 256, (batch, cameras, size, size, 3), generator=g,
                                                dtype=torch.uint8)}, batch_size=[batch])


def test_writes_the_learned_switchers_outputs_per_camera():
    switcher = CropSwitcher(feature_size=6, **SMALL)
    td = switcher(_td())
    for key in (keys.SWITCH_LOGIT, keys.SWITCH_PROB, keys.SWITCH_LABEL):
        assert td[key].shape == (2, 3, 1)
    assert torch.equal(td[keys.SWITCH_LABEL], (td[keys.SWITCH_PROB] > 0.5).float())
    torch.testing.assert_close(td[keys.SWITCH_PROB], torch.sigmoid(td[keys.SWITCH_LOGIT]))


def test_each_camera_is_classified_from_its_own_crop_and_psi():
    switcher = CropSwitcher(feature_size=6, **SMALL)
    td = _td()
    full = switcher(td.clone())[keys.SWITCH_LOGIT]
    td[keys.CROP][:, 1] = 0
    changed = switcher(td)[keys.SWITCH_LOGIT]
    assert torch.equal(full[:, [0, 2]], changed[:, [0, 2]]) and not torch.equal(full[:, 1], changed[:, 1])


def test_the_switcher_never_trains_the_vision_features():
    switcher = CropSwitcher(feature_size=6, **SMALL)
    td = _td()
    switcher(td)[keys.SWITCH_LOGIT].sum().backward()
    assert td[keys.VISION_FEATURES].grad is None
    assert all(p.grad is not None for p in switcher.parameters())


def test_crop_only_switcher_reads_no_features():
    switcher = CropSwitcher(feature_size=0, **SMALL)
    assert switcher.in_keys == [keys.CROP]
    td = _td()
    del td[keys.VISION_FEATURES]
    assert switcher(td)[keys.SWITCH_PROB].shape == (2, 3, 1)


def test_config_rebuilds_the_same_switcher():
    a = CropSwitcher(feature_size=6, crop_zoom=3.0, **SMALL)
    b = switcher_from_config(a.config)
    b.load_state_dict(a.state_dict())
    assert isinstance(b, CropSwitcher) and b.crop_zoom == 3.0
    td = _td()
    assert torch.equal(a(td.clone())[keys.SWITCH_LOGIT], b(td)[keys.SWITCH_LOGIT])
    assert isinstance(switcher_from_config(LearnedSwitcher(feature_size=6).config), LearnedSwitcher)


@pytest.mark.parametrize("kwargs, match", [({"crop_zoom": 0.5}, "crop_zoom"), ({"threshold": 1.0}, "threshold"),
                                           ({"feature_size": -1}, "feature_size"),
                                           ({"in_keys": [keys.CROP]}, "in_keys")])
def test_invalid_settings_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CropSwitcher(**{**SMALL, "feature_size": 6, **kwargs})


def test_wrong_crop_size_and_unknown_kind_are_clear_errors():
    with pytest.raises(ValueError, match="built for"):
        CropSwitcher(feature_size=6, **SMALL)(_td(size=20))
    with pytest.raises(ValueError, match="kind='boxes'"):
        switcher_from_config({"kind": "boxes"})


def test_fraction_head_shares_the_trunk_and_leaves_the_logit_as_it_was():
    from pamc_torchrl.modules.switchers import fraction_target

    plain = CropSwitcher(feature_size=6, **SMALL)
    with pytest.raises(ValueError, match="no fraction head"):
        plain.heads(_td()[keys.CROP], _td()[keys.VISION_FEATURES])
    torch.manual_seed(0)
    switcher = CropSwitcher(feature_size=6, fraction_head=True, **SMALL)
    td = _td()
    logit, estimate = switcher.heads(td[keys.CROP], td[keys.VISION_FEATURES])
    assert estimate.shape == logit.shape == (2, 3, 1)
    torch.testing.assert_close(logit, switcher(td.clone())[keys.SWITCH_LOGIT])
    rebuilt = switcher_from_config(switcher.config)
    rebuilt.load_state_dict(switcher.state_dict())  # the head's weights are in the state dict
    torch.testing.assert_close(rebuilt.heads(td[keys.CROP], td[keys.VISION_FEATURES])[1], estimate)
    assert "fraction_head" not in plain.config  # files without a head keep the old config
    assert switcher_from_config(plain.config).fraction_head is False
    torch.testing.assert_close(fraction_target(torch.tensor([0.0, 1e-3, -1e-4])),
                               torch.tensor([0.0, 0.6931472, 0.0]))

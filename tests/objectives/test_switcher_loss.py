"""SwitcherLoss equals hand-computed (weighted) BCE; accuracy is the thresholded agreement."""

from __future__ import annotations

import math

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import LearnedSwitcher
from pamc_torchrl.objectives import SwitcherLoss

LOGITS = [2.0, -1.0, 0.5, -3.0]
VISIBLE = [True, True, False, False]


def linear_switcher() -> LearnedSwitcher:
    """A switcher whose logit is the first feature (no hidden layer, weight e_0, bias 0)."""
    switcher = LearnedSwitcher(feature_size=3, hidden_sizes=())
    with torch.no_grad():
        switcher.net[0].weight.copy_(torch.tensor([[1.0, 0.0, 0.0]]))
        switcher.net[0].bias.zero_()
    return switcher


def batch() -> TensorDict:
    features = torch.zeros(1, 4, 3)
    features[0, :, 0] = torch.tensor(LOGITS)
    features[0, :, 1:] = 7.0  # ignored by the linear switcher
    visible = torch.tensor(VISIBLE).reshape(1, 4, 1)
    return TensorDict({keys.VISION_FEATURES: features, keys.GT_VISIBLE: visible}, batch_size=[1])


def bce(logit: float, y: bool) -> float:
    p = 1.0 / (1.0 + math.exp(-logit))
    return -math.log(p) if y else -math.log(1.0 - p)


def test_unweighted_loss_is_the_mean_bce():
    out = SwitcherLoss(linear_switcher())(batch())
    expected = sum(bce(z, y) for z, y in zip(LOGITS, VISIBLE)) / 4
    assert float(out["loss_switcher"]) == pytest.approx(expected, rel=1e-6)
    # labels: [1, 0, 1, 0] vs truth [1, 1, 0, 0] -> 2 of 4 right; 1 of 2 visible found
    assert float(out["switcher_accuracy"]) == pytest.approx(0.5)
    assert float(out["switcher_recall"]) == pytest.approx(0.5)
    assert float(out["visible_fraction"]) == pytest.approx(0.5)
    assert not out["switcher_accuracy"].requires_grad


def test_fixed_class_weights_and_coefficient():
    out = SwitcherLoss(linear_switcher(), positive_weight=3.0, negative_weight=1.0, coeff=2.0)(batch())
    weights = [3.0 if y else 1.0 for y in VISIBLE]
    expected = 2.0 * sum(w * bce(z, y) for w, z, y in zip(weights, LOGITS, VISIBLE)) / sum(weights)
    assert float(out["loss_switcher"]) == pytest.approx(expected, rel=1e-6)


def test_balanced_weighting_gives_each_class_half():
    td = batch()
    td[keys.GT_VISIBLE] = torch.tensor([True, False, False, False]).reshape(1, 4, 1)
    out = SwitcherLoss(linear_switcher(), class_weighting="balanced")(td)
    positive = bce(LOGITS[0], True)
    negative = sum(bce(z, False) for z in LOGITS[1:]) / 3
    assert float(out["loss_switcher"]) == pytest.approx(0.5 * positive + 0.5 * negative, rel=1e-6)


def test_gradient_reaches_switcher_and_optionally_features():
    td = batch()
    td[keys.VISION_FEATURES] = td[keys.VISION_FEATURES].requires_grad_(True)
    switcher = linear_switcher()
    SwitcherLoss(switcher)(td)["loss_switcher"].backward()
    p = [1.0 / (1.0 + math.exp(-z)) for z in LOGITS]
    expected = [(pi - float(y)) / 4 for pi, y in zip(p, VISIBLE)]  # d mean BCE / d logit
    torch.testing.assert_close(td[keys.VISION_FEATURES].grad[0, :, 0], torch.tensor(expected))
    assert switcher.net[0].weight.grad is not None

    detached = batch()
    detached[keys.VISION_FEATURES] = detached[keys.VISION_FEATURES].requires_grad_(True)
    frozen_input = LearnedSwitcher(feature_size=3, hidden_sizes=(), detach_features=True)
    SwitcherLoss(frozen_input)(detached)["loss_switcher"].backward()
    assert detached[keys.VISION_FEATURES].grad is None


def test_switcher_labels_follow_the_threshold():
    out = linear_switcher()(batch())
    assert out[keys.SWITCH_LABEL].flatten().tolist() == [1.0, 0.0, 1.0, 0.0]
    torch.testing.assert_close(out[keys.SWITCH_PROB], torch.sigmoid(out[keys.SWITCH_LOGIT]))


def test_invalid_settings_are_refused():
    with pytest.raises(ValueError, match="class_weighting"):
        SwitcherLoss(linear_switcher(), class_weighting="inverse")
    with pytest.raises(ValueError, match="weights"):
        SwitcherLoss(linear_switcher(), positive_weight=0.0)

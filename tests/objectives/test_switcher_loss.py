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
    with pytest.raises(ValueError, match=r"positive_weight=0.0 is not allowed: expected a number > 0"):
        SwitcherLoss(linear_switcher(), positive_weight=0.0)
    with pytest.raises(ValueError, match=r"reduction='median' is not allowed: expected one of 'mean', 'sum', 'none'"):
        SwitcherLoss(linear_switcher(), reduction="median")


def test_a_users_own_switcher_module():
    # Any TensorDictModule writing one logit works; its out_key becomes the loss's logit key.
    from tensordict.nn import TensorDictModule

    mine = TensorDictModule(torch.nn.Linear(3, 1), in_keys=[keys.VISION_FEATURES], out_keys=[("agents", "my_logit")])
    with torch.no_grad():
        mine.module.weight.copy_(torch.tensor([[1.0, 0.0, 0.0]]))
        mine.module.bias.zero_()
    loss = SwitcherLoss(mine)
    assert loss.tensor_keys.logit == ("agents", "my_logit") and loss.threshold == 0.5
    out = loss(batch())
    expected = sum(bce(z, y) for z, y in zip(LOGITS, VISIBLE)) / 4
    assert float(out["loss_switcher"]) == pytest.approx(expected, rel=1e-6)
    assert float(out["switcher_specificity"]) == pytest.approx(0.5)  # hidden: logits 0.5 (wrong), -3 (right)
    out["loss_switcher"].backward()
    assert mine.module.weight.grad is not None


def test_masked_camera_steps_do_not_count():
    # TorchRL's ("collector", "mask") marks padded steps: they change neither the loss nor the metrics.
    td = TensorDict({keys.VISION_FEATURES: batch()[keys.VISION_FEATURES].expand(2, 4, 3).clone(),
                     keys.GT_VISIBLE: batch()[keys.GT_VISIBLE].expand(2, 4, 1).clone(),
                     ("collector", "mask"): torch.tensor([True, False])}, batch_size=[2])
    td[keys.VISION_FEATURES][1] = 100.0  # garbage on the padded step
    td[keys.GT_VISIBLE][1] = False
    masked = SwitcherLoss(linear_switcher())(td)
    clean = SwitcherLoss(linear_switcher())(batch())
    for key in ("loss_switcher", "switcher_accuracy", "switcher_recall", "visible_fraction"):
        assert float(masked[key]) == pytest.approx(float(clean[key]), rel=1e-6), key
    unmasked = SwitcherLoss(linear_switcher())
    unmasked.loss_mask_key = None
    assert float(unmasked(td)["loss_switcher"]) != pytest.approx(float(clean["loss_switcher"]))


def test_reduction_sum_and_none():
    losses = [bce(z, y) for z, y in zip(LOGITS, VISIBLE)]
    assert float(SwitcherLoss(linear_switcher(), reduction="sum")(batch())["loss_switcher"]) == pytest.approx(
        sum(losses), rel=1e-6)
    per_step = SwitcherLoss(linear_switcher(), reduction="none")(batch())["loss_switcher"]
    torch.testing.assert_close(per_step.flatten(), torch.tensor(losses))


def test_coefficient_is_schedulable():
    loss = SwitcherLoss(linear_switcher())
    loss.coeff = 3.0
    assert float(loss(batch())["loss_switcher"]) == pytest.approx(
        3.0 * sum(bce(z, y) for z, y in zip(LOGITS, VISIBLE)) / 4, rel=1e-6)

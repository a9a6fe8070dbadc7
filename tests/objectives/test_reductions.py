"""Every loss takes reduction="mean" | "sum" | "none" through TorchRL's _reduce_loss: "none" keeps one loss per
element (zero where the loss mask is False), "sum" is its sum, "mean" its (weighted) mean over the counted ones."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, set_interaction_type

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.evaluation import make_tracking_env
from pamc_torchrl.modules import PoseController, PoseControllerConfig, RandomSwitcher, make_phase1_policy
from pamc_torchrl.modules.switchers import LearnedSwitcher, MaskSwitcher
from pamc_torchrl.objectives import (
    ControllerMask,
    GatedA2CLoss,
    GatedPPOLoss,
    ImitationLoss,
    MaskSwitcherLoss,
    SwitcherLoss,
    TargetEstimateLoss,
    VisionA2CLoss,
    balanced_class_weights,
)

SMALL = PoseControllerConfig(embed_size=16, hidden_size=16, head_size=16)


@pytest.fixture(scope="module")
def phase1():
    torch.manual_seed(0)
    base = PoseTrackingEnv("random_room", num_envs=2, num_cameras=3, seed=0, max_steps=4)
    controller = PoseController(SMALL)
    policy = make_phase1_policy(base, controller, seed=0)
    with set_interaction_type(InteractionType.RANDOM), torch.no_grad():
        data = make_tracking_env(base, policy).rollout(7, policy, break_when_any_done=False)
    return controller, policy, data


def _check(make, data, names, counted):
    """``make(reduction)`` -> loss module; its ``names`` agree across the three reductions."""
    outs = {r: make(r)(data) for r in ("mean", "sum", "none")}
    for name in names:
        none, total, mean = outs["none"][name], outs["sum"][name], outs["mean"][name]
        assert none.dim() >= 1 and total.dim() == 0 and mean.dim() == 0, name
        torch.testing.assert_close(none.sum(), total, rtol=1e-5, atol=1e-6)
        if counted is not None:  # an unweighted loss: the mean over the counted elements
            torch.testing.assert_close(total / counted, mean, rtol=1e-5, atol=1e-6)
    return outs


def test_gated_a2c_reductions_count_only_the_masked_camera_steps(phase1):
    controller, policy, data = phase1
    mask = ControllerMask()(data.copy()).get(keys.LOSS_MASK)
    outs = _check(lambda r: GatedA2CLoss(policy.pose, controller, reduction=r), data,
                  ["loss_objective", "loss_critic", "loss_entropy"], mask.sum())
    none = outs["none"]["loss_critic"]
    assert none.shape == data.get(keys.CONTROLLER).shape
    assert bool((none[~mask.squeeze(-1)] == 0).all()) and bool((none[mask.squeeze(-1)] != 0).any())
    # the logged entropy is the masked mean whatever the reduction
    torch.testing.assert_close(outs["none"]["entropy"], outs["mean"]["entropy"])


def test_gated_a2c_runs_the_shared_trunk_once(phase1):
    """The pose controller writes logits and value: one pass with gradients per update for both; the advantage
    reuses the rollout's values and runs it once more, without gradients, on the next observations it lacks."""
    controller, policy, data = phase1
    loss = GatedA2CLoss(policy.pose, controller)
    calls = []
    handle = controller.register_forward_hook(lambda module, args, out: calls.append(torch.is_grad_enabled()))
    try:
        loss(loss.compute_advantage(data))
    finally:
        handle.remove()
    assert calls == [False, True]


def test_gated_ppo_reductions(phase1):
    controller, policy, data = phase1
    mask = ControllerMask()(data.copy()).get(keys.LOSS_MASK)
    _check(lambda r: GatedPPOLoss(policy.pose, controller, reduction=r), data, ["loss_objective", "loss_critic"],
           mask.sum())


def test_vision_a2c_takes_reduction():
    with pytest.raises(ValueError, match="reduction"):
        from pamc_torchrl.modules.vision import VisionController, make_vision_actor

        vision = VisionController()
        VisionA2CLoss(make_vision_actor(vision), vision, reduction="median")


def test_imitation_reductions_weigh_the_counted_camera_steps(phase1):
    controller, policy, data = phase1
    mask = ControllerMask()(data.copy()).get(keys.LOSS_MASK)

    def make(reduction, weighting="none"):
        loss = ImitationLoss(controller, only_visible=False, mask=ControllerMask(), reduction=reduction,
                             class_weighting=weighting)
        loss.set_keys(logits=keys.POSE_LOGITS, target=keys.VISION_ACTION)
        return loss

    outs = _check(make, data, ["loss_imitation"], mask.sum())
    assert bool((outs["none"]["loss_imitation"][~mask.squeeze(-1)] == 0).all())
    _check(lambda r: make(r, "balanced"), data, ["loss_imitation"], None)


def test_target_estimate_reductions():
    env = PoseTrackingEnv("random_room", num_envs=8, num_cameras=4, seed=0)
    td = RandomSwitcher(4, seed=0)(env.reset())
    controller = PoseController(embed_size=16, hidden_size=16, head_size=16, num_points=0)
    outs = _check(lambda r: TargetEstimateLoss(controller, reduction=r), td, ["loss_target"], 8)
    assert outs["none"]["loss_target"].shape == (8,)


def _switcher_batch(n: int = 12) -> TensorDict:
    g = torch.Generator().manual_seed(0)
    return TensorDict({keys.VISION_FEATURES: torch.randn(n, 4, generator=g),
                       keys.GT_VISIBLE: torch.rand(n, 1, generator=g) < 0.3,
                       keys.SWITCH_SAMPLE_WEIGHT: 1 + torch.rand(n, 1, generator=g)}, batch_size=[n])


def test_switcher_loss_reductions_and_the_one_balanced_rule():
    torch.manual_seed(0)
    switcher = LearnedSwitcher(feature_size=4, hidden_sizes=(8,))
    td = _switcher_batch()
    outs = _check(lambda r: SwitcherLoss(switcher, class_weighting="balanced", reduction=r), td, ["loss_switcher"],
                  None)
    # mean = sum(w * BCE) / sum(w), with the weights of balanced_class_weights (each class half of the batch)
    visible, share = td.get(keys.GT_VISIBLE).float(), td.get(keys.SWITCH_SAMPLE_WEIGHT)
    weights = balanced_class_weights(visible, share)
    torch.testing.assert_close(weights[visible > 0].sum(), torch.tensor(6.0))
    torch.testing.assert_close(weights[visible == 0].sum(), torch.tensor(6.0))
    logit = switcher(td.copy()).get(keys.SWITCH_LOGIT)
    bce = torch.nn.functional.binary_cross_entropy_with_logits(logit, visible, reduction="none")
    torch.testing.assert_close(outs["mean"]["loss_switcher"], (weights * bce).sum() / weights.sum())
    torch.testing.assert_close(outs["none"]["loss_switcher"], weights * bce)


def test_mask_switcher_loss_terms_and_reductions():
    torch.manual_seed(0)
    switcher = MaskSwitcher(image_size=(8, 8), channels=(2, 2, 2))
    g = torch.Generator().manual_seed(1)
    mask = torch.zeros(6, 8, 8, dtype=torch.bool)
    mask[:3, 2:4, 2:5] = True
    td = TensorDict({keys.PIXELS: torch.randint(0, 255, (6, 8, 8, 3), generator=g, dtype=torch.uint8),
                     keys.GT_MASK: mask, keys.GT_VISIBLE: mask.flatten(1).any(1, keepdim=True)}, batch_size=[6])
    outs = _check(lambda r: MaskSwitcherLoss(switcher, class_weighting="balanced", count_coeff=1.0, reduction=r),
                  td, ["loss_switcher", "loss_mask", "loss_count"], None)
    cells = switcher.cell_logits(td.get(keys.PIXELS))
    cell_bce = torch.nn.functional.binary_cross_entropy_with_logits(cells, MaskSwitcher.cell_targets(mask),
                                                                    reduction="none").sum((-1, -2))
    torch.testing.assert_close(outs["mean"]["loss_mask"], 0.1 * cell_bce.mean())
    error = (torch.log1p(switcher.count(cells)) - torch.log1p(mask.flatten(1).sum(1).float())).abs()
    torch.testing.assert_close(outs["mean"]["loss_count"], error.mean())  # 3 and 3: the balanced weights are all 1
    with pytest.raises(TypeError, match="fits a MaskSwitcher"):
        MaskSwitcherLoss(LearnedSwitcher(feature_size=4))


@pytest.mark.parametrize("make", [
    lambda r: SwitcherLoss(LearnedSwitcher(feature_size=4), reduction=r),
    lambda r: TargetEstimateLoss(PoseController(embed_size=8, hidden_size=8, head_size=8, num_points=0), reduction=r),
    lambda r: ImitationLoss(reduction=r),
])
def test_an_unknown_reduction_is_refused(make):
    with pytest.raises(ValueError, match="reduction"):
        make("median")

"""ReferencePolicyLoss: KL(reference || current) of a real vision controller's logits, on the vision-driven
camera-steps; 0 at identical policies, the hand-written KL after a perturbation, TorchRL's three reductions, a
schedulable coefficient, and gradients into the current policy only."""

from __future__ import annotations

import copy

import pytest
import torch
from tensordict import TensorDict
from torchrl.modules import set_recurrent_mode

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import POSE_SIDE, VISION_SIDE, VisionController, VisionControllerConfig
from pamc_torchrl.objectives import ReferencePolicyLoss, SwitcherLoss, VisionA2CLoss

TINY = VisionControllerConfig(image_size=(16, 16), channels=(4,), kernel_sizes=(3,), strides=(2,), pools=(2,),
                              feature_size=8, hidden_size=8)
WORLDS, STEPS, CAMERAS = 2, 3, 3


def _batch(seed: int = 0) -> TensorDict:
    """A ``(worlds, time)`` batch of views, an episode start at t = 1 in world 1, and both controllers acting."""
    gen = torch.Generator().manual_seed(seed)
    is_init = torch.zeros(WORLDS, STEPS, 1, dtype=torch.bool)
    is_init[:, 0] = True
    is_init[1, 1] = True
    controller = torch.randint(0, 2, (WORLDS, STEPS, CAMERAS), generator=gen)
    controller[0, 0] = torch.tensor([VISION_SIDE, POSE_SIDE, VISION_SIDE])
    return TensorDict({keys.PIXELS: torch.randint(0, 256, (WORLDS, STEPS, CAMERAS, 16, 16, 3), dtype=torch.uint8,
                                                  generator=gen),
                       keys.IS_INIT: is_init, keys.CONTROLLER: controller,
                       keys.GT_VISIBLE: torch.rand(WORLDS, STEPS, CAMERAS, 1, generator=gen) > 0.5},
                      batch_size=[WORLDS, STEPS])


def _with_logits(vision: VisionController, batch: TensorDict) -> TensorDict:
    """The batch with the current controller's outputs (with gradients), as the A2C's pass writes them."""
    with set_recurrent_mode(True):
        return vision(batch.copy())


@pytest.fixture
def models():
    torch.manual_seed(0)
    vision = VisionController(TINY)
    reference = copy.deepcopy(vision).requires_grad_(False)
    return vision, reference


def _perturb(vision: VisionController, scale: float = 0.5) -> None:
    with torch.no_grad():
        vision.module.policy_head.weight.add_(scale * torch.randn_like(vision.module.policy_head.weight))


def _hand_written_kl(current: torch.Tensor, reference: torch.Tensor) -> torch.Tensor:
    """``sum_a p_ref(a) (log p_ref(a) - log p_cur(a))`` per camera-step, ``(..., N, 1)``."""
    log_ref, log_cur = reference.log_softmax(-1), current.log_softmax(-1)
    return (log_ref.exp() * (log_ref - log_cur)).sum(-1, keepdim=True)


def test_the_loss_is_zero_at_identical_policies(models):
    vision, reference = models
    with set_recurrent_mode(True):
        out = ReferencePolicyLoss(reference)(_with_logits(vision, _batch()))
    assert float(out["loss_reference"].detach()) == pytest.approx(0.0, abs=1e-7)
    assert float(out["reference_kl"]) == pytest.approx(0.0, abs=1e-7)
    assert float(out["reference_agreement"]) == 1.0


def test_after_a_perturbation_the_loss_is_the_masked_mean_kl(models):
    vision, reference = models
    _perturb(vision)
    batch = _batch()
    td = _with_logits(vision, batch)
    with set_recurrent_mode(True):
        out = ReferencePolicyLoss(reference)(td)
        reference_logits = reference(batch.copy()).get(keys.VISION_LOGITS)
    kl = _hand_written_kl(td.get(keys.VISION_LOGITS), reference_logits)
    vision_driven = (batch.get(keys.CONTROLLER) == VISION_SIDE).unsqueeze(-1)
    expected = kl[vision_driven].mean()
    assert float(expected.detach()) > 1e-3
    torch.testing.assert_close(out["loss_reference"].detach(), expected.detach(), rtol=1e-5, atol=1e-7)
    assert 0.0 <= float(out["reference_agreement"]) < 1.0
    # the pose-driven camera-steps do not count: changing their reference logits changes nothing
    moved = reference_logits.clone()
    moved[~vision_driven.squeeze(-1)] += torch.randn_like(moved[~vision_driven.squeeze(-1)])
    td.set(keys.REFERENCE_LOGITS, moved)
    torch.testing.assert_close(ReferencePolicyLoss()(td)["loss_reference"].detach(), expected.detach(), rtol=1e-5,
                               atol=1e-7)


def test_gradients_reach_the_current_policy_only(models):
    vision, reference = models
    _perturb(vision)
    with set_recurrent_mode(True):
        ReferencePolicyLoss(reference)(_with_logits(vision, _batch()))["loss_reference"].backward()
    assert vision.module.policy_head.weight.grad.abs().sum() > 0
    assert vision.module.cnn[0].weight.grad.abs().sum() > 0  # through the LSTM and the CNN
    assert all(p.grad is None for p in reference.parameters())
    assert vision.module.value_head.weight.grad is None  # the value head does not write the logits


def test_reductions_and_the_schedulable_coefficient(models):
    vision, reference = models
    _perturb(vision)
    td = _with_logits(vision, _batch())
    with set_recurrent_mode(True):
        outs = {r: ReferencePolicyLoss(reference, reduction=r)(td) for r in ("mean", "sum", "none")}
    none, total, mean = (outs[r]["loss_reference"].detach() for r in ("none", "sum", "mean"))
    vision_driven = (td.get(keys.CONTROLLER) == VISION_SIDE).unsqueeze(-1)
    assert none.shape == (WORLDS, STEPS, CAMERAS, 1)
    assert bool((none[~vision_driven] == 0).all()) and bool((none[vision_driven] > 0).all())
    torch.testing.assert_close(none.sum(), total)
    torch.testing.assert_close(total / vision_driven.sum(), mean)
    for out in outs.values():  # the logged KL is the masked mean whatever the reduction
        torch.testing.assert_close(out["reference_kl"], mean)

    loss = ReferencePolicyLoss(reference)
    loss.coeff = 0.25  # a schedulable buffer, as TorchRL's entropy_coeff
    with set_recurrent_mode(True):
        out = loss(td)
    assert isinstance(loss.coeff, torch.Tensor)
    torch.testing.assert_close(out["loss_reference"].detach(), 0.25 * mean)
    torch.testing.assert_close(out["reference_kl"], mean)


def test_as_an_auxiliary_loss_of_the_a2c_it_reads_the_same_pass(models):
    """VisionA2CLoss(auxiliary_losses=[SwitcherLoss, ReferencePolicyLoss]): one pass of the controller with gradients
    (the reference runs once more, without); the output has both auxiliary losses."""
    from pamc_torchrl.modules import LearnedSwitcher, make_vision_actor

    vision, reference = models
    switcher = LearnedSwitcher(feature_size=TINY.hidden_size, hidden_sizes=(8,))
    td = _batch()
    td.set(keys.ACTION, torch.randint(0, TINY.num_actions, (WORLDS, STEPS, CAMERAS)))
    td.set(keys.SAMPLE_LOG_PROB, torch.zeros(WORLDS, STEPS, CAMERAS))
    nxt = TensorDict({keys.REWARD: torch.rand(WORLDS, STEPS, CAMERAS, 1),
                      keys.GROUP_DONE: torch.zeros(WORLDS, STEPS, CAMERAS, 1, dtype=torch.bool),
                      keys.GROUP_TERMINATED: torch.zeros(WORLDS, STEPS, CAMERAS, 1, dtype=torch.bool),
                      keys.PIXELS: td.get(keys.PIXELS), keys.IS_INIT: torch.zeros(WORLDS, STEPS, 1, dtype=torch.bool)},
                     batch_size=[WORLDS, STEPS])
    for state in (keys.VISION_HIDDEN, keys.VISION_CELL):  # the recurrent state stored at collection
        td.set(state, torch.zeros(WORLDS, STEPS, CAMERAS, TINY.hidden_size))
        nxt.set(state, torch.zeros(WORLDS, STEPS, CAMERAS, TINY.hidden_size))
    td.set("next", nxt)
    with torch.no_grad(), set_recurrent_mode(True):  # the values the policy wrote at collection
        td.set(keys.VISION_STATE_VALUE, vision(td.copy()).get(keys.VISION_STATE_VALUE))
    loss = VisionA2CLoss(make_vision_actor(vision), vision,
                         auxiliary_losses=[SwitcherLoss(switcher), ReferencePolicyLoss(reference)])
    calls = []
    handle = vision.register_forward_hook(lambda module, args, out: calls.append(torch.is_grad_enabled()))
    try:
        with set_recurrent_mode(True):
            out = loss(td)
    finally:
        handle.remove()
    assert calls.count(True) == 1  # the one pass with gradients
    assert {"loss_objective", "loss_critic", "loss_switcher", "loss_reference"} <= set(out.keys())
    assert float(out["loss_reference"].detach()) == pytest.approx(0.0, abs=1e-7)


def test_bad_arguments_are_one_line_errors():
    with pytest.raises(ValueError, match=r"^reduction='avg' is not allowed: expected one of 'mean', 'sum', 'none'$"):
        ReferencePolicyLoss(reduction="avg")
    with pytest.raises(ValueError, match=r"^coeff=-1.0 is not allowed: expected a number >= 0.0$"):
        ReferencePolicyLoss(coeff=-1.0)

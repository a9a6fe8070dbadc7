"""GatedA2CLoss equals a hand-written masked A2C; gradients flow only where the pose side acted."""

from __future__ import annotations

import pytest
import torch
from tensordict.nn import (
    InteractionType,
    ProbabilisticTensorDictModule,
    ProbabilisticTensorDictSequential,
    TensorDictModule,
    set_interaction_type,
)

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import (
    POSE_SIDE,
    PoseController,
    PoseControllerConfig,
    RandomSwitcher,
    SwitchGatedPolicy,
    make_pose_actor,
)
from pamc_torchrl.objectives import ControllerMask, GatedA2CLoss, ImitationLoss
from pamc_torchrl.evaluation import make_tracking_env

SMALL = PoseControllerConfig(embed_size=16, hidden_size=16, head_size=16)
GAMMA, LMBDA, ENTROPY, CRITIC = 0.9, 0.8, 0.01, 0.5


def _rollout(policy, base, steps: int):
    env = make_tracking_env(base, policy)
    with set_interaction_type(InteractionType.RANDOM), torch.no_grad():
        return env.rollout(steps, policy, break_when_any_done=False)


@pytest.fixture(scope="module")
def phase1():
    """A 2-world, 3-camera, 9-step rollout with episode ends at steps 4 and 8."""
    torch.manual_seed(0)
    base = PoseTrackingEnv("random_room", num_envs=2, num_cameras=3, seed=0, max_steps=4)
    controller = PoseController(SMALL)
    from pamc_torchrl.modules import make_phase1_policy

    policy = make_phase1_policy(base, controller, seed=0)
    data = _rollout(policy, base, 9)
    assert data.get(("next", "done")).sum() == 4
    return controller, policy, data


def _hand_written_a2c(controller, data, normalize: bool):
    """Masked A2C with GAE, written out from the definitions."""
    inputs = lambda td: (td.get(keys.POSE), td.get(keys.SWITCH_LABEL))  # noqa: E731
    with torch.no_grad():
        value = controller.module(*inputs(data))[1]
        next_value = controller.module(*inputs(data.get("next")))[1]
    reward = data.get(("next", *keys.REWARD))
    done = data.get(("next", *keys.GROUP_DONE)).float()
    terminated = data.get(("next", *keys.GROUP_TERMINATED)).float()
    advantage = torch.zeros_like(reward)
    running = torch.zeros_like(reward[:, 0])
    for t in reversed(range(reward.shape[1])):
        delta = reward[:, t] + GAMMA * next_value[:, t] * (1 - terminated[:, t]) - value[:, t]
        running = delta + GAMMA * LMBDA * (1 - done[:, t]) * running
        advantage[:, t] = running
    target = advantage + value
    mask = (data.get(keys.CONTROLLER) == POSE_SIDE).unsqueeze(-1)
    if normalize:
        m = advantage[mask].mean()
        advantage = (advantage - m) / (((advantage - m) ** 2)[mask].mean().sqrt() + 1e-8)
    logits, new_value = controller.module(*inputs(data))
    log_prob = logits.log_softmax(-1).gather(-1, data.get(keys.ACTION).unsqueeze(-1))
    entropy = torch.distributions.Categorical(logits=logits).entropy().unsqueeze(-1)
    return {
        "loss_objective": -(log_prob * advantage)[mask].mean(),
        "loss_critic": CRITIC * ((target - new_value) ** 2)[mask].mean(),
        "loss_entropy": -ENTROPY * entropy[mask].mean(),
    }


@pytest.mark.parametrize("normalize", [False, True])
@pytest.mark.parametrize("reuse", [True, False])
def test_loss_equals_hand_written_masked_a2c(phase1, normalize, reuse):
    controller, policy, data = phase1
    loss = GatedA2CLoss(policy.pose, controller, gamma=GAMMA, lmbda=LMBDA, entropy_coeff=ENTROPY,
                        critic_coeff=CRITIC, normalize_advantage=normalize, reuse_rollout_values=reuse)
    out = loss(data)
    expected = _hand_written_a2c(controller, data, normalize)
    for name, value in expected.items():
        torch.testing.assert_close(out.get(name), value, rtol=1e-5, atol=1e-6)
    assert out.get("masked_fraction") == (data.get(keys.CONTROLLER) == POSE_SIDE).float().mean()
    # same gradients as the hand-written loss
    params = list(controller.parameters())
    got = torch.autograd.grad(sum(out.get(k) for k in expected), params)
    want = torch.autograd.grad(sum(expected.values()), params)
    for g, w in zip(got, want):
        torch.testing.assert_close(g, w, rtol=1e-4, atol=1e-7)
    assert not any(k in data.keys(True) for k in (keys.ADVANTAGE, keys.LOSS_MASK))  # the input is left alone


def pose_imitation(controller, coeff: float) -> ImitationLoss:
    """Phase 1's DAgger term: the VirtualTracker's proposal on the pose-driven camera-steps."""
    loss = ImitationLoss(controller, only_visible=False, coeff=coeff, mask=ControllerMask(POSE_SIDE))
    loss.set_keys(logits=keys.POSE_LOGITS, target=keys.VISION_ACTION)
    return loss


def test_imitation_term_is_the_masked_teacher_nll(phase1):
    controller, policy, data = phase1
    out = pose_imitation(controller, 0.5)(data)
    logits = controller.module(data.get(keys.POSE), data.get(keys.SWITCH_LABEL))[0]
    nll = -logits.log_softmax(-1).gather(-1, data.get(keys.VISION_ACTION).unsqueeze(-1))
    mask = (data.get(keys.CONTROLLER) == POSE_SIDE).unsqueeze(-1)
    torch.testing.assert_close(out.get("loss_imitation"), 0.5 * nll[mask].mean())
    assert "loss_imitation" not in GatedA2CLoss(policy.pose, controller)(data).keys()


class _LearnedVision(torch.nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.linear = torch.nn.Linear(6, 11)

    def forward(self, pose: torch.Tensor) -> torch.Tensor:
        return self.linear(pose)


def test_gradient_reaches_only_the_pose_controller_through_masked_cameras():
    torch.manual_seed(1)
    base = PoseTrackingEnv("random_room", num_envs=3, num_cameras=4, seed=1, max_steps=6)
    vision_net = _LearnedVision()
    vision = ProbabilisticTensorDictSequential(
        TensorDictModule(vision_net, in_keys=[keys.POSE], out_keys=[keys.VISION_LOGITS]),
        ProbabilisticTensorDictModule(in_keys={"logits": keys.VISION_LOGITS}, out_keys=[keys.VISION_ACTION],
                                      distribution_class=torch.distributions.Categorical, return_log_prob=True,
                                      log_prob_key=keys.VISION_LOG_PROB),
    )
    controller = PoseController(SMALL)
    policy = SwitchGatedPolicy(vision, RandomSwitcher(4, seed=1), make_pose_actor(controller))
    data = _rollout(policy, base, 8)
    mask = (data.get(keys.CONTROLLER) == POSE_SIDE)
    assert 0 < mask.float().mean() < 1

    # capture d loss / d (logits, value) per camera-step, summed over the forward passes
    # (the A2C pass, and the imitation term's own pass)
    captured = {"logits": [], "value": []}

    def keep(name):
        def hook(module, args, output):
            if output.requires_grad:  # the no-grad value pass of GAE is not what we check
                output.retain_grad()
                captured[name].append(output)
        return hook

    controller.module.policy_head.register_forward_hook(keep("logits"))
    controller.module.value_head.register_forward_hook(keep("value"))
    a2c, imitation = GatedA2CLoss(policy.pose, controller), pose_imitation(controller, 0.3)

    def loss(td):
        return a2c(td).update(imitation(td))

    out = loss(data)
    sum(v for k, v in out.items() if k.startswith("loss_")).backward()

    assert all(p.grad is None for p in vision_net.parameters())
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in controller.parameters())
    for name in ("logits", "value"):
        grad = sum(o.grad.reshape(*mask.shape, -1).abs().sum(-1) for o in captured[name] if o.grad is not None)
        assert (grad[~mask] == 0).all(), name
        assert (grad[mask] > 0).float().mean() > 0.9, name

    # numerically: what happens on vision-driven camera-steps does not change the loss at all
    perturbed = data.clone()
    reward = perturbed.get(("next", *keys.REWARD))
    reward[~mask] = torch.randn_like(reward[~mask]) * 5
    action = perturbed.get(keys.ACTION)
    action[~mask] = (action[~mask] + 3) % 11
    again = loss(perturbed)
    for name in ("loss_objective", "loss_critic", "loss_entropy", "loss_imitation"):
        torch.testing.assert_close(again.get(name), out.get(name), rtol=0, atol=0)
    changed = data.clone()
    changed.get(("next", *keys.REWARD))[mask] += 1.0
    assert not torch.allclose(loss(changed).get("loss_critic"), out.get("loss_critic"))


def test_multi_agent_keys_are_the_defaults():
    controller = PoseController(SMALL)
    loss = GatedA2CLoss(make_pose_actor(controller), controller)
    k = loss.tensor_keys
    assert (k.reward, k.done, k.terminated) == (keys.REWARD, keys.GROUP_DONE, keys.GROUP_TERMINATED)
    assert (k.action, k.value, k.controller) == (keys.ACTION, keys.POSE_STATE_VALUE, keys.CONTROLLER)
    loss.set_keys(loss_mask=("agents", "my_mask"))
    assert loss.loss_mask_key == ("agents", "my_mask")
    with pytest.raises(ValueError, match="gamma"):
        GatedA2CLoss(make_pose_actor(controller), controller, gamma=1.5)

"""ControllerMask and GatedPPOLoss: TorchRL's ClipPPOLoss counted only where the trained controller acted."""

from __future__ import annotations

import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, set_interaction_type

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import VISION_SIDE, PoseController, PoseControllerConfig, make_phase1_policy
from pamc_torchrl.objectives import ControllerMask, GatedPPOLoss
from pamc_torchrl.evaluation import make_tracking_env

SMALL = PoseControllerConfig(embed_size=16, hidden_size=16, head_size=16)


def test_gate_ands_torchrl_validity_masks():
    td = TensorDict({keys.CONTROLLER: torch.tensor([[0, 1], [0, 0]]),
                     ("collector", "mask"): torch.tensor([[True], [False]])}, batch_size=[2])
    mask = ControllerMask()(td)[keys.LOSS_MASK]
    assert mask.shape == (2, 2, 1) and mask.flatten().tolist() == [True, False, False, False]
    assert ControllerMask(VISION_SIDE, valid_keys=())(td)[keys.LOSS_MASK].flatten().tolist() == [False, True, False,
                                                                                                  False]


def _rollout(seed: int = 0):
    torch.manual_seed(seed)
    base = PoseTrackingEnv("random_room", num_envs=6, num_cameras=4, max_steps=50, seed=seed)
    controller = PoseController(SMALL)
    policy = make_phase1_policy(base, controller, seed=seed)
    env = make_tracking_env(base, policy)
    with torch.no_grad(), set_interaction_type(InteractionType.RANDOM):
        batch = env.rollout(12, policy, break_when_any_done=False)
    return policy, controller, batch


def test_only_the_trained_controllers_camera_steps_count():
    policy, controller, batch = _rollout()
    loss = GatedPPOLoss(policy.pose, controller, entropy_coeff=0.0)
    with torch.no_grad():
        reference = loss(batch)["loss_objective"]
    pose_driven = batch[keys.CONTROLLER] == 0
    assert 0 < pose_driven.float().mean() < 1
    # What was logged at the vision-driven camera-steps does not matter ...
    other = batch.clone()
    logp = other[keys.SAMPLE_LOG_PROB]
    other[keys.SAMPLE_LOG_PROB] = torch.where(pose_driven, logp, logp - 3.0)
    with torch.no_grad():
        assert torch.allclose(loss(other)["loss_objective"], reference)
    # ... at the pose-driven ones it does.
    other[keys.SAMPLE_LOG_PROB] = torch.where(pose_driven, logp - 3.0, logp)
    with torch.no_grad():
        assert not torch.allclose(loss(other)["loss_objective"], reference)


def test_a_few_ppo_epochs_train_the_pose_controller():
    policy, controller, batch = _rollout()
    loss = GatedPPOLoss(policy.pose, controller, entropy_coeff=0.01)
    batch = loss.compute_advantage(batch)  # once per batch; then epochs of minibatches
    assert keys.ADVANTAGE in batch.keys(True)
    optimizer = torch.optim.Adam(controller.parameters(), lr=1e-3)
    critic = []
    for _ in range(5):
        losses = loss(batch.reshape(-1)[torch.randperm(batch.numel())[:48]])
        total = sum(v for k, v in losses.items() if k.startswith("loss_"))
        optimizer.zero_grad()
        total.backward()
        optimizer.step()
        critic.append(float(losses["loss_critic"]))
    assert all(torch.isfinite(torch.tensor(critic))) and critic[-1] < critic[0]

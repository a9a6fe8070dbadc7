"""SwitchGatedPolicy: output keys and shapes, gating, log-probabilities, exploration modes."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from tensordict.nn import InteractionType, set_interaction_type
from torchrl.collectors import Collector
from torchrl.envs.utils import ExplorationType, set_exploration_type

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import (
    POSE_SIDE,
    VISION_SIDE,
    HoldStill,
    PoseController,
    PoseControllerConfig,
    RandomSwitcher,
    SwitchGatedPolicy,
    VirtualTracker,
    make_phase1_policy,
)
from pamc_torchrl.evaluation import make_tracking_env

CHECKPOINTS = Path(__file__).resolve().parents[2] / "checkpoints"
SMALL = PoseControllerConfig(embed_size=16, hidden_size=16, head_size=16)


def _phase1(n: int, num_envs: int = 6, seed: int = 0, **kwargs):
    torch.manual_seed(seed)
    base = PoseTrackingEnv("random_room", num_envs=num_envs, num_cameras=n, seed=seed, max_steps=50)
    policy = make_phase1_policy(base, PoseController(SMALL), seed=seed, **kwargs)
    return make_tracking_env(base, policy), policy


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_output_keys_and_shapes(n):
    env, policy = _phase1(n)
    td = policy(env.reset())
    expected = {
        keys.ACTION: ((6, n), torch.int64),
        keys.CONTROLLER: ((6, n), torch.int64),
        keys.SWITCH_LABEL: ((6, n, 1), torch.float32),
        keys.SAMPLE_LOG_PROB: ((6, n), torch.float32),
        keys.POSE_LOGITS: ((6, n, 11), torch.float32),
        keys.POSE_STATE_VALUE: ((6, n, 1), torch.float32),
        keys.POSE_ACTION: ((6, n), torch.int64),
        keys.POSE_LOG_PROB: ((6, n), torch.float32),
        keys.VISION_ACTION: ((6, n), torch.int64),
    }
    for key, (shape, dtype) in expected.items():
        assert key in policy.out_keys
        value = td.get(key)
        assert tuple(value.shape) == shape and value.dtype == dtype, key
    assert set(policy.in_keys) >= {keys.POSE, keys.GT_ERROR, keys.GT_EXPECTED_ZOOM, keys.IS_INIT}
    rollout = env.rollout(3, policy)
    assert rollout.get(keys.ACTION).shape == (6, 3, n)


def test_gate_takes_vision_action_where_label_is_one_and_pose_action_elsewhere():
    env, policy = _phase1(5, num_envs=32)
    td = policy(env.reset())
    sees = td.get(keys.SWITCH_LABEL).squeeze(-1) == 1
    controller, action = td.get(keys.CONTROLLER), td.get(keys.ACTION)
    assert torch.equal(controller, torch.where(sees, VISION_SIDE, POSE_SIDE))
    assert torch.equal(action[sees], td.get(keys.VISION_ACTION)[sees])
    assert torch.equal(action[~sees], td.get(keys.POSE_ACTION)[~sees])
    # the VirtualTracker is deterministic: its executed actions have log-probability 0
    log_prob = td.get(keys.SAMPLE_LOG_PROB)
    assert (log_prob[sees] == 0).all()
    torch.testing.assert_close(log_prob[~sees], td.get(keys.POSE_LOG_PROB)[~sees])
    assert (log_prob[~sees] < 0).all()
    # the oracle proposal is there for every camera (the pose controller's imitation teacher)
    oracle = VirtualTracker.from_env(env.base_env, out_keys=[("agents", "check")])(td.clone())
    assert torch.equal(oracle.get(("agents", "check")), td.get(keys.VISION_ACTION))


def test_deterministic_mode_is_the_argmax_and_collectors_sample():
    env, policy = _phase1(4, num_envs=64)
    td = env.reset()
    with set_interaction_type(InteractionType.DETERMINISTIC):
        a = policy(td.clone())
        b = policy(td.clone().set(keys.SWITCH_LABEL, a.get(keys.SWITCH_LABEL)).set(keys.IS_INIT, torch.zeros(64, 1, dtype=torch.bool)))
    assert torch.equal(a.get(keys.POSE_ACTION), torch.distributions.Categorical(logits=a.get(keys.POSE_LOGITS)).mode)
    assert torch.equal(a.get(keys.ACTION), b.get(keys.ACTION))
    collector = Collector(env, policy, frames_per_batch=64 * 2, total_frames=64 * 2)
    data = next(iter(collector))
    collector.shutdown()
    pose = data.get(keys.CONTROLLER) == POSE_SIDE
    argmax = data.get(keys.POSE_LOGITS).argmax(-1)
    assert (data.get(keys.ACTION)[pose] != argmax[pose]).float().mean() > 0.5  # near-uniform initial policy


def test_any_pose_side_module_plugs_in():
    base = PoseTrackingEnv("garden", num_envs=3, num_cameras=4, seed=0)
    policy = make_phase1_policy(base, HoldStill(), switcher=RandomSwitcher(4, min_blind=3, max_blind=3, seed=0))
    td = policy(make_tracking_env(base, policy).reset())
    blind = td.get(keys.CONTROLLER) == POSE_SIDE
    assert blind.sum() == 9 and (td.get(keys.ACTION)[blind] == 0).all()
    assert (td.get(keys.SAMPLE_LOG_PROB) == 0).all()


def test_parts_must_write_the_keys_the_gate_reads():
    base = PoseTrackingEnv("garden", num_envs=2, num_cameras=3, seed=0)
    with pytest.raises(ValueError, match="vision_action"):
        SwitchGatedPolicy(VirtualTracker.from_env(base), RandomSwitcher(3), HoldStill())


def _two_rollouts_after_set_seed(env, policy, steps: int, seed: int = 0) -> list:
    rollouts = []
    for _ in range(2):
        env.set_seed(seed)
        with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
            rollouts.append(env.rollout(steps, policy, break_when_any_done=False))
    return rollouts


@pytest.mark.parametrize("pose", ["fresh", "shipped"])
@pytest.mark.parametrize("mode", ["episode", "step"])
def test_a_seeded_phase1_policy_repeats_after_env_set_seed(mode, pose):
    """Issue 41: make_phase1_policy(env, ..., seed=s) drew its labels from a generator of its own that
    env.set_seed did not re-seed, so a second rollout after env.set_seed(0) had other labels and actions."""
    from pamc_torchrl.training.checkpoint import load_pose_controller

    torch.manual_seed(0)
    controller = (load_pose_controller(CHECKPOINTS / "pose_controller.pt")[0] if pose == "shipped"
                  else PoseController(SMALL))
    base = PoseTrackingEnv("random_room", num_envs=3, num_cameras=3, max_steps=8, seed=1)
    policy = make_phase1_policy(base, controller, mode=mode, seed=7)
    env = make_tracking_env(base, policy)
    first, second = _two_rollouts_after_set_seed(env, policy, 20)
    for key in (keys.SWITCH_LABEL, keys.ACTION, keys.CONTROLLER, ("next", keys.POSE), ("next", keys.GT_ERROR)):
        assert torch.equal(first[key], second[key]), key
    assert bool(first[keys.SWITCH_LABEL].std(1).gt(0).any()), "the labels change over the episodes"
    # the seed still picks the labels: another seed, the same env seed, other labels
    other = make_phase1_policy(base, controller, mode=mode, seed=8)
    assert not torch.equal(_two_rollouts_after_set_seed(env, other, 20)[0][keys.SWITCH_LABEL],
                           first[keys.SWITCH_LABEL])


def test_a_switcher_with_a_seed_of_its_own_restarts_with_its_set_seed():
    """A RandomSwitcher built alone keeps its own stream (documented): its set_seed restarts it."""
    base = PoseTrackingEnv("garden", num_envs=2, num_cameras=3, max_steps=5, seed=0)
    switcher = RandomSwitcher(3, mode="step", seed=5)
    policy = make_phase1_policy(base, HoldStill(), switcher=switcher)
    env = make_tracking_env(base, policy)
    first, second = _two_rollouts_after_set_seed(env, policy, 6)
    assert not torch.equal(first[keys.SWITCH_LABEL], second[keys.SWITCH_LABEL])
    switcher.set_seed(5)
    third = _two_rollouts_after_set_seed(env, policy, 6)[0]
    assert torch.equal(first[keys.SWITCH_LABEL], third[keys.SWITCH_LABEL])


def test_phase1_policy_without_a_seed_repeats_after_env_set_seed():
    # The random switcher draws from the env's generator: env.set_seed re-seeds the labels too.
    from tensordict.nn import InteractionType, set_interaction_type

    from pamc_torchrl.evaluation.rollouts import make_tracking_env

    base = PoseTrackingEnv("random_room", num_envs=3, num_cameras=4, max_steps=6, seed=1)
    policy = make_phase1_policy(base, PoseController())
    env = make_tracking_env(base, policy)
    rollouts = []
    for _ in range(2):
        env.set_seed(0)
        with set_interaction_type(InteractionType.DETERMINISTIC), torch.no_grad():
            rollouts.append(env.rollout(6, policy, break_when_any_done=False))
    assert torch.equal(rollouts[0][keys.SWITCH_LABEL], rollouts[1][keys.SWITCH_LABEL])
    assert torch.equal(rollouts[0][keys.ACTION], rollouts[1][keys.ACTION])
    env.set_seed(1)
    with set_interaction_type(InteractionType.DETERMINISTIC), torch.no_grad():
        other = env.rollout(6, policy, break_when_any_done=False)
    assert not torch.equal(other[keys.SWITCH_LABEL], rollouts[0][keys.SWITCH_LABEL])

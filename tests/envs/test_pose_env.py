import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.world import NUM_ACTIONS


@pytest.mark.parametrize("num_cameras", [2, 4, 6])
@pytest.mark.parametrize("num_envs", [1, 3, 16])
def test_check_env_specs(num_cameras, num_envs):
    env = PoseTrackingEnv("random_room", num_envs=num_envs, num_cameras=num_cameras, seed=0)
    check_env_specs(env)
    td = env.rollout(5)
    assert td[keys.POSE].shape == (num_envs, 5, num_cameras, 6)
    assert td["next", keys.REWARD].shape == (num_envs, 5, num_cameras, 1)
    assert td["next", keys.GROUP_DONE].shape == (num_envs, 5, num_cameras, 1)
    assert td["next", "done"].shape == (num_envs, 5, 1)
    assert td["next", keys.GT_TARGET_POSITION].shape == (num_envs, 5, 3)
    assert env.group_map == {"agents": [f"camera_{i}" for i in range(num_cameras)]}


@pytest.mark.parametrize("scenario", ["garden", "urban_city"])
def test_check_env_specs_test_maps(scenario):
    check_env_specs(PoseTrackingEnv(scenario, num_envs=4, num_cameras=4, seed=1))


def _rollout(seed, steps=60, scenario="random_room"):
    env = PoseTrackingEnv(scenario, num_envs=8, num_cameras=4, seed=seed)
    torch.manual_seed(0)  # the random policy uses the global RNG
    return env.rollout(steps, break_when_any_done=False)


def test_same_seed_same_rollout_different_seed_differs():
    a, b, c = _rollout(7), _rollout(7), _rollout(8)
    assert (a == b).all()
    assert not torch.equal(a[keys.POSE], c[keys.POSE])
    assert not torch.equal(a[keys.GT_TARGET_POSITION], c[keys.GT_TARGET_POSITION])


def test_partial_reset_only_resets_masked_worlds():
    env = PoseTrackingEnv("random_room", num_envs=6, num_cameras=3, seed=0)
    td = env.reset()
    for _ in range(5):
        td = env.rand_step(td)
        td = td["next"].clone()
    before = td.clone()
    pose_before = env.world.pose().clone()
    steps_before = env.world.state.step_count.clone()
    mask = torch.tensor([True, False, True, False, False, False])[:, None]
    td.set("_reset", mask)
    out = env.reset(td)
    keep = ~mask[:, 0]
    # the world of unmasked envs is untouched; masked ones start anew
    assert torch.equal(env.world.pose()[keep], pose_before[keep])
    assert (env.world.pose()[~keep] != pose_before[~keep]).any()
    assert env.world.state.step_count[~keep].eq(0).all()
    assert torch.equal(env.world.state.step_count[keep], steps_before[keep])
    assert torch.equal(out[keys.POSE][keep], before[keys.POSE][keep])
    assert torch.equal(out[keys.POSE][~keep], env.world.pose()[~keep])
    # the group-level mask works too
    gmask = torch.zeros(6, 3, 1, dtype=torch.bool)
    gmask[4] = True
    env.reset(TensorDict({"agents": TensorDict({"_reset": gmask}, batch_size=[6, 3])}, batch_size=[6]))
    assert env.world.state.step_count[4] == 0 and env.world.state.step_count[5] == 5


def test_truncation_at_max_steps():
    env = PoseTrackingEnv("garden", num_envs=2, num_cameras=2, max_steps=7, seed=0)
    td = env.rollout(20, VirtualTracker.from_env(env))
    assert td.shape == (2, 7)
    assert td["next", "truncated"][:, -1].all() and not td["next", "terminated"].any()
    assert td["next", keys.GROUP_TRUNCATED][:, -1].all()


def test_early_termination_when_cameras_lose_target():
    env = PoseTrackingEnv("random_room", num_envs=4, num_cameras=4, seed=0)
    assert env.early_termination and not PoseTrackingEnv("garden", num_envs=1).early_termination
    # keep turning up and left: every camera loses the target, the episode ends after the patience
    td = env.reset()
    patience = env.config.lost_patience_steps
    for step in range(60):
        td.set(keys.ACTION, torch.full((4, 4), 5))
        td = env.step(td)
        if td["next", "terminated"].all():
            break
        td = td["next"]
    assert td["next", "terminated"].all()
    assert patience < step + 1 < 60


def test_reward_matches_world_reward_and_labels():
    env = PoseTrackingEnv("urban_city", num_envs=16, num_cameras=4, seed=3)
    td = env.rollout(50, VirtualTracker.from_env(env))
    r = td["next", keys.REWARD]
    vis = td["next", keys.GT_VISIBLE]
    in_view = td["next", keys.GT_IN_VIEW]
    assert (r[~vis & in_view] == 0).all()
    assert (r[~in_view & ~vis] == -1).all()
    assert (r[vis] > -1).all() and (r <= 1).all()
    assert vis.float().mean() > 0.2 and (~vis).float().mean() > 0.05  # the map occludes often


def test_oracle_success_rate_on_test_maps():
    for scenario in ["garden", "urban_city"]:
        env = PoseTrackingEnv(scenario, num_envs=16, num_cameras=4, seed=0)
        td = env.rollout(500, VirtualTracker.from_env(env))
        from pamc_torchrl.evaluation import tracking_metrics

        m = tracking_metrics(td)
        assert m["success_rate"] >= 0.95, (scenario, m)
        assert m["mean_error_deg"] < 5.0, (scenario, m)


def test_torchrl_reward_sum_accepts_the_reward_spec():
    from torchrl.envs import RewardSum, TransformedEnv

    env = TransformedEnv(PoseTrackingEnv("garden", num_envs=2, seed=0), RewardSum(in_keys=[keys.REWARD]))
    check_env_specs(env)
    td = env.rollout(20)
    assert (td["next", "agents", "episode_reward"][:, -1].abs() > 1).any()  # the sum leaves [-1, 1]

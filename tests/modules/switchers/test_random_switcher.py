"""RandomSwitcher: the authors' blind-camera draw, labels kept in the TensorDict across steps."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.collectors import Collector
from torchrl.envs import InitTracker, TransformedEnv
from torchrl.envs.utils import check_env_specs

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import RandomSwitcher, VirtualTracker


def _env(num_envs: int, num_cameras: int, switcher: RandomSwitcher, max_steps: int = 5) -> TransformedEnv:
    base = PoseTrackingEnv("random_room", num_envs=num_envs, num_cameras=num_cameras, seed=0, max_steps=max_steps)
    return TransformedEnv(base, InitTracker()).append_transform(switcher.make_tensordict_primer())


def test_episode_mode_blinds_one_to_n_minus_one_cameras_uniformly():
    switcher = RandomSwitcher(num_cameras=5, seed=0)
    labels = switcher.draw(20_000)
    blind = (labels == 0).sum(-1)
    assert blind.min() == 1 and blind.max() == 4
    counts = torch.bincount(blind, minlength=5)[1:].float() / len(blind)
    torch.testing.assert_close(counts, torch.full((4,), 0.25), atol=0.015, rtol=0)
    # every camera is equally likely to be blind
    torch.testing.assert_close((labels == 0).float().mean(0), torch.full((5,), 0.5), atol=0.015, rtol=0)


def test_episode_mode_respects_a_fixed_number_of_blind_cameras():
    labels = RandomSwitcher(num_cameras=6, min_blind=2, max_blind=2, seed=1).draw(1000)
    assert ((labels == 0).sum(-1) == 2).all()


def test_step_mode_is_bernoulli_and_always_leaves_one_camera_seeing():
    switcher = RandomSwitcher(num_cameras=4, mode="step", see_probability=0.3, seed=0)
    labels = switcher.draw(20_000)
    assert (labels.sum(-1) >= 1).all()
    # P(see) = 0.3 plus the forced camera when nobody sees: 0.3 + 0.7**4 / 4
    assert labels.mean().item() == pytest.approx(0.3 + 0.7**4 / 4, abs=0.01)


def test_labels_persist_within_episodes_and_are_redrawn_at_resets():
    switcher = RandomSwitcher(num_cameras=4, seed=0)
    env = _env(8, 4, switcher, max_steps=5)
    check_env_specs(env)
    policy = TensorDictSequential(switcher, VirtualTracker.from_env(env.base_env))
    rollout = env.rollout(15, policy, break_when_any_done=False)
    labels = rollout.get(keys.SWITCH_LABEL).squeeze(-1)  # (8, 15, 4)
    is_init = rollout.get("is_init").squeeze(-1)
    assert is_init[:, [0, 5, 10]].all() and is_init.sum() == 8 * 3
    for start in (0, 5, 10):
        episode = labels[:, start:start + 5]
        assert (episode == episode[:, :1]).all()
    assert not torch.equal(labels[:, 0], labels[:, 5])  # 8 worlds: some draws differ
    # the primer carries the label into "next" (what the critic reads at t + 1)
    assert torch.equal(rollout.get(("next", *keys.SWITCH_LABEL)), rollout.get(keys.SWITCH_LABEL))


def test_labels_persist_in_a_collector():
    switcher = RandomSwitcher(num_cameras=3, seed=0)
    env = _env(4, 3, switcher, max_steps=50)
    policy = TensorDictSequential(switcher, VirtualTracker.from_env(env.base_env))
    collector = Collector(env, policy, frames_per_batch=4 * 10, total_frames=4 * 20)
    batches = [b.clone() for b in collector]
    collector.shutdown()
    labels = torch.cat([b.get(keys.SWITCH_LABEL) for b in batches], dim=1)  # (4, 20, 3, 1)
    assert (labels == labels[:, :1]).all()  # 20 steps, no reset: the draw of step 0 holds
    assert ((labels[:, 0] == 0).sum((-1, -2)) >= 1).all()


def test_episode_mode_without_is_init_is_a_clear_error():
    switcher = RandomSwitcher(num_cameras=2, seed=0)
    td = TensorDict({keys.GROUP: TensorDict({"switch_label": torch.ones(3, 2, 1)}, [3, 2])}, [3])
    with pytest.raises(KeyError, match="InitTracker"):
        switcher(td)
    fresh = switcher(TensorDict({}, [3]))  # no previous labels: a first draw is fine
    assert fresh.get(keys.SWITCH_LABEL).shape == (3, 2, 1)


@pytest.mark.parametrize("kwargs", [dict(num_cameras=1), dict(num_cameras=3, mode="sometimes"),
                                    dict(num_cameras=3, min_blind=3), dict(num_cameras=3, see_probability=1.5)])
def test_invalid_settings_are_rejected(kwargs):
    with pytest.raises(ValueError):
        RandomSwitcher(**kwargs)


def test_occlusion_mode_blinds_the_cameras_that_cannot_see():
    env = PoseTrackingEnv("street", num_envs=3, num_cameras=4, seed=0)
    switcher = RandomSwitcher(4, mode="occlusion")
    assert switcher.in_keys == [keys.GT_VISIBLE]
    td = env.reset()
    labels = switcher(td.clone())[keys.SWITCH_LABEL]
    assert torch.equal(labels, td[keys.GT_VISIBLE].float()) and labels.shape == (3, 4, 1)
    hidden = TensorDict({keys.GT_VISIBLE: torch.zeros(2, 4, 1, dtype=torch.bool)}, batch_size=[2])
    assert switcher(hidden)[keys.SWITCH_LABEL].sum() == 0  # every camera may be blind at once

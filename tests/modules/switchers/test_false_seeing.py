"""FalseSeeingSwitcher: ground-truth labels plus false "seeing" episodes, state carried in the TensorDict."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.envs import TransformedEnv
from torchrl.envs.utils import check_env_specs
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import FalseSeeingSwitcher, PoseController
from pamc_torchrl.modules.policy import make_phase1_policy


def _step(switcher: FalseSeeingSwitcher, visible: list[bool], state=None, init: bool = False) -> TensorDict:
    n = len(visible)
    td = TensorDict({keys.GT_VISIBLE: torch.tensor(visible).reshape(1, n, 1),
                     keys.VISION_ACTION: torch.full((1, n), 5), "is_init": torch.tensor([[init]])}, batch_size=[1])
    if state is not None:
        td.set(keys.FALSE_SEEING_STATE, state)
    return switcher(td)


def _runs(flags: torch.Tensor) -> list[int]:
    """Lengths of the runs of True along the last-but-one axis of a (..., T, N) bool tensor."""
    runs = []
    for series in flags.reshape(-1, *flags.shape[-2:]).transpose(-1, -2).reshape(-1, flags.shape[-2]):
        length = 0
        for value in series.tolist() + [False]:
            if value:
                length += 1
            elif length:
                runs.append(length)
                length = 0
    return runs


def test_a_loss_answered_late_keeps_the_label_and_stops_the_camera():
    switcher = FalseSeeingSwitcher(2, start_on_loss=1.0, start_probability=0.0, short_mean_steps=1e9,
                                   long_mean_steps=1e9, drift=0.0, seed=0)
    td = _step(switcher, [True, False], init=True)
    # camera 0 sees: honest label, VirtualTracker's action kept; camera 1 was never seen: no false episode
    assert td[keys.SWITCH_LABEL].flatten().tolist() == [1.0, 0.0]
    assert td[keys.VISION_ACTION].flatten().tolist() == [5, 5]
    td = _step(switcher, [False, False], state=td[keys.FALSE_SEEING_STATE])
    # camera 0 just lost the target: labelled seeing, and it keeps still as a lost vision controller would
    assert td[keys.SWITCH_LABEL].flatten().tolist() == [1.0, 0.0]
    assert td[keys.VISION_ACTION].flatten().tolist() == [0, 5]
    state = td[keys.FALSE_SEEING_STATE]
    for _ in range(5):  # the episode lasts (mean length 1e9 steps)
        td = _step(switcher, [False, False], state=state)
        state = td[keys.FALSE_SEEING_STATE]
        assert td[keys.SWITCH_LABEL].flatten().tolist() == [1.0, 0.0]
    td = _step(switcher, [False, False], state=state, init=True)  # a new episode clears the state
    assert td[keys.SWITCH_LABEL].flatten().tolist() == [0.0, 0.0]


def test_seeing_again_ends_a_false_episode():
    switcher = FalseSeeingSwitcher(1 + 1, start_on_loss=1.0, start_probability=0.0, short_mean_steps=1e9,
                                   long_mean_steps=1e9, seed=0)
    state = _step(switcher, [True, True], init=True)[keys.FALSE_SEEING_STATE]
    state = _step(switcher, [False, True], state=state)[keys.FALSE_SEEING_STATE]
    assert state[0, 0, 0] == 1.0  # camera 0 falsely sees
    state = _step(switcher, [True, True], state=state)[keys.FALSE_SEEING_STATE]
    assert state[0, :, 0].tolist() == [0.0, 0.0]


def test_without_errors_the_labels_are_the_ground_truth():
    env = PoseTrackingEnv("street", num_envs=4, num_cameras=4, seed=0, max_steps=30)
    switcher = FalseSeeingSwitcher(4, start_on_loss=0.0, start_probability=0.0, seed=0)
    policy = make_phase1_policy(env, PoseController(), switcher=switcher)
    rollout = TransformedEnv(env, get_env_transforms_from_module(policy)).rollout(30, policy)
    assert torch.equal(rollout[keys.SWITCH_LABEL], rollout[keys.GT_VISIBLE].float())


def test_episodes_in_a_rollout_follow_the_settings():
    env = PoseTrackingEnv("street", num_envs=16, num_cameras=4, seed=0, max_steps=300, early_termination=False)
    switcher = FalseSeeingSwitcher(4, start_on_loss=0.0, start_probability=0.05, short_mean_steps=3.0,
                                   long_fraction=0.0, drift=0.0, seed=1)
    policy = make_phase1_policy(env, PoseController(), switcher=switcher)
    tenv = TransformedEnv(env, get_env_transforms_from_module(policy))
    check_env_specs(tenv)
    rollout = tenv.rollout(300, policy)
    visible = rollout[keys.GT_VISIBLE][..., 0]
    false = (rollout[keys.SWITCH_LABEL][..., 0] > 0.5) & ~visible
    assert (rollout[keys.SWITCH_LABEL][..., 0] >= visible.float()).all()  # a seeing camera is always labelled so
    runs = _runs(false)
    assert len(runs) > 100
    # a geometric length of mean 3, cut short where the camera sees again: the mean lies in (1.5, 3.3)
    assert 1.5 < sum(runs) / len(runs) < 3.3
    # falsely seeing cameras keep still (drift=0): their executed action is 0
    assert (rollout[keys.ACTION][false] == 0).all()
    # the primer carries labels and state into "next" (the critic reads the labels at t + 1)
    assert ("next", *keys.SWITCH_LABEL) in rollout.keys(True) and ("next", *keys.FALSE_SEEING_STATE) in rollout.keys(True)


def test_the_state_survives_a_collector():
    env = PoseTrackingEnv("street", num_envs=8, num_cameras=4, seed=0, max_steps=200, early_termination=False)
    switcher = FalseSeeingSwitcher(4, start_on_loss=0.0, start_probability=0.05, short_mean_steps=1e9,
                                   long_fraction=0.0, seed=2)
    policy = make_phase1_policy(env, PoseController(), switcher=switcher)
    tenv = TransformedEnv(env, get_env_transforms_from_module(policy))
    collector = Collector(tenv, policy, frames_per_batch=8 * 10, total_frames=8 * 40)
    batches = [b.clone() for b in collector]
    collector.shutdown()
    data = torch.cat(batches, dim=1)
    false = (data[keys.SWITCH_LABEL][..., 0] > 0.5) & ~data[keys.GT_VISIBLE][..., 0]
    # endless episodes end only where the camera sees again: no run stops while the camera is hidden
    stops = false[:, :-1] & ~false[:, 1:]
    assert false.sum() > 50
    assert data[keys.GT_VISIBLE][..., 0][:, 1:][stops].all()


@pytest.mark.parametrize("kwargs", [dict(num_cameras=1), dict(num_cameras=3, start_on_loss=1.5),
                                    dict(num_cameras=3, drift=-0.1), dict(num_cameras=3, short_mean_steps=0.5)])
def test_invalid_settings_are_rejected(kwargs):
    with pytest.raises(ValueError, match=list(kwargs)[-1]):
        FalseSeeingSwitcher(**kwargs)

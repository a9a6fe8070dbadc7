"""ReacquireGate: in a world the memory has counted unseen for a few steps, a camera is seeing at a lower probability."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import GroundTruthSwitcher, HoldStill, ReacquireGate, SwitchGatedPolicy
from pamc_torchrl.modules.memory import MEMORY_FIELDS, LastSeenMemory
from prob_switchers import DrawnProbSwitcher, ProbSwitcher

UNSEEN, VALID = MEMORY_FIELDS.index("unseen_steps"), MEMORY_FIELDS.index("valid")


def _memory(unseen: list[float], valid: list[float]) -> torch.Tensor:
    memory = torch.zeros(len(unseen), len(MEMORY_FIELDS))
    memory[:, UNSEEN], memory[:, VALID] = torch.tensor(unseen), torch.tensor(valid)
    return memory


def _labels(gate: ReacquireGate, prob: list[list[float]], memory: torch.Tensor | None,
            is_init: list[bool] | None = None) -> list[list[float]]:
    td = TensorDict({keys.SWITCH_PROB: torch.tensor(prob).unsqueeze(-1)}, batch_size=[len(prob)])
    if memory is not None:
        td.set(keys.TARGET_MEMORY, memory)
    if is_init is not None:
        td.set(keys.IS_INIT, torch.tensor(is_init).view(-1, 1))
    return gate(td)[keys.SWITCH_LABEL].squeeze(-1).tolist()


def test_only_a_world_unseen_for_the_set_steps_takes_the_lower_threshold():
    gate = ReacquireGate(ProbSwitcher(), lost_threshold=0.2, after_unseen_steps=3)
    prob = [[0.3, 0.1, 0.6]] * 4
    # worlds: unseen 3 steps (lost), 2 steps (not yet), 7 steps but never seen (valid 0: nothing to reacquire),
    # unseen 9 steps (lost)
    memory = _memory([3.0, 2.0, 7.0, 9.0], [1.0, 1.0, 0.0, 1.0])
    assert _labels(gate, prob, memory) == [[1.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0]]


def test_it_never_takes_a_label_away_and_an_episode_start_or_no_memory_is_not_lost():
    gate = ReacquireGate(ProbSwitcher(), lost_threshold=0.2, after_unseen_steps=1)
    memory = _memory([5.0, 5.0], [1.0, 1.0])
    assert _labels(gate, [[0.9, 0.3], [0.9, 0.3]], memory, is_init=[False, True]) == [[1.0, 1.0], [1.0, 0.0]]
    assert _labels(gate, [[0.9, 0.3]], None) == [[1.0, 0.0]]
    assert gate.threshold == 0.5  # the switcher's own, passed through as for every gate


@pytest.mark.parametrize("kwargs, match", [(dict(lost_threshold=0.0), "lost_threshold=0.0"),
                                           (dict(lost_threshold=1.0), "lost_threshold=1.0"),
                                           (dict(lost_threshold=True), "lost_threshold=True"),
                                           (dict(after_unseen_steps=0), "after_unseen_steps=0"),
                                           (dict(after_unseen_steps=2.5), "after_unseen_steps=2.5")])
def test_invalid_settings_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ReacquireGate(ProbSwitcher(), **kwargs)


def test_a_switcher_without_a_probability_is_refused():
    with pytest.raises(ValueError, match="switch_prob"):
        ReacquireGate(GroundTruthSwitcher())


def test_in_a_rollout_it_reads_the_memory_of_the_last_step():
    """Labels equal the offline rule on the memory state the last step wrote; episodes restart at step 10."""
    steps, episode, after, low = 25, 10, 3, 0.2
    base = PoseTrackingEnv("square", num_envs=2, num_cameras=4, seed=0, max_steps=episode)
    gate = ReacquireGate(DrawnProbSwitcher(4, seed=5, power=6), lost_threshold=low, after_unseen_steps=after)
    pose_side = LastSeenMemory.from_env(base, HoldStill())
    policy = SwitchGatedPolicy(HoldStill(out_keys=[keys.VISION_ACTION]), gate, pose_side)
    env = TransformedEnv(base, get_env_transforms_from_module(policy))
    rollout = env.rollout(steps, policy, break_when_any_done=False)
    prob = rollout[keys.SWITCH_PROB][..., 0]  # (B, T, N)
    memory = rollout[keys.TARGET_MEMORY]  # (B, T, 9): the state each step wrote
    labels = rollout[keys.SWITCH_LABEL][..., 0] > 0.5
    lost = torch.zeros(2, steps, dtype=torch.bool)
    for t in range(1, steps):
        if t % episode:
            lost[:, t] = (memory[:, t - 1, VALID] > 0.5) & (memory[:, t - 1, UNSEEN] >= after)
    expected = (prob > 0.5) | (lost.unsqueeze(-1) & (prob > low))
    assert torch.equal(labels, expected)
    # the rule was exercised: lost worlds, labels added there, and chances it did not take outside them
    assert lost.any() and (labels & (prob <= 0.5)).any() and (~lost.unsqueeze(-1) & (prob > low) & ~labels).any()

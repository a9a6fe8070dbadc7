"""HysteresisGate: a camera that saw at the last step stays seeing down to its keep threshold."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import GroundTruthSwitcher, HoldStill, HysteresisGate, SwitchGatedPolicy
from prob_switchers import DrawnProbSwitcher, ProbSwitcher


def _run(gate: HysteresisGate, probs: list[list[float]], init_at: tuple[int, ...] = ()) -> list[list[float]]:
    """Feeds per-step probabilities ``probs[t][camera]`` (one world), carrying the state as a primer would."""
    last, out = None, []
    for t, p in enumerate(probs):
        td = TensorDict({keys.SWITCH_PROB: torch.tensor(p).view(1, -1, 1),
                         keys.IS_INIT: torch.tensor([[t in init_at]])}, batch_size=[1])
        if last is not None:
            td.set(keys.LAST_SEEING, last)
        td = gate(td)
        last = td.get(keys.LAST_SEEING)
        out.append(td[keys.SWITCH_LABEL].flatten().tolist())
    return out


def offline_hysteresis(prob: torch.Tensor, on: float, keep: float, starts: torch.Tensor) -> torch.Tensor:
    """``(T, N)`` probabilities -> labels: seeing above ``on``, or above ``keep`` right after a seeing step."""
    last = torch.zeros(prob.shape[1], dtype=torch.bool)
    out = torch.zeros_like(prob, dtype=torch.bool)
    for t in range(len(prob)):
        last = last & ~starts[t]
        last = torch.where(last, prob[t] > keep, prob[t] > on)
        out[t] = last
    return out


def test_a_camera_becomes_seeing_at_the_switchers_threshold_and_stays_seeing_down_to_the_keep_threshold():
    gate = HysteresisGate(ProbSwitcher(0.5), num_cameras=2, keep_threshold=0.2)
    probs = [[0.3, 0.6], [0.6, 0.3], [0.3, 0.25], [0.1, 0.3], [0.3, 0.6]]
    assert _run(gate, probs) == [[0.0, 1.0], [1.0, 1.0], [1.0, 1.0], [0.0, 1.0], [0.0, 1.0]]
    # above the switcher's threshold it takes labels away instead: seeing must stay above 0.7
    sticky = HysteresisGate(ProbSwitcher(0.5), num_cameras=1, keep_threshold=0.7)
    assert _run(sticky, [[0.6], [0.8], [0.6], [0.6]]) == [[1.0], [1.0], [0.0], [1.0]]


def test_an_episode_start_forgets_the_last_labels():
    gate = HysteresisGate(ProbSwitcher(0.5), num_cameras=1, keep_threshold=0.2)
    assert _run(gate, [[0.9], [0.3], [0.3], [0.3]], init_at=(2,)) == [[1.0], [1.0], [0.0], [0.0]]


@pytest.mark.parametrize("kwargs, match", [(dict(keep_threshold=0.0), "keep_threshold=0.0"),
                                           (dict(keep_threshold=1.0), "keep_threshold=1.0"),
                                           (dict(num_cameras=0), "num_cameras=0"),
                                           (dict(state_key="last"), "state_key")])
def test_invalid_settings_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        HysteresisGate(ProbSwitcher(), **{"num_cameras": 2, **kwargs})


def test_a_switcher_without_a_probability_is_refused():
    with pytest.raises(ValueError, match="switch_prob"):
        HysteresisGate(GroundTruthSwitcher(), num_cameras=2)


def test_in_a_rollout_the_primer_carries_the_last_labels_across_steps_and_episodes():
    steps, episode = 14, 6  # a second episode starts at step 6
    base = PoseTrackingEnv("square", num_envs=2, num_cameras=4, seed=0, max_steps=episode)
    gate = HysteresisGate(DrawnProbSwitcher(4, seed=3), num_cameras=4, keep_threshold=0.2)
    policy = SwitchGatedPolicy(HoldStill(out_keys=[keys.VISION_ACTION]), gate, HoldStill())
    env = TransformedEnv(base, get_env_transforms_from_module(policy))
    rollout = env.rollout(steps, policy, break_when_any_done=False)
    prob = rollout[keys.SWITCH_PROB][..., 0]  # (B, T, N): the switcher's own, left as it is
    starts = torch.zeros(steps, dtype=torch.bool)
    starts[[0, episode, 2 * episode]] = True
    labels = rollout[keys.SWITCH_LABEL][..., 0] > 0.5
    for b in range(2):
        assert torch.equal(labels[b], offline_hysteresis(prob[b], 0.5, 0.2, starts))
    # the gate did add labels (kept between 0.2 and 0.5), and it did not keep every one
    assert (labels & (prob <= 0.5)).any() and (~labels & (prob > 0.2)).any()

"""OnsetGate: a camera counts as seeing only from its K-th consecutive "seeing" label on."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import GroundTruthSwitcher, HoldStill, OnsetGate, RandomSwitcher, SwitchGatedPolicy


def _run(gate: OnsetGate, seeing: list[list[bool]], init_at: tuple[int, ...] = ()) -> list[list[float]]:
    """Feeds per-step ground-truth labels ``seeing[t][camera]`` (one world), carrying the run as a primer would."""
    run, out = None, []
    for t, labels in enumerate(seeing):
        td = TensorDict({keys.GT_VISIBLE: torch.tensor(labels).view(1, -1, 1),
                         keys.IS_INIT: torch.tensor([[t in init_at]])}, batch_size=[1])
        if run is not None:
            td.set(keys.SEEING_RUN, run)
        td = gate(td)
        run = td.get(keys.SEEING_RUN)
        out.append(td[keys.SWITCH_LABEL].flatten().tolist())
    return out


def offline_onset(seeing: torch.Tensor, steps: int, starts: torch.Tensor) -> torch.Tensor:
    """``(T, N)`` labels -> seeing from the ``steps``-th consecutive one on, runs cut at episode ``starts`` (T,)."""
    run = torch.zeros(seeing.shape[1])
    out = torch.zeros_like(seeing)
    for t in range(len(seeing)):
        run = torch.where(seeing[t] & ~starts[t], run + 1, torch.where(seeing[t], 1.0, 0.0))
        out[t] = run >= steps
    return out


def test_a_camera_sees_from_its_kth_consecutive_label_and_each_camera_counts_alone():
    gate = OnsetGate(GroundTruthSwitcher(), num_cameras=2, steps=2)
    seeing = [[True, True], [False, True], [True, True], [True, False], [True, True]]
    assert _run(gate, seeing) == [[0.0, 0.0], [0.0, 1.0], [0.0, 1.0], [1.0, 0.0], [1.0, 0.0]]
    three = OnsetGate(GroundTruthSwitcher(), num_cameras=1, steps=3)
    assert _run(three, [[True]] * 4) == [[0.0], [0.0], [1.0], [1.0]]


def test_an_episode_start_forgets_the_run_and_one_step_changes_nothing():
    gate = OnsetGate(GroundTruthSwitcher(), num_cameras=1, steps=2)
    assert _run(gate, [[True]] * 4, init_at=(2,)) == [[0.0], [1.0], [0.0], [1.0]]
    seeing = [[True, False], [False, True], [True, True]]
    assert _run(OnsetGate(GroundTruthSwitcher(), num_cameras=2, steps=1), seeing) == [
        [float(v) for v in row] for row in seeing]


@pytest.mark.parametrize("kwargs, match", [(dict(steps=0), "steps=0"), (dict(num_cameras=0), "num_cameras=0"),
                                           (dict(steps=1.5), "steps=1.5"), (dict(run_key="run"), "run_key")])
def test_invalid_settings_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        OnsetGate(GroundTruthSwitcher(), **{"num_cameras": 2, **kwargs})


def test_in_a_rollout_the_primer_carries_the_runs_across_steps_and_episodes():
    steps, episode = 14, 6  # a second episode starts at step 6
    base = PoseTrackingEnv("square", num_envs=2, num_cameras=4, seed=0, max_steps=episode)
    flicker = RandomSwitcher(4, mode="step", see_probability=0.6, seed=3)
    gate = OnsetGate(flicker, num_cameras=4, steps=2)
    policy = SwitchGatedPolicy(HoldStill(out_keys=[keys.VISION_ACTION]), gate, HoldStill())
    env = TransformedEnv(base, get_env_transforms_from_module(policy))
    rollout = env.rollout(steps, policy, break_when_any_done=False)
    # the same draws without the gate: RandomSwitcher's stream depends only on its seed and the calls
    plain = SwitchGatedPolicy(HoldStill(out_keys=[keys.VISION_ACTION]),
                              RandomSwitcher(4, mode="step", see_probability=0.6, seed=3), HoldStill())
    ungated = TransformedEnv(PoseTrackingEnv("square", num_envs=2, num_cameras=4, seed=0, max_steps=episode),
                             get_env_transforms_from_module(plain)).rollout(steps, plain, break_when_any_done=False)
    raw = ungated[keys.SWITCH_LABEL][..., 0] > 0.5  # (B, T, N)
    starts = torch.zeros(steps, dtype=torch.bool)
    starts[[0, episode, 2 * episode]] = True
    for b in range(2):
        expected = offline_onset(raw[b], 2, starts)
        assert torch.equal(rollout[keys.SWITCH_LABEL][b, ..., 0] > 0.5, expected)
    assert raw.any() and (~raw).any()

"""StillViewGate: a camera labelled seeing whose view is the same as one of its last few is relabelled blind."""

from __future__ import annotations

import importlib.util

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import GroundTruthSwitcher, HoldStill, RandomSwitcher, StillViewGate, SwitchGatedPolicy
from pamc_torchrl.modules.switchers import STILL_VIEW_LAGS, changed_share

_has_sapien = importlib.util.find_spec("sapien") is not None


def _step(gate: StillViewGate, views: torch.Tensor, kept: TensorDict | None = None, init: bool = False) -> TensorDict:
    """One call on (1, N, H, W, 3) views, every camera visible by the ground truth; the kept state as a primer would."""
    n = views.shape[1]
    td = TensorDict({keys.PIXELS: views, keys.GT_VISIBLE: torch.ones(1, n, 1, dtype=torch.bool),
                     keys.IS_INIT: torch.tensor([[init]])}, batch_size=[1])
    if kept is not None:
        for key in (keys.VIEW_HISTORY, keys.VIEW_HISTORY_STEPS):
            td.set(key, kept.get(key))
    return gate(td)


def _views(*values: int) -> torch.Tensor:
    """(1, N, 4, 4, 3) uint8 views (the env's layout), camera i filled with values[i]."""
    return torch.tensor(values, dtype=torch.uint8).view(1, -1, 1, 1, 1).expand(1, len(values), 4, 4, 3).clone()


def _labels(td: TensorDict) -> list[float]:
    return td[keys.SWITCH_LABEL].flatten().tolist()


def test_changed_share_counts_pixels_changed_in_any_channel_beyond_delta():
    before = torch.zeros(4, 4, 3, dtype=torch.uint8)
    view = before.clone()
    view[0, :2, 2] = 9  # two pixels, one channel, by 9
    view[3, 3, 0] = 8  # by exactly delta: unchanged
    assert changed_share(view, before, delta=8.0).item() == pytest.approx(2 / 16)
    assert changed_share(view, before, delta=9.0).item() == 0.0


def test_a_still_view_is_relabelled_a_moving_one_kept_and_the_first_frame_never_judged():
    gate = StillViewGate(GroundTruthSwitcher(), num_cameras=3, image_size=(4, 4))
    td = _step(gate, _views(0, 0, 0))
    assert _labels(td) == [1.0, 1.0, 1.0]  # nothing to compare with yet
    td = _step(gate, _views(0, 50, 0), td)
    assert _labels(td) == [0.0, 1.0, 0.0]
    depth = max(STILL_VIEW_LAGS)
    assert td[keys.VIEW_HISTORY].shape == (1, 3, depth, 4, 4, 3)
    assert td[keys.VIEW_HISTORY_STEPS].flatten().tolist() == [2] * 3


def test_a_camera_swinging_between_two_views_is_caught_by_lag_two_only():
    views = [_views(0, 0), _views(90, 90), _views(0, 120)]  # camera 0 back where it was two steps ago
    for lags, expected in (((1, 2), [0.0, 1.0]), ((1,), [1.0, 1.0])):
        gate = StillViewGate(GroundTruthSwitcher(), num_cameras=2, image_size=(4, 4), lags=lags)
        td = None
        for view in views:
            td = _step(gate, view, td)
        assert _labels(td) == expected, lags


def test_the_shipped_lags_catch_a_rig_cycle_of_four_views_that_lags_one_and_two_miss():
    # camera 0 goes round four poses (vision side two steps, pose side two back); camera 1 follows a walking person
    views = [_views(0, 10), _views(40, 20), _views(80, 30), _views(40, 40), _views(0, 50)]
    for lags, expected in ((STILL_VIEW_LAGS, [0.0, 1.0]), ((1, 2), [1.0, 1.0])):
        gate = StillViewGate(GroundTruthSwitcher(), num_cameras=2, image_size=(4, 4), lags=lags)
        td = None
        for view in views:
            td = _step(gate, view, td)
        assert _labels(td) == expected, lags


def test_an_episode_start_forgets_the_kept_views():
    gate = StillViewGate(GroundTruthSwitcher(), num_cameras=2, image_size=(4, 4))
    td = _step(gate, _views(0, 0))
    td = _step(gate, _views(0, 0), td, init=True)
    assert _labels(td) == [1.0, 1.0]
    assert _labels(_step(gate, _views(0, 0), td)) == [0.0, 0.0]


def test_max_changed_share_tolerates_a_few_changed_pixels_and_the_probability_is_kept():
    gate = StillViewGate(GroundTruthSwitcher(), num_cameras=1, image_size=(4, 4), max_changed_share=2 / 16)
    td = _step(gate, _views(0))
    view = _views(0)
    view[0, 0, 0, :2] = 200  # two of 16 pixels: still at 2/16
    assert _labels(_step(gate, view, td.clone())) == [0.0]
    view[0, 0, 1, :2] = 200  # four: moving
    assert _labels(_step(gate, view, td.clone())) == [1.0]
    assert gate.threshold == 0.5 and gate.crop_zoom is None


@pytest.mark.parametrize("kwargs, match", [
    (dict(num_cameras=0), "num_cameras"), (dict(image_size=(4,)), "image_size"),
    (dict(max_changed_share=1.0), "max_changed_share"), (dict(delta=-1.0), "delta"), (dict(lags=(0, 1)), "lags"),
])
def test_invalid_settings_are_rejected(kwargs, match):
    settings = dict(num_cameras=2, image_size=(4, 4)) | kwargs
    with pytest.raises(ValueError, match=match):
        StillViewGate(GroundTruthSwitcher(), **settings)


@pytest.mark.sapien
@pytest.mark.skipif(not _has_sapien, reason="needs sapien")
def test_in_a_rendered_rollout_still_cameras_lose_the_label_unless_the_walking_person_is_in_view():
    from pamc_torchrl.envs import SapienTrackingEnv

    steps, episode = 9, 5  # a second episode starts at step 5
    base = SapienTrackingEnv("garden", num_cameras=4, resolution=(32, 32), seed=0, max_steps=episode,
                             early_termination=False)
    # every camera held still and labelled seeing: only the gate can take a label away
    always = RandomSwitcher(4, mode="step", see_probability=1.0, seed=0)
    gate = StillViewGate(always, num_cameras=4, image_size=(32, 32))
    policy = SwitchGatedPolicy(HoldStill(out_keys=[keys.VISION_ACTION]), gate, HoldStill())
    env = TransformedEnv(base, get_env_transforms_from_module(policy))
    rollout = env.rollout(steps, policy, break_when_any_done=False)
    base.close()
    label = rollout[keys.SWITCH_LABEL][0, ..., 0]  # (T, N)
    view = rollout[keys.PIXELS][0]
    first = torch.zeros(steps, dtype=torch.bool)
    first[[0, episode]] = True
    assert label[first].eq(1).all()  # an episode's first frame is never judged
    start = torch.cumsum(first.long(), 0)  # the episode of each step
    moved = torch.ones_like(label, dtype=torch.bool)
    for t in range(steps):
        for lag in gate.lags:
            if t >= lag and start[t - lag] == start[t]:
                moved[t] &= changed_share(view[t], view[t - lag], 8.0) > 0
    assert torch.equal(label > 0.5, moved)  # the kept views crossed the steps through the primer
    visible = rollout[keys.GT_VISIBLE][0, ..., 0]
    assert label[visible & ~first[:, None]].eq(1).all()  # the walking person changes a still camera's view
    assert (label == 0).any()  # and hidden cameras held still do lose it (3 of 4 cameras here)

import pytest
import torch

from pamc_torchrl.world.reward import RewardConfig, expected_zoom, tracking_reward
from pamc_torchrl.world.rig import ACTION_NAMES, NUM_ACTIONS, RigConfig, apply_actions, validate_actions

RIG = RigConfig()


@pytest.mark.parametrize("zoom", [1.0, 2.0])
def test_each_action_moves_as_specified(zoom):
    start = torch.tensor([0.0, 0.0, zoom]).expand(NUM_ACTIONS, 3)
    out = apply_actions(start, torch.arange(NUM_ACTIONS), RIG)
    yaw, pitch = RIG.yaw_step_deg / zoom, RIG.pitch_step_deg / zoom
    expected = {
        "keep_still": (0, 0, 0), "turn_left": (0, yaw, 0), "turn_right": (0, -yaw, 0),
        "turn_up": (pitch, 0, 0), "turn_down": (-pitch, 0, 0),
        "turn_up_left": (pitch, yaw, 0), "turn_up_right": (pitch, -yaw, 0),
        "turn_down_left": (-pitch, yaw, 0), "turn_down_right": (-pitch, -yaw, 0),
        "zoom_in": (0, 0, RIG.zoom_step), "zoom_out": (0, 0, -RIG.zoom_step if zoom > 1 else 0.0),
    }
    for i, name in enumerate(ACTION_NAMES):
        dp, dy, dz = expected[name]
        assert out[i].tolist() == pytest.approx([dp, dy, zoom + dz]), name


def test_limits_hold():
    o = torch.tensor([[79.0, 179.0, 3.3], [-79.0, -179.0, 1.0]])
    up_left = apply_actions(o[:1], torch.tensor([ACTION_NAMES.index("turn_up_left")]), RIG)
    assert up_left[0, 0].item() == pytest.approx(80.0)  # pitch clamp
    assert -180 < up_left[0, 1].item() <= 180  # yaw wraps
    assert apply_actions(o[:1], torch.tensor([ACTION_NAMES.index("zoom_in")]), RIG)[0, 2].item() == pytest.approx(3.3)
    down = apply_actions(o[1:], torch.tensor([ACTION_NAMES.index("turn_down_right")]), RIG)
    assert down[0, 0].item() == pytest.approx(-80.0)
    assert down[0, 1].item() == pytest.approx(180.0 - 15.0 + 1.0)  # -179 - 15 wraps to 166
    assert apply_actions(o[1:], torch.tensor([ACTION_NAMES.index("zoom_out")]), RIG)[0, 2].item() == 1.0
    # many zooms never leave the range
    o = torch.tensor([[0.0, 0.0, 1.0]])
    for _ in range(30):
        o = apply_actions(o, torch.tensor([9]), RIG)
    assert o[0, 2].item() == pytest.approx(3.3)


def test_invalid_actions_rejected():
    with pytest.raises(ValueError, match="allowed action ids are 0..10"):
        validate_actions(torch.tensor([0, 11]))
    with pytest.raises(ValueError, match="-1"):
        validate_actions(torch.tensor([-1]))
    with pytest.raises(TypeError, match="integer"):
        validate_actions(torch.tensor([0.5]))


def test_bad_rig_config():
    with pytest.raises(ValueError, match="zoom_range"):
        RigConfig(zoom_range=(0.5, 2.0))
    with pytest.raises(ValueError, match="yaw_step_deg"):
        RigConfig(yaw_step_deg=0.0)


def test_reward_cases_and_clip():
    cfg = RewardConfig()
    err = torch.tensor([[6.0, -9.0], [6.0, -9.0], [6.0, -9.0], [0.0, 0.0], [30.0, 45.0]])
    zoom = torch.tensor([1.0, 1.0, 1.0, 2.0, 1.0])
    target_zoom = torch.tensor([2.65, 2.65, 2.65, 2.0, 3.3])
    visible = torch.tensor([True, False, False, True, True])
    in_view = torch.tensor([True, True, False, True, True])
    r = tracking_reward(err, zoom, target_zoom, visible, in_view, cfg)
    # visible: R_d = 1 - 6/30 - 9/45 = 0.6, R_z = 1 - 1.65/3.3 = 0.5 -> 1.1 clipped to 1
    assert r[0].item() == pytest.approx(1.0)
    assert r[1].item() == 0.0  # occluded
    assert r[2].item() == -1.0  # out of view
    assert r[3].item() == 1.0  # perfect, clipped from 2
    # big error: R_d = 1 - 1 - 1 = -1, R_z = 1 - 2.3/3.3 -> -0.697
    assert r[4].item() == pytest.approx(-1.0 + 1.0 - 2.3 / 3.3, abs=1e-5)
    assert (r >= -1).all() and (r <= 1).all()
    # unclipped interior value
    r = tracking_reward(torch.tensor([[15.0, 22.5]]), torch.tensor([1.0]), torch.tensor([2.65]),
                        torch.tensor([True]), torch.tensor([True]), cfg)
    assert r.item() == pytest.approx(0.0 + 0.5)


def test_expected_zoom_grows_with_distance():
    cfg = RewardConfig()
    z = expected_zoom(torch.tensor([1.0, 6.0, 12.0, 100.0]), cfg, (1.0, 3.3))
    assert z.tolist() == pytest.approx([1.0, 1.0, 2.0, 3.3])

"""Two-stage baselines: the heuristic controller (pure functions) and each OpenCV tracker on SAPIEN."""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import InitTracker, TransformedEnv

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation import tracking_metrics
from pamc_torchrl.modules.two_stage import (
    TRACKER_NAMES,
    FirstFrameBoxes,
    HeuristicControllerConfig,
    TwoStageTracker,
    heuristic_actions,
    make_cv_tracker,
    mask_box,
    projected_body_box,
)
from pamc_torchrl.world import ACTION_NAMES
from pamc_torchrl.world.rig import ACTION_DIRECTIONS

IMAGE_HW = (80, 80)
SMALL_BOX = 8.0
_has_sapien = importlib.util.find_spec("sapien") is not None


def _box_at(cx: float, cy: float, size: float = SMALL_BOX) -> list[float]:
    return [cx - size / 2, cy - size / 2, size, size]


@pytest.mark.parametrize(
    "centre, action",
    [
        ((10.0, 40.0), "turn_left"),
        ((70.0, 40.0), "turn_right"),
        ((40.0, 8.0), "turn_up"),
        ((40.0, 72.0), "turn_down"),
        ((8.0, 8.0), "turn_up_left"),
        ((72.0, 8.0), "turn_up_right"),
        ((8.0, 72.0), "turn_down_left"),
        ((72.0, 72.0), "turn_down_right"),
    ],
)
def test_heuristic_turns_toward_the_box(centre, action):
    a = heuristic_actions(np.array(_box_at(*centre)), IMAGE_HW)
    assert ACTION_NAMES[int(a)] == action


def test_heuristic_zooms_by_box_height_when_centred():
    config = HeuristicControllerConfig.from_rig()
    small = _box_at(40.0, 40.0, size=SMALL_BOX)  # 10 % of the image height
    good = [36.0, 30.0, 8.0, 20.0]  # 25 %: what the reward's zoom rule asks for
    tall = [30.0, 5.0, 20.0, 70.0]  # 87.5 %
    actions = heuristic_actions(np.array([small, good, tall]), IMAGE_HW, config)
    assert [ACTION_NAMES[i] for i in actions] == ["zoom_in", "keep_still", "zoom_out"]


def test_heuristic_dead_zone_and_missing_box():
    config = HeuristicControllerConfig(dead_zone_x=0.2, dead_zone_y=0.2, zoom_in_below=0.05, zoom_out_above=0.9)
    # Centre offsets of 0.15 and 0.25 half-widths: inside, then outside the dead zone.
    boxes = np.array([_box_at(40 + 0.15 * 40, 40.0), _box_at(40 - 0.25 * 40, 40.0), [np.nan] * 4])
    assert [ACTION_NAMES[i] for i in heuristic_actions(boxes, IMAGE_HW, config)] == [
        "keep_still", "turn_left", "keep_still"]


def test_thresholds_follow_the_rig_and_reward():
    config = HeuristicControllerConfig.from_rig()
    assert config.dead_zone_x == pytest.approx(0.5 * math.tan(math.radians(15.0)))
    assert config.dead_zone_y == pytest.approx(0.5 * math.tan(math.radians(10.0)) / math.tan(math.radians(30.0)))
    # 1.75 m at the reward's 6 m reference distance fills 25.3 % of the image height.
    wanted = 1.75 / (2 * 6.0 * math.tan(math.radians(30.0)))
    assert (config.zoom_in_below, config.zoom_out_above) == pytest.approx((0.8 * wanted, 1.3 * wanted))


def test_mask_and_projected_boxes():
    mask = np.zeros((10, 12), bool)
    mask[3:7, 5:8] = True
    assert mask_box(mask).tolist() == [5.0, 3.0, 3.0, 4.0]
    assert mask_box(np.zeros((4, 4), bool)) is None
    # A camera 1 m high looking along +x at a 1.75 m person 5 m away; a second camera looks away.
    pose = np.array([[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0, 180.0, 1.0]])
    box = projected_body_box(pose, np.array([5.0, 0.0, 0.0]), 1.75, IMAGE_HW, 45.0, 30.0)
    f_y = 40 / math.tan(math.radians(30.0))
    assert box[0, 1] == pytest.approx(40 - f_y * 0.75 / 5)  # head top
    assert box[0, 1] + box[0, 3] == pytest.approx(40 + f_y * 1.0 / 5)  # feet
    assert box[0, 0] + box[0, 2] / 2 == pytest.approx(40.0)
    assert np.isnan(box[1]).all()


def test_first_frame_boxes_prefer_the_segmentation():
    mask = np.zeros(IMAGE_HW, bool)
    mask[10:30, 50:56] = True
    boxes = FirstFrameBoxes(IMAGE_HW, 45.0, 30.0, target_height_m=1.75,
                            segmentation=lambda world, camera: mask if camera == 0 else np.zeros_like(mask))
    pose = np.array([[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]] * 2)
    out = boxes(0, pose, np.array([5.0, 0.0, 0.0]))
    assert out[0].tolist() == [50.0, 10.0, 6.0, 20.0]
    assert out[1, 1] == pytest.approx(40 - 40 / math.tan(math.radians(30.0)) * 0.15)  # the projection


def test_unknown_tracker_names_dasiamrpn():
    with pytest.raises(ValueError, match="DaSiamRPN"):
        make_cv_tracker("dasiamrpn")


def test_module_on_synthetic_frames_follows_a_moving_square():
    """A bright square drifting right: after init, every tracker keeps it and turns right."""
    H = W = 64
    frames = []
    for t in range(6):
        img = np.full((H, W, 3), 40, np.uint8)  # the env's (H, W, 3) layout
        x0 = 40 + 2 * t
        img[26:38, x0:x0 + 10] = 220
        frames.append(img)
    boxes = FirstFrameBoxes((H, W), 45.0, 30.0, segmentation=lambda w, c: frames[0][..., 0] > 128)
    for name in TRACKER_NAMES:
        module = TwoStageTracker(name, boxes)
        actions = []
        for t, img in enumerate(frames):
            td = TensorDict({keys.PIXELS: torch.from_numpy(img)[None, None].repeat(1, 2, 1, 1, 1),
                             keys.POSE: torch.tensor([[[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]] * 2]),
                             keys.GT_TARGET_POSITION: torch.tensor([[5.0, 0.0, 0.0]]),
                             keys.IS_INIT: torch.tensor([[t == 0]])}, batch_size=[1])
            actions.append(module(td)[keys.ACTION])
        assert torch.stack(actions).shape == (6, 1, 2)
        assert module.stats["initialised"] == 2
        assert module.stats["tracked"] + module.stats["lost"] == 10
        # Every action turns right (yaw sign -1): the square sits right of centre and moves right.
        yaw_signs = ACTION_DIRECTIONS[torch.stack(actions)[:, 0, 0], 1]
        assert yaw_signs.tolist() == [-1.0] * len(frames), name


@pytest.mark.sapien
@pytest.mark.skipif(not _has_sapien, reason="needs sapien")
@pytest.mark.parametrize("tracker", TRACKER_NAMES)
def test_each_tracker_runs_an_episode_on_sapien(tracker):
    steps = 8
    base = SapienTrackingEnv("garden", resolution=(64, 64), seed=0, max_steps=steps)
    env = TransformedEnv(base, InitTracker())
    policy = TwoStageTracker.from_env(base, tracker)
    rollout = env.rollout(steps, policy, break_when_any_done=False)
    metrics = tracking_metrics(rollout)
    assert rollout[keys.ACTION].shape == (1, steps, 4)
    assert rollout[keys.ACTION].dtype == torch.int64
    assert policy.stats["initialised"] + policy.stats["uninitialised"] == 4
    assert policy.stats["tracked"] + policy.stats["lost"] == (steps - 1) * policy.stats["initialised"]
    assert metrics["camera_steps"] == 4 * steps
    assert len(metrics["per_camera"]["mean_error_deg"]) == 4
    assert 0.0 <= metrics["mean_error_deg"] <= 180.0
    assert 0.0 <= metrics["success_rate"] <= 1.0
    base.close()


if _has_sapien:
    from pamc_torchrl.envs import SapienTrackingEnv  # noqa: E402

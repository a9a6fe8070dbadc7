"""Recordings (.rrd) and mosaic videos of episodes, on a short SAPIEN-rendered garden rollout.

The pose-env (no images) cases are in ``test_episode.py``.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import torch
from rerun.chunk import RrdReader
from tensordict.nn import InteractionType, set_interaction_type

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import HoldStill, RandomSwitcher, SwitchGatedPolicy, VirtualTracker
from pamc_torchrl.modules.policy import POSE_SIDE, VISION_SIDE
from pamc_torchrl.evaluation import make_tracking_env
from pamc_torchrl.world.camera import focal_lengths_px, project_points
from pamc_torchrl.viz import (
    POSE_RGB,
    SERIES,
    VISION_RGB,
    MosaicVideoWriter,
    RerunRecorder,
    TopDownConfig,
    TopDownRenderer,
    VideoConfig,
    read_video_info,
    recorded_values,
    recording_contents,
    render_mosaic,
    rollout_frames,
    step_frame,
    verify_recording,
)

STEPS = 12
NUM_CAMERAS = 4
RESOLUTION_HW = (40, 64)
"""Non-square on purpose: the frustum's two focal lengths and the tile aspect are both checked."""
FAKE_SWITCH_PROB = 0.75
MASK_CENTROID_TOLERANCE_PX = 2.0
"""The aim point is the body's middle; the silhouette's centroid sits within a pixel or two of it."""
PROJECTION_RESETS = 4
MIN_MASK_PIXELS = 3
MIN_PROJECTIONS_CHECKED = 4
VIDEO_COLOR_TOLERANCE = 40
"""mp4v is lossy: a decoded border pixel is within this of the drawn colour (per channel)."""

sapien_env = pytest.importorskip("pamc_torchrl.envs.sapien_env")
pytestmark = pytest.mark.sapien


@pytest.fixture(scope="module")
def garden():
    """A SAPIEN garden rollout driven by the phase-1 gated policy (random blind cameras, hold still)."""
    base = sapien_env.SapienTrackingEnv("garden", num_cameras=NUM_CAMERAS, resolution=RESOLUTION_HW, seed=0,
                                        max_steps=100)
    policy = SwitchGatedPolicy(VirtualTracker.from_env(base, out_keys=[keys.VISION_ACTION]),
                               RandomSwitcher(NUM_CAMERAS, seed=0), HoldStill())
    env = make_tracking_env(base, policy)
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        rollout = env.rollout(STEPS, policy)
    rollout.set(keys.SWITCH_PROB, torch.full((1, STEPS, NUM_CAMERAS, 1), FAKE_SWITCH_PROB))
    yield base, rollout
    base.close()


@pytest.fixture(scope="module")
def recording(garden, tmp_path_factory):
    base, rollout = garden
    path = tmp_path_factory.mktemp("rrd") / "garden.rrd"
    with RerunRecorder.for_env(base, path, description="test episode") as recorder:
        logged = recorder.record_rollout(rollout)
    assert logged == STEPS
    return path


def test_recording_verifies_and_carries_its_blueprint(recording):
    assert "verified without error" in verify_recording(recording)
    reader = RrdReader(str(recording))
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1


def test_recording_holds_world_cameras_and_series(recording):
    contents = recording_contents(recording)
    static = {"/world/ground": "Boxes3D:half_sizes", "/world/obstacles/boxes": "Boxes3D:rotation_axis_angles",
              "/world/obstacles/cylinders": "Cylinders3D:radii", "/world/route": "LineStrips3D:strips",
              "/world/camera_mounts": "Points3D:positions", "/description": "TextDocument:text"}
    for entity, component in static.items():
        assert contents[entity].static and component in contents[entity].components, entity
    assert contents["/world/target"].rows == STEPS
    assert contents["/world/sightlines"].rows == STEPS
    for i in range(NUM_CAMERAS):
        camera = contents[f"/world/cameras/camera_{i}"]
        assert {"Pinhole:image_from_camera", "Pinhole:color", "Transform3D:mat3x3"} <= camera.components
        assert camera.rows == 2 * STEPS  # one Transform3D and one Pinhole row per step
        assert contents[f"/world/cameras/camera_{i}/image"].rows == STEPS
        assert "EncodedImage:blob" in contents[f"/world/cameras/camera_{i}/image"].components
        assert contents[f"/world/cameras/camera_{i}/controller"].rows == STEPS
        for series in SERIES:
            assert contents[f"/plots/{series}/camera_{i}"].rows == STEPS, series


def test_recorded_values_match_the_rollout(garden, recording):
    _, rollout = garden
    frames = list(rollout_frames(rollout))
    pose = np.stack([f.pose for f in frames])
    controller = np.stack([f.controller for f in frames])
    assert {VISION_SIDE, POSE_SIDE} <= set(controller.ravel().tolist())  # the random switcher blinds 1..3 cameras
    packed = {VISION_SIDE: int.from_bytes(bytes([*VISION_RGB, 255]), "big"),
              POSE_SIDE: int.from_bytes(bytes([*POSE_RGB, 255]), "big")}
    for i in range(NUM_CAMERAS):
        entity = f"world/cameras/camera_{i}"
        intrinsics = recorded_values(recording, entity, "Pinhole:image_from_camera")
        assert [t for t, _ in intrinsics] == list(range(STEPS))
        focal = focal_lengths_px(pose[:, i, 5], RESOLUTION_HW, 45.0, 30.0)
        matrix = np.array([v[0] for _, v in intrinsics])  # column-major 3x3
        np.testing.assert_allclose(matrix[:, [0, 4]], focal, rtol=1e-5)
        np.testing.assert_allclose(matrix[:, [6, 7]], np.tile([RESOLUTION_HW[1] / 2, RESOLUTION_HW[0] / 2], (STEPS, 1)))
        colors = [v[0] for _, v in recorded_values(recording, entity, "Pinhole:color")]
        assert colors == [packed[int(c)] for c in controller[:, i]]
        translation = np.array([v[0] for _, v in recorded_values(recording, entity, "Transform3D:translation")])
        np.testing.assert_allclose(translation, pose[:, i, :3], atol=1e-5)
        error = [v[0] for _, v in recorded_values(recording, f"plots/error_deg/camera_{i}", "Scalars:scalars")]
        np.testing.assert_allclose(error, [f.abs_error_deg[i] for f in frames], rtol=1e-5)
        reward = [v[0] for _, v in recorded_values(recording, f"plots/reward/camera_{i}", "Scalars:scalars")]
        np.testing.assert_allclose(reward, rollout["next", "agents", "reward"][0, :, i, 0].numpy(), rtol=1e-5)
        prob = [v[0] for _, v in recorded_values(recording, f"plots/switch_prob/camera_{i}", "Scalars:scalars")]
        np.testing.assert_allclose(prob, [FAKE_SWITCH_PROB] * STEPS)


def test_pinhole_projection_lands_on_the_rendered_target(garden):
    """The frustum logged for a camera is the camera SAPIEN rendered: same pose, zoom, axes."""
    base, _ = garden
    checked = 0
    for _ in range(PROJECTION_RESETS):  # garden's trees hide the target from many cameras: try a few starts
        frame = step_frame(base.reset())
        aim = np.array([*frame.target_position_m[:2], float(base.world.state.layout.target_height_m[0]) / 2])
        uv, in_front = project_points(aim, frame.pose, RESOLUTION_HW, 45.0, 30.0)
        for i in range(NUM_CAMERAS):
            mask = base.scenes[0].segmentation(i)
            if not frame.visible[i] or mask.sum() < MIN_MASK_PIXELS:
                continue
            rows, cols = np.nonzero(mask)
            assert in_front[i]
            assert abs(uv[i, 0] - (cols.mean() + 0.5)) < MASK_CENTROID_TOLERANCE_PX, i
            assert abs(uv[i, 1] - (rows.mean() + 0.5)) < MASK_CENTROID_TOLERANCE_PX, i
            checked += 1
    assert checked >= MIN_PROJECTIONS_CHECKED


def test_mosaic_video_frames_size_and_borders(garden, tmp_path):
    base, rollout = garden
    config = VideoConfig(tile_height_px=120, border_px=4)
    path = tmp_path / "garden.mp4"
    with MosaicVideoWriter.for_env(base, path, title="test", config=config) as video:
        assert video.write_rollout(rollout) == STEPS
    info = read_video_info(path)
    tile_w = round(config.tile_height_px * RESOLUTION_HW[1] / RESOLUTION_HW[0])
    grid_h, grid_w = 2 * config.tile_height_px, 2 * tile_w
    map_w = TopDownRenderer(base.world.state.layout[0], base.config.rig,
                            config=TopDownConfig(height_px=grid_h)).size_hw[1]
    assert info.frames == STEPS
    assert (info.height, info.width) == video.frame_size_hw == (grid_h + config.header_px, grid_w + map_w)
    assert info.width % 2 == 0 and info.height % 2 == 0
    assert info.fps == pytest.approx(config.fps)

    first = next(rollout_frames(rollout))
    drawn = render_mosaic(first, config)
    capture = cv2.VideoCapture(str(path))
    ok, decoded = capture.read()
    capture.release()
    assert ok
    for i in range(NUM_CAMERAS):
        r, c = divmod(i, 2)
        y, x = config.header_px + r * config.tile_height_px + 1, c * tile_w + config.tile_height_px // 2
        expected_bgr = (VISION_RGB if first.controller[i] == VISION_SIDE else POSE_RGB)[::-1]
        assert tuple(drawn[y, x]) == expected_bgr
        assert np.abs(decoded[y, x].astype(int) - expected_bgr).max() <= VIDEO_COLOR_TOLERANCE

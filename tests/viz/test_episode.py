"""Recording and video on the pose env (no images), write_episode (what the recipes call), fixed-map layouts."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from recipe_loading import load_recipe
from torchrl.envs.utils import step_mdp

from pamc_torchrl.envs import PoseTrackingEnv
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.viz import (
    UNKNOWN_CONTROLLER_RGB,
    MosaicVideoWriter,
    RerunRecorder,
    VideoConfig,
    fixed_map_layout,
    read_video_info,
    recorded_values,
    recording_contents,
    verify_recording,
    write_episode,
)

STEPS = 8
NUM_CAMERAS = 3


@pytest.mark.parametrize("scenario", ["garden", "urban_city"])
def test_fixed_map_layout_is_the_envs_layout(scenario):
    env = PoseTrackingEnv(scenario, num_envs=2, num_cameras=NUM_CAMERAS, seed=3)
    env.reset()
    layout = fixed_map_layout(scenario, NUM_CAMERAS)
    for name in ("camera_position_m", "box_center_m", "cyl_radius_m", "route_xy_m"):
        np.testing.assert_array_equal(getattr(layout, name).numpy(), getattr(env.world.state.layout, name)[1].numpy())


def test_random_room_has_no_fixed_layout():
    assert fixed_map_layout("random_room", NUM_CAMERAS) is None


def test_write_episode_stops_at_the_first_done(tmp_path):
    """A world whose episode ends early is recorded up to its done, then nothing of the next episode."""
    env = PoseTrackingEnv("garden", num_envs=2, num_cameras=NUM_CAMERAS, max_steps=STEPS // 2, seed=0)
    with torch.no_grad():
        rollout = env.rollout(STEPS, VirtualTracker.from_env(env), break_when_any_done=False)
    artefacts = write_episode(rollout, world_config=env.config, layout=fixed_map_layout("garden", NUM_CAMERAS),
                              world=1, rrd_path=tmp_path / "e.rrd", mp4_path=tmp_path / "e.mp4", title="t")
    assert artefacts["recording"]["frames"] == STEPS // 2
    assert read_video_info(tmp_path / "e.mp4").frames == artefacts["video"]["frames"] == STEPS // 2
    assert recording_contents(tmp_path / "e.rrd")["/world/target"].rows == STEPS // 2
    recorded = [v[0] for _, v in recorded_values(tmp_path / "e.rrd", "plots/zoom/camera_2", "Scalars:scalars")]
    np.testing.assert_allclose(recorded, rollout["agents", "pose"][1, : STEPS // 2, 2, 5].numpy(), rtol=1e-6)
    assert write_episode(rollout, world_config=env.config) == {}


def test_step_by_step_on_the_pose_env(tmp_path):
    """No images (pose env), no controller ids (VirtualTracker alone): cameras drawn grey, no image entity."""
    env = PoseTrackingEnv("urban_city", num_envs=2, num_cameras=3, seed=1)
    policy = VirtualTracker.from_env(env)
    rrd, mp4 = tmp_path / "city.rrd", tmp_path / "city.mp4"
    recorder = RerunRecorder.for_env(env, rrd, world=1)
    video = MosaicVideoWriter.for_env(env, mp4, world=1, config=VideoConfig(tile_height_px=64, top_down=False))
    td = env.reset()
    with torch.no_grad():
        for expected_step in range(5):
            td = env.step(policy(td))
            assert recorder.record(td, world=1) == expected_step
            video.write(td, world=1)
            td = step_mdp(td)
    recorder.close()
    video.close()
    verify_recording(rrd)
    contents = recording_contents(rrd)
    assert "/world/cameras/camera_0/image" not in contents
    assert contents["/world/cameras/camera_2"].rows == 10
    assert contents["/plots/controller/camera_0"].rows == 0  # the series style only
    grey = int.from_bytes(bytes([*UNKNOWN_CONTROLLER_RGB, 255]), "big")
    assert [v[0] for _, v in recorded_values(rrd, "world/cameras/camera_1", "Pinhole:color")] == [grey] * 5
    mounts = recorded_values(rrd, "world/camera_mounts", "Points3D:positions")[0][1]
    np.testing.assert_allclose(mounts, env.world.state.layout.camera_position_m[1].numpy(), atol=1e-5)
    info = read_video_info(mp4)
    assert (info.frames, info.height, info.width) == (5, 64 * 2 + 26, 64 * 2)


def test_evaluate_recipe_records_the_first_episode(tmp_path):
    """`recipes/evaluate.py ... record=PATH.rrd video=PATH.mp4` writes world 0's episode."""
    recipe = load_recipe("evaluate")
    from pamc_torchrl.training import evaluate_config

    rrd, mp4 = tmp_path / "ep.rrd", tmp_path / "ep.mp4"
    cfg = evaluate_config({"policy": "oracle", "env": "pose", "scenario": "urban_city", "episodes": 2,
                           "max_steps": STEPS, "output_dir": str(tmp_path), "record": str(rrd), "video": str(mp4)})
    result = recipe.evaluate(cfg)
    verify_recording(rrd)
    contents = recording_contents(rrd)
    assert contents["/world/target"].rows == STEPS
    assert "Boxes3D:half_sizes" in contents["/world/obstacles/boxes"].components
    assert {int(v[0]) for _, v in recorded_values(rrd, "plots/controller/camera_0", "Scalars:scalars")} <= {0, 1}
    assert read_video_info(mp4).frames == STEPS
    assert result["artefacts"]["recording"]["frames"] == result["artefacts"]["video"]["frames"] == STEPS
    saved = json.loads((tmp_path / "metrics.json").read_text())
    assert saved["artefacts"]["video"]["path"] == str(mp4)

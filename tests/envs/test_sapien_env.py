"""SapienTrackingEnv: specs, determinism, scene randomisation, occlusion, camera control, consistency.

These tests really render (SAPIEN 3 on the Vulkan device ``make setup`` provides) at small
image sizes. The first picture in the process compiles the shaders (a few seconds).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs, step_mdp

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.envs.textures import ALL_PATTERNS, texture_image
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.world import ACTION_NAMES, Layout, Scenario, WorldConfig, get_scenario

pytest.importorskip("sapien")

from pamc_torchrl.envs import SapienTrackingEnv  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
SMALL = (32, 32)
MEDIUM = (48, 48)
A = {name: i for i, name in enumerate(ACTION_NAMES)}

# ----------------------------------------------------------------------------- a staged world

STAGE_CAMERA_RADIUS_M = 4.0
STAGE_CAMERA_HEIGHT_M = 2.0
OCCLUDER = {"on": True}
"""Whether the staged world has the box between camera 0 and the person (read at each reset)."""


def _staged_layout(num_envs: int, num_cameras: int, gen: torch.Generator, device: torch.device) -> Layout:
    """The garden's look, no obstacles but an optional box, cameras on a circle around a person
    who stands (walks a 1 mm loop) at the origin."""
    layout = get_scenario("garden").sample(num_envs, num_cameras, gen, device)
    angle = torch.arange(num_cameras, dtype=torch.float32) * 2 * math.pi / num_cameras
    cameras = torch.stack([STAGE_CAMERA_RADIUS_M * angle.cos(), STAGE_CAMERA_RADIUS_M * angle.sin(),
                           torch.full_like(angle, STAGE_CAMERA_HEIGHT_M)], dim=-1)
    layout.camera_position_m = cameras.expand(num_envs, -1, -1).clone()
    layout.box_valid[:] = False
    layout.box_center_m[:] = -1e3
    layout.box_half_size_m[:] = 0.0
    layout.cyl_valid[:] = False
    layout.cyl_z_range_m[:] = -1e3
    layout.cyl_radius_m[:] = 0.0
    if OCCLUDER["on"]:  # halfway between camera 0 (on +x) and the person, taller than the camera
        layout.box_valid[:, 0] = True
        layout.box_center_m[:, 0] = torch.tensor([STAGE_CAMERA_RADIUS_M / 2, 0.0, 1.25])
        layout.box_half_size_m[:, 0] = torch.tensor([0.2, 0.8, 1.25])
        layout.box_yaw_rad[:, 0] = 0.0
    layout.route_xy_m = torch.tensor([[0.0, 0.0], [0.001, 0.0]]).expand(num_envs, -1, -1).clone()
    return layout


STAGE = Scenario("test_stage", False, _staged_layout, "one person at the origin, cameras around it")
NO_NOISE = WorldConfig(init_pitch_noise_deg=0.0, init_yaw_noise_deg=0.0)
"""Cameras start aimed exactly at the person's centre."""


def _staged_env(occluder: bool) -> SapienTrackingEnv:
    OCCLUDER["on"] = occluder
    return SapienTrackingEnv(STAGE, num_cameras=4, resolution=MEDIUM, seed=0, config=NO_NOISE)


def _step(env: SapienTrackingEnv, td, actions: list[int]):
    td.set(keys.ACTION, torch.tensor([actions]))
    return step_mdp(env.step(td))


def _mask_centroid(env, camera: int) -> tuple[float, float]:
    rows, cols = np.nonzero(env.scenes[0].segmentation(camera))
    assert rows.size > 0, f"camera {camera} sees no target pixel"
    return float(rows.mean()), float(cols.mean())


# ----------------------------------------------------------------------------- textures (no rendering)


def test_textures_deterministic_distinct_and_tileable():
    images = {p: texture_image(p, (0.7, 0.4, 0.2), np.random.default_rng(3), 32) for p in ALL_PATTERNS}
    for p, img in images.items():
        assert img.shape == (32, 32, 4) and img.dtype == np.uint8 and (img[..., 3] == 255).all()
        assert np.array_equal(img, texture_image(p, (0.7, 0.4, 0.2), np.random.default_rng(3), 32))
    assert len(np.unique(images["plain"][..., :3].reshape(-1, 3), axis=0)) == 1
    assert all(images[p].std() > 3 for p in ALL_PATTERNS if p != "plain")
    noise = images["noise"][..., :3].astype(float)
    # the last column continues into the first about as smoothly as neighbouring columns do
    seam = np.abs(noise[:, -1] - noise[:, 0]).mean()
    inner = np.abs(np.diff(noise, axis=1)).mean()
    assert seam < 3 * inner
    with pytest.raises(ValueError, match="valid patterns"):
        texture_image("marble", (1, 1, 1), np.random.default_rng(0))


# ----------------------------------------------------------------------------- env contract


@pytest.mark.sapien
@pytest.mark.parametrize("scenario", ["random_room", "garden", "urban_city"])
def test_check_env_specs(scenario):
    env = SapienTrackingEnv(scenario, num_cameras=4, resolution=SMALL, seed=0)
    check_env_specs(env)
    td = env.rollout(3)
    assert td["next", keys.PIXELS].shape == (1, 3, 4, *SMALL, 3)  # TorchRL's (..., H, W, 3)
    assert td["next", keys.PIXELS].dtype == torch.uint8
    pose_env = PoseTrackingEnv(scenario, num_envs=1, num_cameras=4, seed=0)
    assert set(env.observation_spec.keys(True, True)) == set(pose_env.observation_spec.keys(True, True)) | {
        keys.PIXELS}
    assert env.action_spec == pose_env.action_spec and env.reward_spec == pose_env.reward_spec
    assert env.done_spec == pose_env.done_spec


@pytest.mark.sapien
def test_torchrl_image_transforms_apply_to_the_pixels_unchanged():
    """("agents", "pixels") is TorchRL's uint8 (..., H, W, 3): ToTensorImage makes (..., 3, H, W) floats in [0, 1]
    (the same pictures, channels moved and scaled), and Resize works on that, specs and data alike."""
    from torchrl.envs import Compose, Resize, ToTensorImage, TransformedEnv

    pytest.importorskip("torchvision")  # TorchRL's Resize needs it (the `transforms` extra)
    base = SapienTrackingEnv("garden", num_cameras=2, resolution=(24, 40), seed=0)  # H != W: a transposed layout fails
    env = TransformedEnv(base, ToTensorImage(in_keys=[keys.PIXELS]))
    check_env_specs(env)
    spec = env.full_observation_spec[keys.PIXELS]
    assert spec.shape == (1, 2, 3, 24, 40) and spec.dtype == torch.float32
    env.set_seed(0)
    td = env.rollout(3, VirtualTracker.from_env(base), break_when_any_done=False)
    view = td["next", keys.PIXELS]
    assert view.shape == (1, 3, 2, 3, 24, 40) and view.dtype == torch.float32
    assert 0.0 <= view.min() < view.max() <= 1.0
    raw = SapienTrackingEnv("garden", num_cameras=2, resolution=(24, 40), seed=0)
    raw.set_seed(0)
    frames = raw.rollout(3, VirtualTracker.from_env(raw), break_when_any_done=False)["next", keys.PIXELS]
    assert frames.shape == (1, 3, 2, 24, 40, 3)
    torch.testing.assert_close(view, frames.permute(0, 1, 2, 5, 3, 4).float() / 255, rtol=0, atol=1e-6)
    raw.close()

    resized = TransformedEnv(base, Compose(ToTensorImage(in_keys=[keys.PIXELS]), Resize(16, 16, in_keys=[keys.PIXELS])))
    check_env_specs(resized)
    small = resized.rollout(2)["next", keys.PIXELS]
    assert small.shape == (1, 2, 2, 3, 16, 16) and resized.full_observation_spec[keys.PIXELS].shape == (1, 2, 3, 16, 16)
    assert 0.0 <= small.min() and small.max() <= 1.0
    base.close()


@pytest.mark.sapien
def test_two_worlds_and_partial_reset():
    env = SapienTrackingEnv("random_room", num_envs=2, num_cameras=3, resolution=SMALL, seed=0)
    check_env_specs(env)
    td = env.reset()
    td.set(keys.ACTION, torch.zeros(2, 3, dtype=torch.long))
    td = step_mdp(env.step(td))
    before = td[keys.PIXELS].clone()
    td.set("_reset", torch.tensor([[True], [False]]))
    out = env.reset(td)
    assert out[keys.PIXELS].shape == (2, 3, *SMALL, 3)
    assert torch.equal(out[keys.PIXELS][1], before[1])  # the world that was not reset keeps its frame
    assert not torch.equal(out[keys.PIXELS][0], before[0])  # a new room
    # the same through the group's mask, which TorchRL merges row by row (the env returns every row)
    td = step_mdp(env.step(out.set(keys.ACTION, torch.zeros(2, 3, dtype=torch.long))))
    before = td[keys.PIXELS].clone()
    mask = torch.zeros(2, 3, 1, dtype=torch.bool)
    mask[1] = True
    out = env.reset(td.exclude("_reset").set((keys.GROUP, "_reset"), mask))
    assert torch.equal(out[keys.PIXELS][0], before[0]) and not torch.equal(out[keys.PIXELS][1], before[1])


@pytest.mark.sapien
def test_same_seed_same_pixels_rewards_poses():
    def run(seed):
        env = SapienTrackingEnv("random_room", num_cameras=4, resolution=SMALL, seed=seed)
        return env.rollout(8, VirtualTracker.from_env(env), break_when_any_done=False)

    a, b, c = run(3), run(3), run(4)
    for key in (keys.PIXELS, keys.POSE):
        assert torch.equal(a["next", key], b["next", key])
    assert torch.equal(a["next", keys.REWARD], b["next", keys.REWARD])
    assert not torch.equal(a["next", keys.PIXELS], c["next", keys.PIXELS])


@pytest.mark.sapien
def test_minimal_fast_shader_gives_the_same_pixels():
    def run(shader):
        env = SapienTrackingEnv("garden", num_cameras=4, resolution=SMALL, seed=1, shader=shader)
        return env.rollout(4, VirtualTracker.from_env(env))["next", keys.PIXELS]

    assert torch.equal(run("minimal"), run("minimal_fast"))


# ----------------------------------------------------------------------------- scene randomisation


def _appearance(env) -> dict[str, np.ndarray]:
    scene = env.scenes[0]
    layout = env.world.state.layout[0]
    return {
        "ground_texture": scene.ground.texture.download(),
        "wall_texture": scene.walls.texture.download(),
        "obstacle_texture": scene.obstacles[0].texture.download(),
        "light": np.asarray(scene.light.color),
        "ambient": np.asarray(scene.scene.ambient_light),
        "light_direction": layout.light_direction.numpy().copy(),
        "boxes": layout.box_center_m.numpy().copy(),
        "cameras": layout.camera_position_m.numpy().copy(),
    }


@pytest.mark.sapien
def test_random_room_redraws_textures_light_layout_each_reset():
    env = SapienTrackingEnv("random_room", num_cameras=4, resolution=SMALL, seed=5)
    env.reset()
    first = _appearance(env)
    env.reset()
    second = _appearance(env)
    for name in first:
        assert not np.array_equal(first[name], second[name]), name


@pytest.mark.sapien
@pytest.mark.parametrize("scenario", ["garden", "urban_city"])
def test_test_maps_never_change(scenario):
    env = SapienTrackingEnv(scenario, num_cameras=4, resolution=SMALL, seed=5)
    env.reset()
    first = _appearance(env)
    env.rollout(3)
    env.reset()
    second = _appearance(env)
    for name in first:
        assert np.array_equal(first[name], second[name]), name


# ----------------------------------------------------------------------------- sensing


@pytest.mark.sapien
def test_occluder_hides_the_target_and_removing_it_shows_it():
    env = _staged_env(occluder=True)
    td = env.reset()
    visible = td[keys.GT_VISIBLE][0, :, 0].tolist()
    assert visible == [False, True, True, True]
    assert td[keys.GT_IN_VIEW][0, :, 0].all()  # in view, hidden: the reward's "occluded" case
    assert float(td[keys.GT_VISIBLE_FRACTION][0, 0, 0]) == 0.0
    td = _step(env, td, [0, 0, 0, 0])
    assert float(td[keys.REWARD][0, 0, 0]) == env.config.reward.occluded_reward
    OCCLUDER["on"] = False  # the next episode's layout has no box: the scene drops it
    td = env.reset()
    assert td[keys.GT_VISIBLE][0, :, 0].all()
    assert float(td[keys.GT_VISIBLE_FRACTION][0, 0, 0]) > 10 * env.config.min_visible_fraction
    # the analytic world agrees on both
    OCCLUDER["on"] = True
    pose = PoseTrackingEnv(STAGE, num_envs=1, num_cameras=4, seed=0, config=NO_NOISE).reset()
    assert pose[keys.GT_VISIBLE][0, :, 0].tolist() == [False, True, True, True]


@pytest.mark.sapien
def test_camera_aims_turns_and_tilts_like_the_world():
    env = _staged_env(occluder=False)
    td = env.reset()
    h, w = env.resolution
    row, col = _mask_centroid(env, 1)
    assert abs(col - (w - 1) / 2) < 1.5 and abs(row - (h - 1) / 2) < 3.0  # aimed at the person's centre
    before = td[keys.PIXELS][0].float()
    td = _step(env, td, [0, A["turn_left"], A["turn_up"], 0])
    after = td[keys.PIXELS][0].float()
    change = (after - before).abs().mean(dim=(1, 2, 3))
    assert change[1] > 10 * change[0] and change[2] > 10 * change[0]  # turned cameras see a new picture
    # turning left (yaw +15 deg) moves the person right in the image, by f * tan(15 deg)
    _, col_left = _mask_centroid(env, 1)
    assert col_left - col == pytest.approx(w / 2 * math.tan(math.radians(15)) / math.tan(math.radians(45)), abs=1.5)
    # tilting up moves it down
    row_up, _ = _mask_centroid(env, 2)
    assert row_up > (h - 1) / 2 + 0.25 * h / 2 * math.tan(math.radians(10)) / math.tan(math.radians(30))


@pytest.mark.sapien
def test_zoom_narrows_the_field_of_view():
    env = _staged_env(occluder=False)
    td = env.reset()
    area_1 = td[keys.GT_VISIBLE_FRACTION][0, :, 0].clone()
    for _ in range(4):  # zoom 1 -> 2
        td = _step(env, td, [A["zoom_in"]] * 4)
    assert td[keys.POSE][0, :, 5].tolist() == [2.0] * 4
    ratio = td[keys.GT_VISIBLE_FRACTION][0, :, 0] / area_1
    assert ratio.min() > 3.2 and ratio.max() < 4.8  # image scale x2: area x4


# ----------------------------------------------------------------------------- consistency with the pose env


@pytest.mark.sapien
@pytest.mark.parametrize("scenario", ["random_room", "garden", "urban_city"])
def test_same_world_as_pose_env(scenario):
    sys.path.insert(0, str(REPO / "recipes"))
    from sapien_consistency import visibility_agreement

    # A short version of recipes/sapien_consistency.py (20 episodes of 500 steps per map: 95.3-97.8 %).
    r = visibility_agreement(scenario, episodes=1, steps=100, resolution=(80, 80), seed=5)
    assert r["identical_poses"] and r["identical_targets"]
    assert r["camera_steps"] == 101 * 4
    # measured for this seed: garden / urban_city 0.95-0.97; random_room 0.89 (the person stays half hidden
    # behind a box near the 0.1 % threshold for most of the episode, which three sample points resolve poorly)
    assert r["agreement"] >= (0.87 if scenario == "random_room" else 0.93), r
    assert 0.8 < r["area_ratio"] < 1.25  # the analytic silhouette (height x 0.45 m x 0.67 fill) has the person's size


# ----------------------------------------------------------------------------- no Vulkan device


def test_missing_vulkan_device_gives_one_clear_error():
    code = ("from pamc_torchrl.envs.sapien_scene import TrackingScene\n"
            "TrackingScene(2, (16, 16), 45.0, 30.0)\n")
    env = dict(os.environ, VK_ICD_FILENAMES="/nonexistent/icd.json")
    env.pop("VK_DRIVER_FILES", None)
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("pamc_torchrl.envs.vulkan.VulkanDeviceError: SAPIEN could not find a Vulkan")
    assert "`make setup`" in last and "/nonexistent/icd.json" in last


# ----------------------------------------------------------------------------- the crop (crop_zoom)


def test_crop_is_the_view_of_a_camera_zoomed_crop_zoom_times():
    """The crop at zoom 1 is what the same camera renders at zoom 2 (same pose, focal length x2)."""
    OCCLUDER["on"] = False
    crop_env = SapienTrackingEnv(STAGE, num_cameras=4, resolution=MEDIUM, seed=0, config=NO_NOISE, crop_zoom=2.0)
    zoom_env = _staged_env(occluder=False)
    a, b = crop_env.reset(), zoom_env.reset()
    assert keys.CROP not in b.keys(True)
    for _ in range(4):  # zoom 1 -> 2 in zoom_env; the crop env keeps still for the same time
        a, b = _step(crop_env, a, [A["keep_still"]] * 4), _step(zoom_env, b, [A["zoom_in"]] * 4)
    assert a[keys.POSE][0, :, 5].tolist() == [1.0] * 4 and b[keys.POSE][0, :, 5].tolist() == [2.0] * 4
    crop, zoomed, whole = (t.float() for t in (a[keys.CROP], b[keys.PIXELS], a[keys.PIXELS]))
    assert crop.shape == whole.shape == (1, 4, *MEDIUM, 3)
    assert (crop - zoomed).abs().mean() < 1.0  # the same picture, up to rasterisation
    assert (crop - whole).abs().mean() > 5.0  # and not the whole view
    # the pixels and the visibility of the main cameras are those of an env without the crop
    plain = _staged_env(occluder=False)
    p = plain.reset()
    for _ in range(4):
        p = _step(plain, p, [A["keep_still"]] * 4)
    assert torch.equal(p[keys.PIXELS], a[keys.PIXELS])
    assert torch.equal(p[keys.GT_VISIBLE_FRACTION], a[keys.GT_VISIBLE_FRACTION])
    check_env_specs(crop_env)
    for env in (crop_env, zoom_env, plain):
        env.close()


@pytest.mark.parametrize("crop_zoom", [0.5, float("inf"), "2"])
def test_invalid_crop_zoom_is_rejected(crop_zoom):
    with pytest.raises(ValueError, match="crop_zoom"):
        SapienTrackingEnv("garden", resolution=SMALL, crop_zoom=crop_zoom)


# ----------------------------------------------------------------------------- the person's mask (target_mask)


def test_target_mask_is_the_persons_pixels_behind_the_visible_fraction():
    OCCLUDER["on"] = True
    env = SapienTrackingEnv(STAGE, num_cameras=4, resolution=MEDIUM, seed=0, config=NO_NOISE, target_mask=True)
    td = env.reset()
    mask = td[keys.GT_MASK]
    assert mask.shape == (1, 4, *MEDIUM) and mask.dtype == torch.bool
    torch.testing.assert_close(mask.float().mean((-1, -2)), td[keys.GT_VISIBLE_FRACTION][..., 0])
    assert not mask[0, 0].any() and mask[0, 1:].flatten(1).any(-1).all()  # camera 0 is behind the box
    # the person stands at the centre of the aimed cameras' views
    rows, cols = torch.nonzero(mask[0, 1], as_tuple=True)
    assert abs(float(cols.float().mean()) - MEDIUM[1] / 2) < 6
    # nothing else changes: the pixels and the labels are those of an env without the mask
    plain = _staged_env(occluder=True)
    p = plain.reset()
    assert keys.GT_MASK not in p.keys(True)
    assert torch.equal(p[keys.PIXELS], td[keys.PIXELS]) and torch.equal(p[keys.GT_VISIBLE], td[keys.GT_VISIBLE])
    check_env_specs(env)
    for e in (env, plain):
        e.close()


# ----------------------------------------------------------------------------- closing


def test_a_closed_env_refuses_reset_and_step_with_a_clear_error():
    """After close() (issue 41) a rollout used to fail with an IndexError on the emptied scenes."""
    env = SapienTrackingEnv("garden", num_cameras=2, resolution=(16, 16), seed=0)
    assert not env.is_closed
    td = env.rollout(2)
    assert td.shape == (1, 2)
    env.close()
    assert env.is_closed
    with pytest.raises(RuntimeError, match=r"SapienTrackingEnv.reset was called after close\(\).*create a new"):
        env.rollout(2)
    with pytest.raises(RuntimeError, match=r"SapienTrackingEnv.reset was called after close\(\)"):
        env.reset()
    with pytest.raises(RuntimeError, match=r"SapienTrackingEnv.step was called after close\(\)"):
        env.step(td[:, -1]["next"].update(env.full_action_spec.rand()))
    env.close()  # closing twice is harmless
    assert env.is_closed

"""MotionCue: a camera that stood still while its view changed is cued, toward the changed pixels; LastSeenMemory
turns the cue into its estimate where no camera is called seeing."""

from __future__ import annotations

import importlib.util

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torchrl.envs import TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import HoldStill, LastSeenMemory, RandomSwitcher, SwitchGatedPolicy
from pamc_torchrl.modules.baselines import TYPICAL_AIM_HEIGHT_M, aim_actions
from pamc_torchrl.modules.motion_cue import MotionCue
from pamc_torchrl.world.camera import pixel_directions, project_points
from pamc_torchrl.world.geometry import direction_angles_deg
from pamc_torchrl.world.reward import RewardConfig
from pamc_torchrl.world.rig import RigConfig

_has_sapien = importlib.util.find_spec("sapien") is not None


def _pose_at(position: tuple[float, float, float], target: tuple[float, float, float], zoom: float = 1.0):
    position, target = torch.tensor(position, dtype=torch.float32), torch.tensor(target, dtype=torch.float32)
    pitch, yaw = direction_angles_deg(position, target)
    return torch.cat([position, torch.stack([pitch, yaw]), torch.tensor([zoom])])


def _call(module, views, poses, kept=None, init=False, labels=None):
    td = TensorDict({keys.PIXELS: views, keys.POSE: poses, keys.IS_INIT: torch.tensor([[init]])}, batch_size=[1])
    if labels is not None:
        td.set(keys.SWITCH_LABEL, torch.tensor(labels, dtype=torch.float32).view(1, -1, 1))
    if kept is not None:
        td.update(kept)
    return module(td)


def _kept(td, *extra):
    return td.select(keys.MOTION_VIEW, keys.MOTION_POSE, *extra)


def test_only_a_still_camera_with_enough_changed_pixels_is_cued():
    cue = MotionCue(num_cameras=3, image_size=(8, 8), min_pixels=3)
    poses = torch.stack([_pose_at((0, 0, 3), (10, 0, 1))] * 3)[None]
    views = torch.zeros(1, 3, 8, 8, 3, dtype=torch.uint8)
    first = _call(cue, views, poses, init=True)
    assert first[keys.MOTION_CUE].flatten().tolist() == [0.0, 0.0, 0.0]  # an episode's first view has no past
    moved = views.clone()
    moved[0, :, 2:5, 6] = 100  # three pixels changed in every camera
    turned = poses.clone()
    turned[0, 1, 4] += 5.0  # camera 1 turned
    out = _call(cue, moved, turned, kept=_kept(first))
    assert out[keys.MOTION_CUE].flatten().tolist() == [1.0, 0.0, 1.0]
    assert out[keys.MOTION_DIRECTION][0, 1].abs().sum() == 0  # no cue, no direction
    rig = RigConfig()
    expected = pixel_directions(poses[:, 0], torch.tensor([[3.5]]), torch.tensor([[6.5]]), (8, 8), rig.fov_h_deg,
                                rig.fov_v_deg)
    assert torch.allclose(out[keys.MOTION_DIRECTION][0, 0], expected[0, 0], atol=1e-6)
    few = views.clone()
    few[0, :, 0, 0:2] = 100  # two pixels: under min_pixels
    assert _call(cue, few, poses, kept=_kept(first))[keys.MOTION_CUE].sum() == 0
    faint = views + 8  # every pixel moved by delta: not a change
    assert _call(cue, faint, poses, kept=_kept(first))[keys.MOTION_CUE].sum() == 0
    lit = views + 50  # every pixel changed: the whole view, not a person
    assert _call(cue, lit, poses, kept=_kept(first))[keys.MOTION_CUE].sum() == 0
    assert _call(cue, moved, poses, kept=_kept(first), init=True)[keys.MOTION_CUE].sum() == 0  # a new episode


def test_pixel_directions_span_the_field_of_view():
    rig = RigConfig()
    pose = _pose_at((0, 0, 0), (1, 0, 0), zoom=2.0)[None, None]  # looking along +x, level
    fov = (rig.fov_h_deg, rig.fov_v_deg)
    centre = pixel_directions(pose, torch.tensor([[40.0]]), torch.tensor([[40.0]]), (80, 80), *fov)
    assert torch.allclose(centre, torch.tensor([1.0, 0.0, 0.0]), atol=1e-6)
    right_top = pixel_directions(pose, torch.tensor([[0.0]]), torch.tensor([[80.0]]), (80, 80), *fov)[0, 0]
    pitch, yaw = direction_angles_deg(torch.zeros(3), right_top)
    # the image's right edge is the camera's right (-y), its top is up; zoom 2 halves the tangents
    assert yaw.item() == pytest.approx(-torch.rad2deg(torch.atan(torch.tensor(0.5))).item(), abs=1e-3)
    assert pitch.item() > 0
    # the inverse of project_points: a point along the direction through (row 20, col 70) projects back there
    tilted = _pose_at((1.0, 2.0, 3.0), (9.0, -1.0, 0.5), zoom=1.7)[None]
    ray = pixel_directions(tilted, torch.tensor([20.0]), torch.tensor([70.0]), (80, 80), *fov)
    uv, in_front = project_points((tilted[0, :3] + 5.0 * ray[0]).numpy(), tilted.numpy(), (80, 80), *fov)
    assert in_front[0] and uv[0] == pytest.approx([70.0, 20.0], abs=1e-4)  # float32


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(num_cameras=0), "num_cameras=0 must be an integer >= 1"),
    (dict(image_size=(8,)), r"image_size=\(8,\) must be \(height, width\)"),
    (dict(min_pixels=0), "min_pixels=0 must be an integer >= 1"),
    (dict(min_pixels=True), "min_pixels=True must be an integer >= 1"),
    (dict(delta=300), r"delta=300 must be in \[0, 255\)"),
    (dict(max_share=0), r"max_share=0 must be in \(0, 1\]"),
])
def test_invalid_settings_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MotionCue(**(dict(num_cameras=2, image_size=(8, 8)) | kwargs))


def _memory(n: int) -> LastSeenMemory:
    return LastSeenMemory(HoldStill(), RigConfig(), RewardConfig(), search=True,
                          motion_cue=MotionCue(num_cameras=n, image_size=(8, 8)))


def test_the_memory_aims_every_camera_along_a_cued_ray_where_nobody_is_called_seeing():
    person = (6.0, 4.0, TYPICAL_AIM_HEIGHT_M)
    poses = torch.stack([_pose_at((0, 0, 3), (5, 0, 1)), _pose_at((10, 0, 3), (5, 0, 1))])[None]
    views = torch.zeros(1, 2, 8, 8, 3, dtype=torch.uint8)
    memory = _memory(2)
    first = _call(memory, views, poses, init=True, labels=[0, 0])
    moved = views.clone()
    moved[0, 0, 3:5, 3:5] = 90  # camera 0 sees something move at the middle of its view ...
    poses_cued = poses.clone()
    poses_cued[0, 0] = _pose_at((0, 0, 3), person)  # ... which is where the person stands
    first.set(keys.MOTION_POSE, poses_cued)  # the camera was already there at the last step: it stood still
    out = _call(memory, moved, poses_cued, kept=_kept(first, keys.TARGET_MEMORY), labels=[0, 0])
    assert out[keys.MOTION_CUE].flatten().tolist() == [1.0, 0.0]
    state = out[keys.TARGET_MEMORY][0]
    # the ray through the middle of camera 0's view meets the aim-height plane at the person (its centre pixel is
    # half a pixel off the axis: a few centimetres at this distance)
    assert torch.allclose(state[:3], torch.tensor(person), atol=0.2)
    assert state[3:6].abs().sum() == 0 and state[6] == memory.min_unseen_steps and state[7] == 1 and state[8] == 0
    expected = aim_actions(poses_cued, state[None, :3], memory.rig, memory.reward)
    assert torch.equal(out[keys.POSE_ACTION], expected)  # every camera turns toward it, zoomed as the reward asks
    seeing = _call(memory, moved, poses_cued, kept=_kept(first, keys.TARGET_MEMORY), labels=[0, 1])
    assert seeing[keys.TARGET_MEMORY][0, 6] == 0  # a camera called seeing: the cue is not used
    assert not torch.allclose(seeing[keys.TARGET_MEMORY][0, :3], torch.tensor(person), atol=0.5)


@pytest.mark.sapien
@pytest.mark.skipif(not _has_sapien, reason="needs sapien")
def test_in_a_rendered_rollout_still_cameras_are_cued_by_the_walking_person_only():
    """Cameras held still in a rendered world: a cue means the person is or was just visible, a visible walking
    person cues, and the cued direction points at the person."""
    from pamc_torchrl.envs import SapienTrackingEnv

    size = (48, 48)
    base = SapienTrackingEnv("garden", num_cameras=4, resolution=size, seed=0, max_steps=12, early_termination=False,
                             target_mask=True)
    cue = MotionCue(num_cameras=4, image_size=size, rig=base.config.rig)
    never = RandomSwitcher(4, mode="step", see_probability=0.0, seed=0)
    policy = SwitchGatedPolicy(HoldStill(out_keys=[keys.VISION_ACTION]), never, TensorDictSequential(cue, HoldStill()))
    env = TransformedEnv(base, get_env_transforms_from_module(policy))
    rollout = env.rollout(12, policy, break_when_any_done=False)
    base.close()
    cued = rollout[keys.MOTION_CUE][0, ..., 0] > 0.5  # (T, N)
    shown = rollout[keys.GT_MASK][0].sum((-2, -1))  # the person's visible pixels
    assert not cued[0].any()  # the first step has no past view
    either = shown.clone()
    either[1:] += shown[:-1]  # the person's pixels now or at the last step (a person stepping out of view)
    assert cued.any() and (either[cued] > 0).all()  # nothing but the person moves
    assert cued[1:][shown[1:] >= 6].all()  # a person of six or more pixels walking is seen moving
    target = rollout[keys.GT_TARGET_POSITION][0][:, None, :]
    position = rollout[keys.POSE][0][..., :3]
    toward = (target - position) / (target - position).norm(dim=-1, keepdim=True)
    off_deg = torch.rad2deg(torch.acos((rollout[keys.MOTION_DIRECTION][0] * toward).sum(-1).clamp(-1, 1)))
    assert off_deg[cued].max() < 10.0

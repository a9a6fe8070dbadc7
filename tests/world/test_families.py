"""Procedural map families: valid layouts from a seed, the training mix, both envs run them."""

from __future__ import annotations

import importlib.util

import pytest
import torch

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.world import OBSTACLE_KINDS, get_scenario
from pamc_torchrl.world.families import (
    CLOSE_RANGE_TRAINING_FAMILIES,
    FAMILIES,
    HELD_OUT_FAMILIES,
    TRAINING_FAMILIES,
    sample_family,
)
from pamc_torchrl.world.scenarios import footprint_clear

CPU = torch.device("cpu")


def sample(name: str, num_envs: int = 32, num_cameras: int = 4, seed: int = 0):
    return get_scenario(name).sample(num_envs, num_cameras, torch.Generator().manual_seed(seed), CPU)


@pytest.mark.parametrize("name", sorted(FAMILIES))
@pytest.mark.parametrize("num_cameras", [3, 6])
def test_a_family_draws_valid_worlds(name, num_cameras):
    spec = FAMILIES[name]
    layout = sample(name, num_cameras=num_cameras)
    assert get_scenario(name).training
    assert layout.camera_position_m.shape == (32, num_cameras, 3)
    z = layout.camera_position_m[..., 2]
    assert (z >= spec.camera_height_m[0] - 1e-6).all() and (z <= spec.camera_height_m[1] + 1e-6).all()
    walled = layout.wall_height_m > 0
    assert (z[walled] <= layout.wall_height_m[walled, None].expand_as(z[walled]) - 0.5 + 1e-6).all()
    # obstacles of a group that is not at the edge keep their whole footprint inside the bounds
    inside_groups = [g for g in spec.boxes if not g.at_edge]
    kinds = [OBSTACLE_KINDS.index(g.kind) for g in inside_groups]
    for k in kinds:
        sel = (layout.box_kind == k) & layout.box_valid
        center, half, yaw = layout.box_center_m[sel], layout.box_half_size_m[sel], layout.box_yaw_rad[sel]
        bounds = layout.bounds_xy_m[:, None].expand(*layout.box_kind.shape, 4)[sel]
        ex = yaw.cos().abs() * half[:, 0] + yaw.sin().abs() * half[:, 1]
        fits = (bounds[:, 1] - bounds[:, 0]) / 2 - spec.clearance_m >= ex
        assert ((center[:, 0] - ex >= bounds[:, 0] + spec.clearance_m - 1e-4) | ~fits).all()
    # unused slots are far below the ground, and the counts stay within the groups' ranges
    assert (layout.box_center_m[~layout.box_valid][:, 2] < -100).all()
    assert layout.box_valid.sum(-1).max() <= spec.max_boxes
    assert layout.cyl_valid.sum(-1).max() <= spec.max_cylinders
    # the same seed gives the same worlds, another seed others
    torch.testing.assert_close(sample(name, num_cameras=num_cameras).box_center_m, layout.box_center_m)
    assert not torch.equal(sample(name, num_cameras=num_cameras, seed=1).box_center_m, layout.box_center_m)


@pytest.mark.parametrize("mix", ["families", "families_room"])
def test_the_training_mix_never_draws_the_held_out_archetype(mix):
    layout = sample(mix, num_envs=256)
    held_out_kinds = {OBSTACLE_KINDS.index(g.kind) for name in HELD_OUT_FAMILIES
                      for g in (*FAMILIES[name].boxes, *FAMILIES[name].cylinders)}
    training_kinds = {OBSTACLE_KINDS.index(g.kind) for name in TRAINING_FAMILIES
                      for g in (*FAMILIES[name].boxes, *FAMILIES[name].cylinders)}
    only_held_out = held_out_kinds - training_kinds
    assert only_held_out  # benches, planters, trees: courtyard's own kinds
    used = torch.cat([layout.box_kind[layout.box_valid], layout.cyl_kind[layout.cyl_valid]]).unique().tolist()
    assert not set(used) & only_held_out
    # every training family appears: the ground kinds of halls (room), squares (grass), streets (street)
    assert len(layout.ground_kind.unique()) == 3


def test_the_close_range_mix_adds_small_rooms_and_keeps_the_training_families():
    assert CLOSE_RANGE_TRAINING_FAMILIES[:len(TRAINING_FAMILIES)] == TRAINING_FAMILIES
    assert not set(CLOSE_RANGE_TRAINING_FAMILIES) & set(HELD_OUT_FAMILIES)
    layout = sample("families_room", num_envs=256)
    length = layout.bounds_xy_m[:, 1] - layout.bounds_xy_m[:, 0]
    small = length <= FAMILIES["room"].size_m[0][1] + 1e-4  # every other family is longer than 18 m
    assert 0.15 < small.float().mean() < 0.35  # about a quarter of the worlds are rooms
    z = layout.camera_position_m[small][..., 2]
    assert (z <= FAMILIES["room"].camera_height_m[1] + 1e-6).all()
    # the person passes close to the cameras: a point of the floor is much nearer the nearest camera than in a hall
    def nearest_camera_m(name: str) -> float:
        world = sample(name, num_envs=128)
        u = torch.rand(128, 64, 2, generator=torch.Generator().manual_seed(1))
        b = world.bounds_xy_m
        points = b[:, None, [0, 2]] + u * (b[:, None, [1, 3]] - b[:, None, [0, 2]])
        return torch.cdist(points, world.camera_position_m[..., :2]).min(-1).values.median().item()

    assert nearest_camera_m("room") < 0.5 * nearest_camera_m("hall")
    # the room adds no obstacle kind the training families lack (what is new is the range, not the things)
    kinds = {g.kind for g in (*FAMILIES["room"].boxes, *FAMILIES["room"].cylinders)}
    assert kinds <= {g.kind for n in TRAINING_FAMILIES for g in (*FAMILIES[n].boxes, *FAMILIES[n].cylinders)}


def test_person_sized_distractors_wear_the_targets_colours():
    layout = sample("square", num_envs=256)
    mannequin = (layout.cyl_kind == OBSTACLE_KINDS.index("mannequin")) & layout.cyl_valid
    assert mannequin.any()
    top = layout.cyl_z_range_m[..., 1][mannequin]
    assert (top >= 1.5).all() and (top <= 1.9).all()
    assert layout.cyl_color[mannequin].min() < 0.1 and layout.cyl_color[mannequin].max() > 0.9


@pytest.mark.parametrize("name", [*sorted(FAMILIES), "families"])
def test_the_pose_env_runs_every_family_and_the_person_walks_free(name):
    env = PoseTrackingEnv(name, num_envs=16, num_cameras=4, seed=0, early_termination=False)
    rollout = env.rollout(60, VirtualTracker.from_env(env), break_when_any_done=False)
    position = rollout["next", "gt_target_position"]
    layout = env.world.state.layout
    assert footprint_clear(layout, position[:, -1:, :2], margin_m=0.0).all()  # never inside an obstacle
    walked = (position[:, 1:, :2] - position[:, :-1, :2]).norm(dim=-1).sum(-1)
    assert walked.min() > 3.0  # 60 steps of 0.2 s: nobody is stuck without a free waypoint
    assert rollout["next", *keys.GT_VISIBLE].float().mean() > 0.3


@pytest.mark.skipif(importlib.util.find_spec("sapien") is None, reason="needs sapien")
def test_sapien_renders_a_world_of_each_training_family():
    from pamc_torchrl.envs import SapienTrackingEnv

    env = SapienTrackingEnv("families", num_envs=3, num_cameras=2, resolution=(24, 24), seed=3)
    try:
        td = env.reset()
        pixels = td[keys.PIXELS]
        assert pixels.shape == (3, 2, 24, 24, 3) and pixels.dtype == torch.uint8
        assert pixels.float().std() > 5  # not a blank image
    finally:
        env.close()


def test_a_family_refuses_unknown_kinds():
    from pamc_torchrl.validation import InputError
    from pamc_torchrl.world.families import BoxGroup, FamilySpec

    with pytest.raises(InputError, match="kind='kiosk2' is not a registered obstacle kind"):
        FamilySpec("x", "", size_m=((10, 20), (10, 20)), wall_probability=0.5, wall_height_m=(4, 6),
                   camera_height_m=(2, 4), boxes=(BoxGroup("kiosk2", (1, 2), ((1, 2), (1, 2)), (1, 2)),))
    assert sample_family(FAMILIES["hall"], 2, 2, torch.Generator().manual_seed(0), CPU).batch_size == (2,)

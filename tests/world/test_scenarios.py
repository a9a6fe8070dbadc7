import pytest
import torch

from pamc_torchrl.world.maps import get_scenario
from pamc_torchrl.world.scenarios import SCENARIOS, footprint_clear, segments_blocked
from pamc_torchrl.world.simulation import TrackingWorld
from pamc_torchrl.world.target import TargetConfig, reset_target, step_target


def test_unknown_scenario_lists_valid_ones():
    with pytest.raises(ValueError, match=r"scenario='moon'.*garden.*random_room.*urban_city"):
        get_scenario("moon")


@pytest.mark.parametrize("name", ["garden", "urban_city"])
@pytest.mark.parametrize("num_cameras", [2, 3, 4, 6, 8])
def test_fixed_maps_are_fixed_and_mounts_are_free(name, num_cameras):
    sc = get_scenario(name)
    assert not sc.training
    a = sc.sample(2, num_cameras, torch.Generator().manual_seed(0), torch.device("cpu"))
    b = sc.sample(1, num_cameras, torch.Generator().manual_seed(1), torch.device("cpu"))
    assert (a[0] == a[1]).all() and (a[0] == b[0]).all()
    # cameras are not inside obstacles and are not stacked on each other
    cams = a.camera_position_m[:, :, :2]
    assert footprint_clear(a, cams, margin_m=0.2, max_height_m=100.0).all()
    d = (cams[0, :, None] - cams[0, None]).norm(dim=-1) + torch.eye(num_cameras) * 1e3
    assert d.min() > 2.0


def test_random_room_changes_every_sample():
    sc = get_scenario("random_room")
    assert sc.training
    gen = torch.Generator().manual_seed(0)
    a = sc.sample(64, 4, gen, torch.device("cpu"))
    b = sc.sample(64, 4, gen, torch.device("cpu"))
    assert (a.bounds_xy_m != b.bounds_xy_m).any(-1).all()
    assert (a.box_center_m != b.box_center_m).any()
    assert (a.ground_color != b.ground_color).any(-1).all()
    assert (a.light_direction != b.light_direction).any(-1).all()
    # obstacle counts vary, padded slots are marked invalid
    assert len(set(a.box_valid.sum(-1).tolist())) > 1
    # every camera on the walls, inside the room
    x, y = a.camera_position_m[..., 0], a.camera_position_m[..., 1]
    assert (x >= a.bounds_xy_m[:, :1]).all() and (x <= a.bounds_xy_m[:, 1:2]).all()
    assert (y >= a.bounds_xy_m[:, 2:3]).all() and (y <= a.bounds_xy_m[:, 3:4]).all()


def test_random_room_spans_small_rooms_to_the_test_maps_size():
    from pamc_torchrl.world.scenarios import (ROOM_BOX_HALF_SIZE_M, ROOM_CAMERA_BELOW_WALL_M, ROOM_CAMERA_HEIGHT_M,
                                              ROOM_SIZE_M)

    layout = get_scenario("random_room").sample(4096, 4, torch.Generator().manual_seed(1), torch.device("cpu"))
    size_x = layout.bounds_xy_m[:, 1] - layout.bounds_xy_m[:, 0]
    assert size_x.min() >= ROOM_SIZE_M[0][0] - 1e-4 and size_x.max() <= ROOM_SIZE_M[0][1] + 1e-4
    # log-uniform: as many rooms below 18 m as in the first releases' whole range, and some as big as urban_city
    assert 0.3 < (size_x < 18.0).float().mean() < 0.5 and (size_x > 34.0).any()
    z = layout.camera_position_m[..., 2]
    assert z.min() >= ROOM_CAMERA_HEIGHT_M[0] and z.max() <= ROOM_CAMERA_HEIGHT_M[1]
    walled = layout.wall_height_m > 0
    assert 0.5 < walled.float().mean() < 0.8  # some rooms are open ground under the sky
    assert (z[walled] <= layout.wall_height_m[walled, None] - ROOM_CAMERA_BELOW_WALL_M + 1e-5).all()  # below the walls
    half = layout.box_half_size_m[layout.box_valid]
    assert half[:, :2].min() >= ROOM_BOX_HALF_SIZE_M[0][0] - 1e-5 and half[:, :2].max() <= ROOM_BOX_HALF_SIZE_M[0][1]
    assert (half[:, :2] > 2.0).any()  # some boxes wide enough to hide the person from far away
    radius = layout.cyl_radius_m[layout.cyl_valid]
    assert (radius < 0.1).any() and (radius > 0.6).any()  # thin poles and thick columns


def test_random_target_walks_around_obstacles():
    sc = get_scenario("random_room")
    gen = torch.Generator().manual_seed(3)
    layout = sc.sample(128, 4, gen, torch.device("cpu"))
    cfg = TargetConfig()
    target = reset_target(layout, cfg, gen)
    speeds = set()
    for _ in range(300):
        target = step_target(target, layout, cfg, gen)
        xy = target.position_m[:, None, :2]
        # never inside an obstacle footprint (a small tolerance below the clearance)
        assert footprint_clear(layout, xy, margin_m=cfg.obstacle_clearance_m - 0.05).all()
        step = target.velocity_mps[:, :2].norm(dim=-1)
        assert (step <= cfg.speed_range_mps[1] + 1e-4).all()
        speeds.update(target.speed_mps.round(decimals=2).tolist())
    assert len(speeds) > 100  # random speeds per segment


def test_route_target_loops_at_fixed_speed():
    layout = get_scenario("garden").sample(4, 4, torch.Generator(), torch.device("cpu"))
    cfg = TargetConfig()
    gen = torch.Generator().manual_seed(0)
    target = reset_target(layout, cfg, gen)
    assert len(set(target.route_progress_m.tolist())) == 4  # random start along the route
    start = target.position_m.clone()
    for _ in range(10):
        target = step_target(target, layout, cfg, gen)
    moved = (target.position_m - start).norm(dim=-1)
    assert (moved <= 10 * cfg.step_s * cfg.route_speed_mps + 1e-4).all() and (moved > 1.0).all()


def test_world_rejects_bad_sizes():
    with pytest.raises(ValueError, match="num_cameras=1"):
        TrackingWorld("garden", 2, 1)
    with pytest.raises(ValueError, match="num_envs=0"):
        TrackingWorld("garden", 0, 4)


def test_scenarios_registry():
    assert {"random_room", "garden", "urban_city"} <= set(SCENARIOS)

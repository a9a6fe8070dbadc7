"""Pose-side baselines: least-squares triangulation, hold still, random actions."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import HoldStill, RandomActions, TriangulationController, triangulate_rays
from pamc_torchrl.world.geometry import direction_angles_deg
from pamc_torchrl.world.rig import ACTION_NAMES


def _rays_to(point: torch.Tensor, origins: torch.Tensor) -> torch.Tensor:
    d = point - origins
    return d / d.norm(dim=-1, keepdim=True)


def test_rays_through_one_point_meet_there():
    origins = torch.tensor([[[6.0, 0, 3], [0.0, 7, 2.5], [-5.0, -5, 3.5]]])
    target = torch.tensor([1.0, -2.0, 0.9])
    estimate = triangulate_rays(origins, _rays_to(target, origins), torch.ones(1, 3))
    torch.testing.assert_close(estimate[0], target, atol=2e-3, rtol=0)


def test_unweighted_rays_are_ignored_and_one_ray_meets_the_aim_height():
    origins = torch.tensor([[[6.0, 0, 3], [0.0, 7, 2.5]]])
    target = torch.tensor([1.0, -2.0, 0.875])
    rays = _rays_to(target, origins)
    rays[0, 1] = torch.tensor([0.0, 1.0, 0.0])  # a blind camera pointing elsewhere
    estimate = triangulate_rays(origins, rays, torch.tensor([[1.0, 0.0]]), aim_height_m=0.875)
    torch.testing.assert_close(estimate[0], target, atol=0.05, rtol=0)


def test_range_prior_fixes_the_depth_along_a_single_ray():
    origin = torch.tensor([[[0.0, 0.0, 3.0]]])
    target = torch.tensor([8.0, 0.0, 1.2])  # not at the plane's height: the plane alone would misplace it
    ray = _rays_to(target, origin)
    plane_only = triangulate_rays(origin, ray, torch.ones(1, 1), aim_height_m=0.875)
    ranged = triangulate_rays(origin, ray, torch.ones(1, 1), aim_height_m=0.875, range_m=(target - origin).norm(dim=-1),
                              range_weight=10.0)
    assert (plane_only[0] - target).norm() > 1.0
    torch.testing.assert_close(ranged[0], target, atol=0.01, rtol=0)


def test_a_point_prior_holds_a_grazing_ray_s_depth_and_barely_moves_crossing_rays():
    origin = torch.tensor([[[0.0, 0.0, 3.0]]])
    target = torch.tensor([30.0, 0.0, 0.875])
    ray = _rays_to(target, origin)
    ray[..., 2] += 0.017  # 1 deg of pitch too high: the plane now meets the ray about 13 m further on
    ray = ray / ray.norm(dim=-1, keepdim=True)
    plane_only = triangulate_rays(origin, ray, torch.ones(1, 1), aim_height_m=0.875, ground_weight=30.0)
    none = triangulate_rays(origin, ray, torch.ones(1, 1), aim_height_m=0.875, ground_weight=30.0,
                            prior_m=target[None], prior_weight=0.0)
    held = triangulate_rays(origin, ray, torch.ones(1, 1), aim_height_m=0.875, ground_weight=30.0,
                            prior_m=target[None], prior_weight=0.3)
    assert torch.equal(none, plane_only)  # a zero weight is no prior
    assert (plane_only[0, :2] - target[:2]).norm() > 8.0
    assert (held[0, :2] - target[:2]).norm() < 1.5
    # two crossing rays decide: the same prior 2 m off their point moves it by less than a quarter of that
    origins = torch.tensor([[[6.0, 0, 3], [0.0, 7, 2.5]]])
    near = torch.tensor([1.0, -2.0, 0.875])
    crossing = triangulate_rays(origins, _rays_to(near, origins), torch.ones(1, 2), ground_weight=30.0,
                                prior_m=(near + torch.tensor([2.0, 0.0, 0.0]))[None], prior_weight=0.3)
    assert (crossing[0] - near).norm() < 0.5


def test_a_least_range_leaves_a_farther_estimate_alone_and_still_pushes_a_nearer_one_out():
    origin = torch.tensor([[[0.0, 0.0, 3.0]]])
    target = torch.tensor([30.0, 0.0, 0.875])
    ray = _rays_to(target, origin)
    kwargs = dict(aim_height_m=0.875, ground_weight=30.0, prior_m=target[None], prior_weight=0.3, range_weight=0.3)
    short = torch.tensor([[15.0]])  # a zoom that lags reads half the distance
    pulled = triangulate_rays(origin, ray, torch.ones(1, 1), range_m=short, **kwargs)
    held = triangulate_rays(origin, ray, torch.ones(1, 1), range_m=short, range_is_minimum=True, **kwargs)
    assert (pulled[0] - target).norm() > 4.0  # read as the distance, the range drags the estimate toward the camera
    torch.testing.assert_close(held[0], target, atol=0.05, rtol=0)  # read as a least distance, it costs nothing
    # a range beyond the estimate still acts, exactly as a two-sided one
    origin, target = torch.tensor([[[0.0, 0.0, 3.0]]]), torch.tensor([8.0, 0.0, 1.2])
    ray = _rays_to(target, origin)
    far = (target - origin).norm(dim=-1) + 2.0
    both = [triangulate_rays(origin, ray, torch.ones(1, 1), aim_height_m=0.875, range_m=far, range_weight=10.0,
                             range_is_minimum=minimum) for minimum in (False, True)]
    assert torch.equal(both[0], both[1])
    assert float((both[1][0] - origin[0, 0]).norm()) > float((target - origin[0, 0]).norm()) + 1.0


def test_triangulate_poses_reads_the_zoom_only_inside_the_zoom_range():
    from pamc_torchrl.modules import triangulate_poses
    from pamc_torchrl.modules.baselines import POSE_GROUND_PRIOR_WEIGHT
    from pamc_torchrl.world.reward import RewardConfig, distance_from_zoom

    distance, informative = distance_from_zoom(torch.tensor([1.0, 1.5, 3.3]), RewardConfig(), (1.0, 3.3))
    assert distance.tolist() == [6.0, 9.0, pytest.approx(19.8)] and informative.tolist() == [False, True, False]
    camera = torch.tensor([0.0, 0.0, 3.0])
    target = torch.tensor([12.0, 0.0, 1.4])
    pitch, yaw = direction_angles_deg(camera, target)
    pose = torch.cat([camera, pitch[None], yaw[None], (target - camera).norm()[None] / 6.0])[None, None]
    with_zoom = triangulate_poses(pose, torch.ones(1, 1))
    rays_only = triangulate_poses(pose, torch.ones(1, 1), use_zoom=False)
    assert (with_zoom[0] - target).norm() < 0.5 * (rays_only[0] - target).norm()
    saturated = pose.clone()
    saturated[..., 5] = 3.3  # at the zoom limit the distance is only bounded: no range term
    torch.testing.assert_close(triangulate_poses(saturated, torch.ones(1, 1)),
                               triangulate_rays(pose[..., :3], _rays_to(target, camera)[None, None], torch.ones(1, 1),
                                                ground_weight=POSE_GROUND_PRIOR_WEIGHT), atol=1e-4, rtol=0)


def test_blind_camera_turns_toward_the_triangulated_target():
    target = torch.tensor([0.0, 0.0, 0.875])
    cameras = torch.tensor([[8.0, 0.0, 3.0], [0.0, 8.0, 3.0], [-8.0, 0.0, 3.0]])
    pitch, yaw = direction_angles_deg(cameras, target)
    pose = torch.cat([cameras, pitch[:, None], yaw[:, None], torch.ones(3, 1)], -1)
    pose[2, 4] -= 40.0  # the blind camera looks 40 deg to the right of the target
    td = TensorDict({keys.GROUP: TensorDict({"pose": pose[None], "switch_label": torch.tensor([[[1.0], [1.0], [0.0]]])},
                                            [1, 3])}, [1])
    controller = TriangulationController()
    torch.testing.assert_close(controller.estimate_target(td.get(keys.POSE), td.get(keys.SWITCH_LABEL))[0], target,
                               atol=1e-3, rtol=0)
    action = controller(td).get(keys.POSE_ACTION)[0]
    assert ACTION_NAMES[int(action[2])] == "turn_left"  # left = yaw up
    assert ACTION_NAMES[int(action[0])] in ("keep_still", "zoom_in")  # already on target


def test_triangulation_keeps_blind_cameras_on_target_in_the_pose_env():
    from pamc_torchrl.evaluation import evaluate_gated_system

    common = dict(episodes=4, num_cameras=4, seed=3, max_steps=60, min_blind=1, max_blind=2)
    tri = evaluate_gated_system(TriangulationController.from_env, "urban_city", **common)["per_controller"]["pose"]
    still = evaluate_gated_system(lambda env: HoldStill(), "urban_city", **common)["per_controller"]["pose"]
    assert tri["success_rate"] > 0.95
    assert tri["mean_error_deg"] < 0.5 * still["mean_error_deg"]


def test_hold_still_and_random_actions():
    env = PoseTrackingEnv("garden", num_envs=5, num_cameras=3, seed=0)
    td = env.reset()
    assert (HoldStill()(td.clone()).get(keys.POSE_ACTION) == 0).all()
    a = RandomActions(seed=1)(td.clone()).get(keys.POSE_ACTION)
    b = RandomActions(seed=1)(td.clone()).get(keys.POSE_ACTION)
    assert a.shape == (5, 3) and torch.equal(a, b) and a.min() >= 0 and a.max() <= 10
    many = RandomActions(seed=2)(PoseTrackingEnv("garden", num_envs=500, seed=0).reset()).get(keys.POSE_ACTION)
    assert torch.bincount(many.flatten(), minlength=11).min() > 100

import math

import pytest
import torch

from pamc_torchrl.world.geometry import (
    angle_error_deg,
    camera_axes,
    direction_angles_deg,
    in_frustum,
    ray_box_interval,
    ray_cylinder_interval,
    segment_blocked,
    tan_half_fov,
    to_camera_frame,
    wrap_deg,
)


def test_wrap_deg():
    x = torch.tensor([0.0, 179.0, 181.0, -181.0, 540.0, -180.0])
    assert torch.allclose(wrap_deg(x), torch.tensor([0.0, 179.0, -179.0, 179.0, 180.0, 180.0]))


def test_camera_axes_orthonormal():
    p, y = torch.tensor([-60.0, 0.0, 35.0]), torch.tensor([10.0, -170.0, 90.0])
    f, l, u = camera_axes(p, y)
    m = torch.stack([f, l, u], dim=-1)
    assert torch.allclose(m.transpose(-1, -2) @ m, torch.eye(3).expand(3, 3, 3), atol=1e-6)
    # left-handedness check: forward x left = up (right-handed frame)
    assert torch.allclose(torch.cross(f, l, dim=-1), u, atol=1e-6)


def test_target_dead_ahead_zero_error():
    cam = torch.tensor([1.0, 2.0, 3.0])
    pitch, yaw = torch.tensor(-20.0), torch.tensor(30.0)
    f, _, _ = camera_axes(pitch, yaw)
    target = cam + 7.0 * f
    tp, ty = direction_angles_deg(cam, target)
    err = angle_error_deg(pitch, yaw, tp, ty)
    assert torch.allclose(err, torch.zeros(2), atol=1e-4)
    coords = to_camera_frame(target, cam, pitch, yaw)
    assert torch.allclose(coords, torch.tensor([7.0, 0.0, 0.0]), atol=1e-5)


def test_error_signs_and_wrap():
    cam = torch.zeros(3)
    # target to the left (+y) and above: positive yaw and pitch error for a camera facing +x
    tp, ty = direction_angles_deg(cam, torch.tensor([1.0, 1.0, math.sqrt(2.0)]))
    err = angle_error_deg(torch.tensor(0.0), torch.tensor(0.0), tp, ty)
    assert torch.allclose(err, torch.tensor([45.0, 45.0]), atol=1e-4)
    # camera at yaw 170, target at yaw -170: error +20, not -340
    err = angle_error_deg(torch.tensor(0.0), torch.tensor(170.0), torch.tensor(0.0), torch.tensor(-170.0))
    assert torch.allclose(err, torch.tensor([0.0, 20.0]), atol=1e-4)


@pytest.mark.parametrize("dz", [5.0, -5.0])
def test_target_straight_above_or_below_no_nan(dz):
    cam = torch.tensor([0.0, 0.0, 3.0])
    tp, ty = direction_angles_deg(cam, cam + torch.tensor([0.0, 0.0, dz]))
    assert tp.item() == pytest.approx(math.copysign(90.0, dz))
    assert torch.isfinite(ty)
    err = angle_error_deg(torch.tensor(80.0), torch.tensor(45.0), tp, ty)
    assert torch.isfinite(err).all()
    coords = to_camera_frame(cam + torch.tensor([0.0, 0.0, dz]), cam, torch.tensor(80.0), torch.tensor(45.0))
    assert torch.isfinite(coords).all()


def test_zoom_narrows_field_of_view():
    tan_h1, tan_v1 = tan_half_fov(torch.tensor(1.0), 45.0, 30.0)
    assert tan_h1.item() == pytest.approx(1.0)
    assert tan_v1.item() == pytest.approx(math.tan(math.radians(30.0)))
    # a point 40 deg to the left is inside at zoom 1, outside at zoom 2 (half fov atan(0.5) = 26.6 deg)
    point = torch.tensor([math.cos(math.radians(40.0)), math.sin(math.radians(40.0)), 0.0])
    for zoom, expected in [(1.0, True), (2.0, False)]:
        th, tv = tan_half_fov(torch.tensor(zoom), 45.0, 30.0)
        assert bool(in_frustum(point, th, tv)) is expected
    # behind the camera is never inside
    assert not bool(in_frustum(torch.tensor([-1.0, 0.0, 0.0]), tan_h1, tan_v1))
    # vertical limit is 30 deg at zoom 1
    up35 = torch.tensor([math.cos(math.radians(35.0)), 0.0, math.sin(math.radians(35.0))])
    assert not bool(in_frustum(up35, tan_h1, tan_v1))


def test_box_between_camera_and_target_occludes():
    origin = torch.tensor([0.0, 0.0, 1.0])
    target = torch.tensor([10.0, 0.0, 1.0])
    center, half = torch.tensor([5.0, 0.0, 1.0]), torch.tensor([0.5, 0.5, 1.0])
    t_in, t_out = ray_box_interval(origin, target - origin, center, half, torch.tensor(0.0))
    assert t_in.item() == pytest.approx(0.45) and t_out.item() == pytest.approx(0.55)
    assert bool(segment_blocked(t_in, t_out))
    # moved aside: clear
    t_in, t_out = ray_box_interval(origin, target - origin, center + torch.tensor([0.0, 2.0, 0.0]), half,
                                   torch.tensor(0.0))
    assert not bool(segment_blocked(t_in, t_out))
    # behind the target: clear
    t_in, t_out = ray_box_interval(origin, target - origin, torch.tensor([12.0, 0.0, 1.0]), half, torch.tensor(0.0))
    assert not bool(segment_blocked(t_in, t_out))
    # a rotated thin wall (45 deg) still blocks; the same wall rotated along the ray and offset does not
    wall = torch.tensor([2.0, 0.05, 1.0])
    t_in, t_out = ray_box_interval(origin, target - origin, center, wall, torch.tensor(math.pi / 4))
    assert bool(segment_blocked(t_in, t_out))
    t_in, t_out = ray_box_interval(origin, target - origin, center + torch.tensor([0.0, 0.5, 0.0]), wall,
                                   torch.tensor(0.0))
    assert not bool(segment_blocked(t_in, t_out))
    # a ray over the top of a low box is clear
    t_in, t_out = ray_box_interval(torch.tensor([0.0, 0.0, 3.0]), torch.tensor([10.0, 0.0, 0.0]), center,
                                   torch.tensor([0.5, 0.5, 0.5]), torch.tensor(0.0))
    assert not bool(segment_blocked(t_in, t_out))


def test_cylinder_occlusion():
    origin = torch.tensor([0.0, 0.0, 1.0])
    d = torch.tensor([10.0, 0.0, 0.0])
    t_in, t_out = ray_cylinder_interval(origin, d, torch.tensor([5.0, 0.0]), torch.tensor(1.0), torch.tensor([0.0, 2.0]))
    assert t_in.item() == pytest.approx(0.4) and t_out.item() == pytest.approx(0.6)
    assert bool(segment_blocked(t_in, t_out))
    # a canopy above the ray does not block
    t_in, t_out = ray_cylinder_interval(origin, d, torch.tensor([5.0, 0.0]), torch.tensor(1.0), torch.tensor([2.0, 5.0]))
    assert not bool(segment_blocked(t_in, t_out))
    # a vertical ray inside a cylinder is blocked within its height, and gives no NaN
    t_in, t_out = ray_cylinder_interval(torch.tensor([5.0, 0.2, 4.0]), torch.tensor([0.0, 0.0, -4.0]),
                                        torch.tensor([5.0, 0.0]), torch.tensor(1.0), torch.tensor([0.0, 2.0]))
    assert torch.isfinite(t_in) and torch.isfinite(t_out)
    assert bool(segment_blocked(t_in, t_out))
    t_in, t_out = ray_cylinder_interval(torch.tensor([9.0, 0.0, 4.0]), torch.tensor([0.0, 0.0, -4.0]),
                                        torch.tensor([5.0, 0.0]), torch.tensor(1.0), torch.tensor([0.0, 2.0]))
    assert not bool(segment_blocked(t_in, t_out))

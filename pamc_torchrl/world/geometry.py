"""Batched geometry of the camera network: frames, angles, field of view, occlusion.

Conventions (used everywhere in the package):

* World frame: x east, y north, z up, metres. The ground is ``z = 0``.
* A camera's orientation is ``(pitch_deg, yaw_deg)``: yaw is measured counter-clockwise
  from +x in the ground plane (turning *left* increases yaw), pitch is positive upward.
  Roll is always zero.
* Camera frame: ``forward`` along the optical axis, ``left`` and ``up`` span the image plane.
  A point ``p`` has camera coordinates ``(f, l, u) = R^T (p - c)``.
* Angle errors are *signed* ``target - camera`` and wrapped to ``(-180, 180]``.
* Zoom ``xi`` scales the focal length (a pinhole zoom lens): ``tan(half_fov(xi)) =
  tan(half_fov(1)) / xi``. This keeps the analytic field of view identical to what a
  pinhole renderer such as SAPIEN shows; dividing the angle itself (``45 / xi``) would not.

Every function takes tensors with arbitrary leading batch dimensions and broadcasts them.
"""

from __future__ import annotations

import math

import torch

__all__ = [
    "wrap_deg",
    "camera_axes",
    "to_camera_frame",
    "direction_angles_deg",
    "angle_error_deg",
    "tan_half_fov",
    "in_frustum",
    "box_xy_interval",
    "circle_xy_interval",
    "z_interval",
    "ray_box_interval",
    "ray_cylinder_interval",
    "segment_blocked",
]

_EPS = 1e-9


def wrap_deg(angle_deg: torch.Tensor) -> torch.Tensor:
    """Wraps angles to ``(-180, 180]`` degrees.

    Examples:
        >>> wrap_deg(torch.tensor([190.0, -190.0, 180.0]))
        tensor([-170.,  170.,  180.])
    """
    return 180.0 - torch.remainder(180.0 - angle_deg, 360.0)


def camera_axes(pitch_deg: torch.Tensor, yaw_deg: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Unit ``forward``, ``left``, ``up`` axes of a camera, each of shape ``(*batch, 3)``."""
    pitch = torch.deg2rad(pitch_deg)
    yaw = torch.deg2rad(yaw_deg)
    cp, sp, cy, sy = pitch.cos(), pitch.sin(), yaw.cos(), yaw.sin()
    zero = torch.zeros_like(cp)
    forward = torch.stack([cp * cy, cp * sy, sp], dim=-1)
    left = torch.stack([-sy, cy, zero], dim=-1)
    up = torch.stack([-sp * cy, -sp * sy, cp], dim=-1)
    return forward, left, up


def to_camera_frame(
    points: torch.Tensor, camera_position: torch.Tensor, pitch_deg: torch.Tensor, yaw_deg: torch.Tensor
) -> torch.Tensor:
    """Coordinates ``(forward, left, up)`` of ``points`` in each camera's frame.

    Args:
        points: ``(*batch, 3)`` world points (broadcast against the camera batch).
        camera_position: ``(*batch, 3)`` camera centres.
        pitch_deg, yaw_deg: ``(*batch,)`` camera orientation.

    Returns:
        ``(*batch, 3)`` camera-frame coordinates in metres.
    """
    forward, left, up = camera_axes(pitch_deg, yaw_deg)
    rel = points - camera_position
    return torch.stack([(rel * forward).sum(-1), (rel * left).sum(-1), (rel * up).sum(-1)], dim=-1)


def direction_angles_deg(camera_position: torch.Tensor, point: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Pitch and yaw (degrees) of the direction from ``camera_position`` to ``point``.

    A point straight above or below the camera gives pitch ``+-90`` and yaw ``0``, never NaN.
    """
    rel = point - camera_position
    horizontal = torch.hypot(rel[..., 0], rel[..., 1])
    pitch = torch.rad2deg(torch.atan2(rel[..., 2], horizontal))
    yaw = torch.rad2deg(torch.atan2(rel[..., 1], rel[..., 0]))
    return pitch, yaw


def angle_error_deg(
    camera_pitch_deg: torch.Tensor,
    camera_yaw_deg: torch.Tensor,
    target_pitch_deg: torch.Tensor,
    target_yaw_deg: torch.Tensor,
) -> torch.Tensor:
    """Signed ``(pitch, yaw)`` error ``target - camera`` in degrees, shape ``(*batch, 2)``."""
    return torch.stack(
        [target_pitch_deg - camera_pitch_deg, wrap_deg(target_yaw_deg - camera_yaw_deg)], dim=-1
    )


def tan_half_fov(zoom: torch.Tensor, fov_h_deg: float, fov_v_deg: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Tangents of the horizontal and vertical half field of view at zoom ``zoom``.

    Args:
        zoom: zoom scale ``xi >= 1`` (any shape).
        fov_h_deg: horizontal half field of view at zoom 1 (degrees, the paper's 45).
        fov_v_deg: vertical half field of view at zoom 1 (degrees, the paper's 30).
    """
    return math.tan(math.radians(fov_h_deg)) / zoom, math.tan(math.radians(fov_v_deg)) / zoom


def in_frustum(camera_coords: torch.Tensor, tan_h: torch.Tensor, tan_v: torch.Tensor) -> torch.Tensor:
    """Whether camera-frame points lie inside the (infinite) viewing pyramid."""
    f, l, u = camera_coords.unbind(-1)
    return (f > _EPS) & (l.abs() <= tan_h * f) & (u.abs() <= tan_v * f)


def _safe_inverse(x: torch.Tensor) -> torch.Tensor:
    # 1/0 = inf is clamped to a huge finite value so that 0 * inv never makes NaN.
    return torch.reciprocal(x).clamp_(-1e12, 1e12)


def box_xy_interval(
    origin_xy: torch.Tensor,
    direction_xy: torch.Tensor,
    center_xy: torch.Tensor,
    half_size_xy: torch.Tensor,
    yaw_rad: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Interval ``[t_in, t_out]`` where the ground projection of a ray is inside a box footprint.

    The footprint is a rectangle rotated by ``yaw_rad`` about the vertical axis. All inputs
    broadcast; ``*_xy`` tensors have a trailing dimension of 2. The ray misses when
    ``t_in > t_out``.
    """
    c, s = yaw_rad.cos(), yaw_rad.sin()
    rx, ry = origin_xy[..., 0] - center_xy[..., 0], origin_xy[..., 1] - center_xy[..., 1]
    dx, dy = direction_xy[..., 0], direction_xy[..., 1]
    # Origin and direction in the box frame (rotated by -yaw).
    ox, oy = c * rx + s * ry, c * ry - s * rx
    inv_x, inv_y = _safe_inverse(c * dx + s * dy), _safe_inverse(c * dy - s * dx)
    mid_x, mid_y = -ox * inv_x, -oy * inv_y
    half_x, half_y = half_size_xy[..., 0] * inv_x.abs(), half_size_xy[..., 1] * inv_y.abs()
    t_in = torch.maximum(mid_x - half_x, mid_y - half_y)
    t_out = torch.minimum(mid_x + half_x, mid_y + half_y)
    return t_in, t_out


def circle_xy_interval(
    origin_xy: torch.Tensor, direction_xy: torch.Tensor, center_xy: torch.Tensor, radius: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """Interval where the ground projection of a ray is inside a circle (a vertical cylinder).

    A ray with no horizontal motion is inside for all ``t`` when it starts inside, else never.
    """
    ox, oy = origin_xy[..., 0] - center_xy[..., 0], origin_xy[..., 1] - center_xy[..., 1]
    dx, dy = direction_xy[..., 0], direction_xy[..., 1]
    a = dx * dx + dy * dy
    b = ox * dx + oy * dy
    c = ox * ox + oy * oy - radius * radius
    disc = b * b - a * c
    root = disc.clamp_min(0.0).sqrt()
    inv_a = _safe_inverse(a)
    t_in = (-b - root) * inv_a
    t_out = (-b + root) * inv_a
    # Missing rays get an empty interval; vertical rays a full one inside the circle, else empty.
    big = torch.full_like(t_in, 1e12)
    vertical = a < 1e-12
    empty = (disc < 0) | (vertical & (c > 0))
    t_in = torch.where(empty, big, torch.where(vertical, -big, t_in))
    t_out = torch.where(empty, -big, torch.where(vertical, big, t_out))
    return t_in, t_out


def z_interval(
    origin_z: torch.Tensor, direction_z: torch.Tensor, z_low: torch.Tensor, z_high: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """Interval where a ray's height is within ``[z_low, z_high]``."""
    inv = _safe_inverse(direction_z)
    t1, t2 = (z_low - origin_z) * inv, (z_high - origin_z) * inv
    return torch.minimum(t1, t2), torch.maximum(t1, t2)


def ray_box_interval(
    origin: torch.Tensor,
    direction: torch.Tensor,
    center: torch.Tensor,
    half_size: torch.Tensor,
    yaw_rad: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Interval ``[t_in, t_out]`` where ``origin + t * direction`` is inside a box.

    The box (``center``, ``half_size``: ``(..., 3)``) is rotated about the vertical axis by
    ``yaw_rad``. The ray misses when ``t_in > t_out``.
    """
    xy_in, xy_out = box_xy_interval(origin[..., :2], direction[..., :2], center[..., :2], half_size[..., :2], yaw_rad)
    z_in, z_out = z_interval(origin[..., 2], direction[..., 2], center[..., 2] - half_size[..., 2],
                             center[..., 2] + half_size[..., 2])
    return torch.maximum(xy_in, z_in), torch.minimum(xy_out, z_out)


def ray_cylinder_interval(
    origin: torch.Tensor,
    direction: torch.Tensor,
    center_xy: torch.Tensor,
    radius: torch.Tensor,
    z_range: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Interval where a ray is inside a vertical cylinder (``z_range``: ``(..., 2)`` bottom, top)."""
    xy_in, xy_out = circle_xy_interval(origin[..., :2], direction[..., :2], center_xy, radius)
    z_in, z_out = z_interval(origin[..., 2], direction[..., 2], z_range[..., 0], z_range[..., 1])
    return torch.maximum(xy_in, z_in), torch.minimum(xy_out, z_out)


def segment_blocked(t_in: torch.Tensor, t_out: torch.Tensor, margin: float = 1e-4) -> torch.Tensor:
    """Whether the segment ``t in (0, 1)`` overlaps the interval ``[t_in, t_out]``."""
    return (t_in <= t_out) & (t_out > margin) & (t_in < 1.0 - margin)

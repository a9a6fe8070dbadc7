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
    "batch_last_components",
    "camera_axes",
    "camera_coordinates",
    "to_camera_frame",
    "direction_angles_deg",
    "angle_error_deg",
    "tan_half_fov",
    "frustum_contains",
    "in_frustum",
    "box_xy_interval",
    "circle_xy_interval",
    "z_interval",
    "ray_box_interval",
    "ray_cylinder_interval",
    "segment_blocked",
]

_EPS = 1e-9
_TINY_SQUARED_LENGTH = 1e-20
_MISS_PUSH = 1e12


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


def camera_coordinates(
    rx: torch.Tensor, ry: torch.Tensor, rz: torch.Tensor, pitch_deg: torch.Tensor, yaw_deg: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """``(forward, left, up)`` coordinates of offsets ``(rx, ry, rz)`` from a camera centre.

    Component form of :func:`to_camera_frame`: inputs broadcast, so the hot path can keep
    its large batch dimension innermost and contiguous.
    """
    pitch, yaw = torch.deg2rad(pitch_deg), torch.deg2rad(yaw_deg)
    cp, sp, cy, sy = pitch.cos(), pitch.sin(), yaw.cos(), yaw.sin()
    horizontal = cy * rx + sy * ry
    return cp * horizontal + sp * rz, cy * ry - sy * rx, cp * rz - sp * horizontal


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
    rel = points - camera_position
    return torch.stack(camera_coordinates(rel[..., 0], rel[..., 1], rel[..., 2], pitch_deg, yaw_deg), dim=-1)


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


def frustum_contains(
    forward: torch.Tensor, left: torch.Tensor, up: torch.Tensor, tan_h: torch.Tensor, tan_v: torch.Tensor
) -> torch.Tensor:
    """Whether camera-frame points (as components) lie inside the viewing pyramid."""
    return (forward > _EPS) & (left.abs() <= tan_h * forward) & (up.abs() <= tan_v * forward)


def in_frustum(camera_coords: torch.Tensor, tan_h: torch.Tensor, tan_v: torch.Tensor) -> torch.Tensor:
    """Whether camera-frame points ``(*batch, 3)`` lie inside the (infinite) viewing pyramid."""
    return frustum_contains(*camera_coords.unbind(-1), tan_h, tan_v)


def batch_last_components(x: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Splits ``(B, *rest, C)`` into ``C`` contiguous ``(*rest, B)`` tensors (batch innermost).

    Elementwise torch kernels on CPU vectorise over the innermost dimension; with thousands
    of worlds that dimension should be the world batch, not a trailing ``xyz``.
    """
    return tuple(x.movedim(0, -1).movedim(-2, 0).contiguous().unbind(0))


def _safe_inverse(x: torch.Tensor) -> torch.Tensor:
    # 1/0 = inf is clamped to a huge finite value so that 0 * inv never makes NaN.
    return torch.reciprocal(x).clamp_(-1e12, 1e12)


def box_xy_interval(
    ox: torch.Tensor, oy: torch.Tensor, dx: torch.Tensor, dy: torch.Tensor,
    cx: torch.Tensor, cy: torch.Tensor, half_x: torch.Tensor, half_y: torch.Tensor,
    cos_yaw: torch.Tensor, sin_yaw: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Interval ``[t_in, t_out]`` where the ground projection of a ray is inside a box footprint.

    The ray is ``(ox, oy) + t (dx, dy)``; the footprint is centred at ``(cx, cy)`` with half
    sizes ``half_x, half_y`` in its own frame, rotated by ``yaw`` about the vertical axis.
    Components are separate tensors that broadcast, so callers can keep the large batch
    dimension innermost and contiguous (several times faster on CPU than a trailing ``xy``).
    The ray misses when ``t_in > t_out``.
    """
    rx, ry = ox - cx, oy - cy
    # Origin and direction in the box frame (rotated by -yaw).
    bx, by = cos_yaw * rx + sin_yaw * ry, cos_yaw * ry - sin_yaw * rx
    inv_x = _safe_inverse(cos_yaw * dx + sin_yaw * dy)
    inv_y = _safe_inverse(cos_yaw * dy - sin_yaw * dx)
    ax1, ax2 = (half_x - bx) * inv_x, (-half_x - bx) * inv_x
    ay1, ay2 = (half_y - by) * inv_y, (-half_y - by) * inv_y
    t_in = torch.maximum(torch.minimum(ax1, ax2), torch.minimum(ay1, ay2))
    t_out = torch.minimum(torch.maximum(ax1, ax2), torch.maximum(ay1, ay2))
    return t_in, t_out


def circle_xy_interval(
    ox: torch.Tensor, oy: torch.Tensor, dx: torch.Tensor, dy: torch.Tensor,
    cx: torch.Tensor, cy: torch.Tensor, radius: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Interval where the ground projection of a ray is inside a circle (a vertical cylinder).

    Same component convention as :func:`box_xy_interval`. A ray with no horizontal motion is
    inside for all ``t`` when it starts inside, else never.
    """
    rx, ry = ox - cx, oy - cy
    # The tiny floor on ``a`` makes a vertical ray's interval (-inf, inf)-like when it starts
    # inside and empty otherwise, without a branch (``torch.where`` is ~20x slower than
    # arithmetic on CPU).
    a = dx * dx + dy * dy + _TINY_SQUARED_LENGTH
    b = rx * dx + ry * dy
    c = rx * rx + ry * ry - radius * radius
    disc = b * b - a * c
    root = disc.clamp_min(0.0).sqrt()
    inv_a = torch.reciprocal(a)
    t_in = (-b - root) * inv_a
    t_out = (-b + root) * inv_a
    # A missed circle (disc < 0) gets t_in pushed past t_out.
    t_in = t_in + (-disc).clamp_min(0.0) * _MISS_PUSH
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
    xy_in, xy_out = box_xy_interval(origin[..., 0], origin[..., 1], direction[..., 0], direction[..., 1],
                                    center[..., 0], center[..., 1], half_size[..., 0], half_size[..., 1],
                                    yaw_rad.cos(), yaw_rad.sin())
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
    xy_in, xy_out = circle_xy_interval(origin[..., 0], origin[..., 1], direction[..., 0], direction[..., 1],
                                       center_xy[..., 0], center_xy[..., 1], radius)
    z_in, z_out = z_interval(origin[..., 2], direction[..., 2], z_range[..., 0], z_range[..., 1])
    return torch.maximum(xy_in, z_in), torch.minimum(xy_out, z_out)


def segment_blocked(t_in: torch.Tensor, t_out: torch.Tensor, margin: float = 1e-4) -> torch.Tensor:
    """Whether the segment ``t in (0, 1)`` overlaps the interval ``[t_in, t_out]``."""
    return (t_in <= t_out) & (t_out > margin) & (t_in < 1.0 - margin)

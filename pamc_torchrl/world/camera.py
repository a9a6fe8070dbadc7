"""Pinhole model of a camera of the network, in the conventions of ``world/geometry.py``.

The camera frame is ``forward, left, up`` (rerun's ``ViewCoordinates.FLU``); the image has
``u`` to the right and ``v`` down, with the principal point at the image centre. Zoom ``xi``
scales the focal length: ``tan(half_fov(xi)) = tan(half_fov(1)) / xi``, horizontal and vertical
set separately, exactly as :class:`~pamc_torchrl.envs.SapienTrackingEnv` renders (so pixels are
not square unless ``W / H = tan(fov_h) / tan(fov_v)``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from pamc_torchrl.world.geometry import camera_axes, tan_half_fov, to_camera_frame

__all__ = ["focal_lengths_px", "camera_rotation", "project_points", "pixel_directions"]


def focal_lengths_px(zoom: np.ndarray | float, resolution_hw: tuple[int, int], fov_h_deg: float,
                     fov_v_deg: float) -> np.ndarray:
    """Focal lengths ``(..., 2)`` = ``(f_x, f_y)`` in pixels.

    Args:
        zoom: zoom scales ``xi`` (any shape).
        resolution_hw: image ``(height, width)`` in pixels.
        fov_h_deg, fov_v_deg: half fields of view at zoom 1.

    Examples:
        >>> focal_lengths_px(np.array([1.0, 2.0]), (80, 80), 45.0, 30.0).round(1)
        array([[ 40. ,  69.3],
               [ 80. , 138.6]])
    """
    zoom = np.asarray(zoom, dtype=np.float64)
    tan_h, tan_v = tan_half_fov(zoom, fov_h_deg, fov_v_deg)
    height, width = resolution_hw
    return np.stack([width / 2 / tan_h, height / 2 / tan_v], axis=-1)


def camera_rotation(pitch_deg: np.ndarray, yaw_deg: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` rotations whose columns are the world ``forward, left, up`` axes.

    It maps camera-frame (FLU) coordinates to world coordinates: rerun's ``Transform3D(mat3x3=...)``.
    """
    forward, left, up = camera_axes(torch.as_tensor(np.asarray(pitch_deg, dtype=np.float64)),
                                    torch.as_tensor(np.asarray(yaw_deg, dtype=np.float64)))
    return torch.stack([forward, left, up], dim=-1).numpy()


def project_points(points_m: np.ndarray, pose: np.ndarray, resolution_hw: tuple[int, int], fov_h_deg: float,
                   fov_v_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates of world points in each camera.

    Args:
        points_m: ``(3,)`` or ``(N, 3)`` world points (broadcast against the cameras).
        pose: ``(N, 6)`` camera poses (``POSE_FIELDS``).
        resolution_hw: image ``(height, width)``.
        fov_h_deg, fov_v_deg: half fields of view at zoom 1.

    Returns:
        ``(N, 2)`` ``(u, v)`` pixel coordinates (``u`` right, ``v`` down, pixel centres at
        ``i + 0.5``) and ``(N,)`` bool "in front of the camera".
    """
    pose_t = torch.as_tensor(np.asarray(pose, dtype=np.float64))
    points_t = torch.as_tensor(np.asarray(points_m, dtype=np.float64)).expand(pose_t.shape[0], 3)
    fwd, left, up = to_camera_frame(points_t, pose_t[:, :3], pose_t[:, 3], pose_t[:, 4]).unbind(-1)
    focal = torch.as_tensor(focal_lengths_px(pose_t[:, 5].numpy(), resolution_hw, fov_h_deg, fov_v_deg))
    height, width = resolution_hw
    depth = fwd.clamp_min(1e-9)
    u = width / 2 - focal[:, 0] * left / depth
    v = height / 2 - focal[:, 1] * up / depth
    return torch.stack([u, v], dim=-1).numpy(), (fwd > 0).numpy()


def pixel_directions(pose: torch.Tensor, row: torch.Tensor, col: torch.Tensor, image_size: Sequence[int],
                     fov_h_deg: float, fov_v_deg: float) -> torch.Tensor:
    """``(*batch, N, 3)`` unit world directions from each camera through an image point: the inverse of
    :func:`project_points` (batched, in torch).

    Args:
        pose: ``(*batch, N, 6)`` camera poses (``POSE_FIELDS``: position, pitch, yaw, zoom).
        row, col: ``(*batch, N)`` image coordinates in pixels, from the top-left corner (``0.5`` is the first pixel's
            centre).
        image_size: ``(H, W)`` of the image.
        fov_h_deg, fov_v_deg: half fields of view at zoom 1.
    """
    height, width = (int(s) for s in image_size)
    tan_h, tan_v = tan_half_fov(pose[..., 5], fov_h_deg, fov_v_deg)
    forward, left, up = camera_axes(pose[..., 3], pose[..., 4])
    right_share = (2.0 * col / width - 1.0) * tan_h  # image right is the camera's -left
    down_share = (2.0 * row / height - 1.0) * tan_v
    direction = forward - right_share[..., None] * left - down_share[..., None] * up
    return direction / direction.norm(dim=-1, keepdim=True)

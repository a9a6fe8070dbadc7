"""What a world is like, as numbers: the factors a failure atlas plots error against.

:func:`world_factors` reads any :class:`~pamc_torchrl.world.Layout` (a generator's, a family's,
a user's map) and returns one value per world for each of :data:`FACTORS`: camera heights and
where they are mounted, how high the occluders are and how much they cover, overhead cover,
light, how much the person's clothes stand out, repetition. Nothing here knows which generator
drew the world, so a user's own map is described the same way.

:func:`body_visible_share` is the share of the person's body a camera sees (in its field of view
and not hidden), finer than the three points the simulator samples; the gate's recall is
reported by its bins (:data:`BODY_SHARE_BINS`).

:func:`perturb_layout` changes one factor of a layout (camera heights, light, clothes), which is
how ``recipes/find_failures.py`` sweeps around a user's map.

Examples:
    >>> import torch
    >>> from pamc_torchrl.world import get_scenario
    >>> layout = get_scenario("office").sample(4, 4, torch.Generator().manual_seed(0), torch.device("cpu"))
    >>> factors = world_factors(layout)
    >>> sorted(factors) == sorted(FACTORS)
    True
    >>> bool((factors["overhead_cover"] > 0.9).all())
    True
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch

from pamc_torchrl.validation import InvalidValueError, check_choice
from pamc_torchrl.world.geometry import batch_last_components, camera_coordinates, frustum_contains, tan_half_fov
from pamc_torchrl.world.scenarios import OVERHEAD_BOTTOM_M, Layout, obstacle_components, sightlines_blocked_components

__all__ = ["FACTORS", "BODY_SHARE_BINS", "BODY_SHARE_FRACTIONS", "PERTURBATIONS", "world_factors",
           "body_visible_share", "body_share_bin", "perturb_layout"]

FACTORS: dict[str, str] = {
    "camera_height_m": "mean height of the camera mounts (m)",
    "camera_height_spread_m": "highest minus lowest camera mount (m)",
    "interior_mount_share": "share of cameras mounted more than 1 m inside the walkable area (poles, columns)",
    "occluder_top_m": "median top of the obstacles that stand on the ground (m)",
    "mid_occluder_share": "share of ground obstacles whose top is 0.8-1.6 m (they hide the lower body)",
    "ground_cover": "share of the walkable area under a ground obstacle's footprint",
    "overhead_cover": "share of the walkable area under a ceiling, canopy or crown",
    "ceiling_height_m": "height of the lowest overhead obstacle's underside above the area (m; 0: none)",
    "sun": "sun (directional light) intensity, mean over RGB",
    "ambient": "ambient light, mean over RGB",
    "sun_elevation_deg": "the sun's elevation above the horizon (deg)",
    "clothing_contrast": "smallest mean |RGB| difference of shirt or trousers to the floor or (if any) walls",
    "person_height_m": "the person's height (m)",
    "repetition": "share of obstacles with an identical twin (same kind and size): rows of identical objects",
    "area_m2": "walkable area (m^2)",
}
"""Every factor :func:`world_factors` returns, with its meaning."""

BODY_SHARE_FRACTIONS: tuple[float, ...] = tuple((i + 0.5) / 10 for i in range(10))
"""Heights (fractions of the person's height) of the body points :func:`body_visible_share` tests."""
BODY_SHARE_BINS: tuple[tuple[str, float, float], ...] = (("<20%", 0.0, 0.2), ("20-50%", 0.2, 0.5),
                                                         (">50%", 0.5, 1.01))
"""The visible-share bins the gate's recall is reported in (``[low, high)``)."""

_GRID = 24
"""Grid points per side where cover shares are sampled."""
_MID_OCCLUDER_M = (0.8, 1.6)
_INTERIOR_M = 1.0
_TWIN_TOLERANCE = 0.01


def _valid_mean(value: torch.Tensor, valid: torch.Tensor, empty: float = 0.0) -> torch.Tensor:
    count = valid.sum(-1)
    return torch.where(count > 0, (value * valid).sum(-1) / count.clamp_min(1), torch.full_like(count, empty,
                                                                                                 dtype=value.dtype))


def _grid_points(bounds: torch.Tensor) -> torch.Tensor:
    """``(B, G*G, 2)`` cell centres of a ``G x G`` grid over each world's walkable area."""
    u = (torch.arange(_GRID, device=bounds.device, dtype=bounds.dtype) + 0.5) / _GRID
    gx = bounds[:, None, 0] + u[None] * (bounds[:, None, 1] - bounds[:, None, 0])  # (B, G)
    gy = bounds[:, None, 2] + u[None] * (bounds[:, None, 3] - bounds[:, None, 2])
    return torch.stack(torch.broadcast_tensors(gx[:, :, None], gy[:, None, :]), -1).reshape(len(bounds), -1, 2)


def _covered(layout: Layout, points: torch.Tensor, overhead: bool) -> torch.Tensor:
    """``(B, K)`` bool: the points lie under a ground obstacle's footprint (``overhead``: an overhead one's)."""
    px, py = points[..., 0][:, :, None], points[..., 1][:, :, None]  # (B, K, 1)
    c, s = layout.box_yaw_rad.cos()[:, None], layout.box_yaw_rad.sin()[:, None]  # (B, 1, Mb)
    rx, ry = px - layout.box_center_m[:, None, :, 0], py - layout.box_center_m[:, None, :, 1]
    half = layout.box_half_size_m[:, None]
    in_box = ((c * rx + s * ry).abs() <= half[..., 0]) & ((c * ry - s * rx).abs() <= half[..., 1])
    box_high = (layout.box_center_m[..., 2] - layout.box_half_size_m[..., 2] >= OVERHEAD_BOTTOM_M)[:, None]
    in_box &= layout.box_valid[:, None] & (box_high if overhead else ~box_high)
    d2 = (px - layout.cyl_center_m[:, None, :, 0]) ** 2 + (py - layout.cyl_center_m[:, None, :, 1]) ** 2
    in_cyl = d2 <= layout.cyl_radius_m[:, None] ** 2
    cyl_high = (layout.cyl_z_range_m[..., 0] >= OVERHEAD_BOTTOM_M)[:, None]
    in_cyl &= layout.cyl_valid[:, None] & (cyl_high if overhead else ~cyl_high)
    return in_box.any(-1) | in_cyl.any(-1)


@torch.no_grad()
def world_factors(layout: Layout) -> dict[str, torch.Tensor]:
    """One value per world for each factor of :data:`FACTORS`.

    Args:
        layout: a batch ``(B,)`` of worlds (any scenario's, a user's map's).

    Returns:
        factor name -> ``(B,)`` float tensor.
    """
    cams = layout.camera_position_m
    bounds = layout.bounds_xy_m
    B = cams.shape[0]
    inset = torch.stack([cams[..., 0] - bounds[:, None, 0], bounds[:, None, 1] - cams[..., 0],
                         cams[..., 1] - bounds[:, None, 2], bounds[:, None, 3] - cams[..., 1]], -1).amin(-1)

    box_bottom = layout.box_center_m[..., 2] - layout.box_half_size_m[..., 2]
    box_top = layout.box_center_m[..., 2] + layout.box_half_size_m[..., 2]
    cyl_bottom, cyl_top = layout.cyl_z_range_m[..., 0], layout.cyl_z_range_m[..., 1]
    ground = torch.cat([layout.box_valid & (box_bottom < OVERHEAD_BOTTOM_M),
                        layout.cyl_valid & (cyl_bottom < OVERHEAD_BOTTOM_M)], -1)
    high = torch.cat([layout.box_valid & (box_bottom >= OVERHEAD_BOTTOM_M),
                      layout.cyl_valid & (cyl_bottom >= OVERHEAD_BOTTOM_M)], -1)
    top = torch.cat([box_top, cyl_top], -1)
    bottom = torch.cat([box_bottom, cyl_bottom], -1)
    top_ground = torch.where(ground, top, torch.nan)
    occluder_top = top_ground.nanmedian(-1).values.nan_to_num(0.0)
    mid = ground & (top >= _MID_OCCLUDER_M[0]) & (top <= _MID_OCCLUDER_M[1])
    ceiling = torch.where(high, bottom, torch.inf).amin(-1)

    points = _grid_points(bounds)
    ground_cover = _covered(layout, points, overhead=False).float().mean(-1)
    overhead_cover = _covered(layout, points, overhead=True).float().mean(-1)

    shirt_trousers = layout.target_color  # (B, 2, 3)
    floor = (shirt_trousers - layout.ground_color[:, None]).abs().mean(-1)  # (B, 2)
    walls = (shirt_trousers - layout.wall_color[:, None]).abs().mean(-1)
    walled = (layout.wall_height_m > 0)[:, None]
    contrast = torch.where(walled, torch.minimum(floor, walls), floor).amin(-1)

    size = torch.cat([torch.cat([layout.box_half_size_m, layout.box_kind[..., None].float()], -1),
                      torch.cat([layout.cyl_radius_m[..., None], (cyl_top - cyl_bottom)[..., None],
                                 torch.zeros_like(cyl_top)[..., None], layout.cyl_kind[..., None].float() + 1e3], -1)],
                     1)  # (B, M, 4): half sizes and kind; cylinders apart from boxes
    valid = torch.cat([layout.box_valid, layout.cyl_valid], -1)
    close = ((size[:, :, None] - size[:, None]).abs() <= _TWIN_TOLERANCE * size[:, :, None].abs().clamp_min(1.0))
    twins = close.all(-1) & valid[:, :, None] & valid[:, None] & ~torch.eye(valid.shape[1], dtype=torch.bool,
                                                                                 device=valid.device)
    repetition = _valid_mean(twins.any(-1).float(), valid)

    sun_dir = layout.light_direction
    elevation = torch.rad2deg(torch.asin((-sun_dir[..., 2] / sun_dir.norm(dim=-1).clamp_min(1e-9)).clamp(-1, 1)))
    area = (bounds[:, 1] - bounds[:, 0]) * (bounds[:, 3] - bounds[:, 2])
    factors = {
        "camera_height_m": cams[..., 2].mean(-1),
        "camera_height_spread_m": cams[..., 2].amax(-1) - cams[..., 2].amin(-1),
        "interior_mount_share": (inset > _INTERIOR_M).float().mean(-1),
        "occluder_top_m": occluder_top,
        "mid_occluder_share": _valid_mean(mid.float(), ground),
        "ground_cover": ground_cover,
        "overhead_cover": overhead_cover,
        "ceiling_height_m": torch.where(torch.isfinite(ceiling), ceiling, torch.zeros_like(ceiling)),
        "sun": layout.light_color.mean(-1),
        "ambient": layout.ambient_light.mean(-1),
        "sun_elevation_deg": elevation,
        "clothing_contrast": contrast,
        "person_height_m": layout.target_height_m,
        "repetition": repetition,
        "area_m2": area,
    }
    assert set(factors) == set(FACTORS) and all(v.shape == (B,) for v in factors.values())
    return {k: v.float() for k, v in factors.items()}


@torch.no_grad()
def body_visible_share(layout: Layout, pose: torch.Tensor, target_xy_m: torch.Tensor, *, fov_h_deg: float,
                       fov_v_deg: float, fractions: Sequence[float] = BODY_SHARE_FRACTIONS) -> torch.Tensor:
    """``(B, N)`` share of the person's body each camera sees: points at ``fractions`` of its height
    inside the field of view and not hidden by an obstacle.

    Args:
        layout: the worlds, batch ``(B,)``.
        pose: ``(B, N, 6)`` camera poses (``("agents", "pose")``: x, y, z, pitch, yaw, zoom).
        target_xy_m: ``(B, 2)`` or ``(B, 3)`` the person's feet position.
        fov_h_deg, fov_v_deg: half fields of view at zoom 1 (``WorldConfig.rig``).
        fractions: heights of the tested points, as fractions of the person's height.
    """
    cx, cy, cz = batch_last_components(pose[..., :3])  # (N, B)
    pitch, yaw, zoom = batch_last_components(pose[..., 3:6])
    heights = torch.as_tensor(fractions, dtype=pose.dtype, device=pose.device)[:, None] * layout.target_height_m
    tx, ty = target_xy_m[:, 0], target_xy_m[:, 1]
    rx, ry = tx - cx, ty - cy
    rz = heights - cz[:, None]  # (N, S, B)
    forward, left, up = camera_coordinates(rx[:, None], ry[:, None], rz, pitch[:, None], yaw[:, None])
    tan_h, tan_v = tan_half_fov(zoom, fov_h_deg, fov_v_deg)
    inside = frustum_contains(forward, left, up, tan_h[:, None], tan_v[:, None])
    blocked = sightlines_blocked_components(obstacle_components(layout), cx, cy, cz, tx, ty, rz)
    return (inside & ~blocked).float().mean(1).T


def body_share_bin(share: torch.Tensor) -> torch.Tensor:
    """``share``'s bin index in :data:`BODY_SHARE_BINS` (same shape, int64)."""
    edges = torch.tensor([low for _, low, _ in BODY_SHARE_BINS[1:]], dtype=share.dtype, device=share.device)
    return torch.bucketize(share, edges, right=True)


PERTURBATIONS: dict[str, str] = {
    "camera_height_scale": "every camera mount's height times the value (kept >= 1 m and below any ceiling)",
    "light_scale": "sun and ambient light times the value",
    "sun_elevation_deg": "the sun's elevation set to the value (deg; its azimuth kept)",
    "clothing_contrast": "the person's clothes moved toward the floor's colour: 0 = the floor's colour, "
                         "1 = unchanged",
    "person_height_m": "the person's height set to the value (m)",
}
"""What :func:`perturb_layout` can change, with the meaning of its value."""


def perturb_layout(layout: Layout, factor: str, value: float) -> Layout:
    """A copy of ``layout`` with one factor of :data:`PERTURBATIONS` changed (every world alike).

    Args:
        layout: the worlds (e.g. a user's map, ``MapSpec.layout(...)``).
        factor: a key of :data:`PERTURBATIONS`.
        value: the factor's value (its meaning in :data:`PERTURBATIONS`).

    Raises:
        InvalidValueError: an unknown factor, or a value out of its range.
    """
    check_choice("factor", factor, tuple(PERTURBATIONS))
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise InvalidValueError(f"perturb_layout: value={value!r} for factor={factor!r} must be a finite number")
    out = layout.clone()
    if factor == "camera_height_scale":
        if value <= 0:
            raise InvalidValueError(f"camera_height_scale={value} must be > 0")
        box_bottom = out.box_center_m[..., 2] - out.box_half_size_m[..., 2]
        overhead = out.box_valid & (box_bottom >= OVERHEAD_BOTTOM_M)
        lid = torch.where(overhead, box_bottom, torch.inf).amin(-1)  # a ceiling caps the mounts
        walls = torch.where(out.wall_height_m > 0, out.wall_height_m, torch.inf)
        top = torch.minimum(lid - 0.15, walls - 0.2)[:, None]
        z = (out.camera_position_m[..., 2] * value).clamp_min(1.0)
        out.camera_position_m = torch.cat([out.camera_position_m[..., :2], torch.minimum(z, top)[..., None]], -1)
    elif factor == "light_scale":
        if value < 0:
            raise InvalidValueError(f"light_scale={value} must be >= 0")
        out.light_color = out.light_color * value
        out.ambient_light = out.ambient_light * value
    elif factor == "sun_elevation_deg":
        if not 0 < value <= 90:
            raise InvalidValueError(f"sun_elevation_deg={value} must be in (0, 90]")
        d = out.light_direction
        azimuth = torch.atan2(d[..., 1], d[..., 0])
        el = math.radians(value)
        out.light_direction = torch.stack([math.cos(el) * azimuth.cos(), math.cos(el) * azimuth.sin(),
                                           torch.full_like(azimuth, -math.sin(el))], -1)
    elif factor == "clothing_contrast":
        if not 0 <= value <= 1:
            raise InvalidValueError(f"clothing_contrast={value} must be in [0, 1]")
        floor = out.ground_color[:, None]
        out.target_color = floor + value * (out.target_color - floor)
    elif factor == "person_height_m":
        if not 0.5 <= value <= 2.5:
            raise InvalidValueError(f"person_height_m={value} must be in [0.5, 2.5]")
        out.target_height_m = torch.full_like(out.target_height_m, float(value))
    return out

"""Scenarios: where the obstacles, cameras and routes are, and how the world looks.

A scenario turns a random generator into a batched :class:`Layout` (one row per world).
Both renderers read the same layout: :class:`~pamc_torchrl.envs.PoseTrackingEnv` uses its
geometry only, :class:`~pamc_torchrl.envs.SapienTrackingEnv` also its appearance fields.

* ``random_room`` (training): a room (walled, or open under the sky) whose size, obstacles
  (boxes and pillars of random shape, size and place), camera mounts, textures, light and
  target appearance are re-drawn at every reset. The target walks between random waypoints at random speeds.
* ``garden`` (held-out test map): grass, trees (trunk + canopy), fences, big stones and
  bushes; strong light; the target walks a fixed loop.
* ``urban_city`` (held-out test map): a city block with buildings, a street loop, street
  trees, benches, lamps and parked cars; cameras on poles around the block.

The test maps never change between resets, only the target's starting point along its
route. They are built with the public map API (:mod:`pamc_torchrl.world.maps`), as your own
maps can be; any scenario registers with :func:`register_scenario`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, NamedTuple

import torch
from tensordict import tensorclass

from pamc_torchrl.validation import InvalidTypeError, InvalidValueError
from pamc_torchrl.world.looks import GROUND_KINDS, KIND, OBSTACLE_KINDS, TEXTURE_PATTERNS, LightSchedule
from pamc_torchrl.world.geometry import (
    batch_last_components,
    box_xy_interval,
    circle_xy_interval,
    segment_blocked,
    z_interval,
)

__all__ = [
    "OBSTACLE_KINDS",
    "GROUND_KINDS",
    "Layout",
    "Scenario",
    "SCENARIOS",
    "register_scenario",
    "footprint_clear",
    "perimeter_points",
    "KIND",
    "TEXTURE_PATTERNS",
    "segments_blocked",
    "sightlines_blocked",
    "sightlines_blocked_batch_last",
    "sightlines_blocked_components",
    "obstacle_components",
    "ObstacleComponents",
]

# Kinds and patterns live in pamc_torchrl.world.looks (open registries); re-exported here.
@tensorclass
class Layout:
    """Batched static description of each world, shape ``(B,)``.

    Unused obstacle slots have ``*_valid == False`` and a zero-size shape far away and far
    below the ground, so geometry code never needs the mask; renderers use it to skip them.
    """

    bounds_xy_m: torch.Tensor
    """``(B, 4)`` walkable area ``x_min, x_max, y_min, y_max``."""
    wall_height_m: torch.Tensor
    """``(B,)`` height of the enclosing walls (0: open map)."""
    camera_position_m: torch.Tensor
    """``(B, N, 3)`` camera mounts."""
    camera_aim_deg: torch.Tensor
    """``(B, N, 2)`` pitch and yaw each camera starts an episode with, where ``camera_aim_given``."""
    camera_aim_given: torch.Tensor
    """``(B, N)`` bool; ``False``: the camera starts aimed at the person (with the world's initial
    noise), as on every built-in map."""
    box_center_m: torch.Tensor
    """``(B, Mb, 3)``."""
    box_half_size_m: torch.Tensor
    """``(B, Mb, 3)``."""
    box_yaw_rad: torch.Tensor
    """``(B, Mb)`` rotation about the vertical axis."""
    box_kind: torch.Tensor
    """``(B, Mb)`` index into :data:`OBSTACLE_KINDS`."""
    box_valid: torch.Tensor
    """``(B, Mb)`` bool."""
    cyl_center_m: torch.Tensor
    """``(B, Mc, 2)`` axis position."""
    cyl_radius_m: torch.Tensor
    """``(B, Mc)``."""
    cyl_z_range_m: torch.Tensor
    """``(B, Mc, 2)`` bottom and top."""
    cyl_kind: torch.Tensor
    """``(B, Mc)`` index into :data:`OBSTACLE_KINDS`."""
    cyl_valid: torch.Tensor
    """``(B, Mc)`` bool."""
    route_xy_m: torch.Tensor
    """``(B, K, 2)`` closed route of the target (test maps); ``K = 0`` for random waypoints."""
    ground_kind: torch.Tensor
    """``(B,)`` index into :data:`GROUND_KINDS`."""
    ground_color: torch.Tensor
    """``(B, 3)`` RGB in [0, 1]."""
    ground_texture: torch.Tensor
    """``(B,)`` index into :data:`TEXTURE_PATTERNS`."""
    wall_color: torch.Tensor
    """``(B, 3)``."""
    wall_texture: torch.Tensor
    """``(B,)``."""
    box_color: torch.Tensor
    """``(B, Mb, 3)``."""
    box_texture: torch.Tensor
    """``(B, Mb)``."""
    cyl_color: torch.Tensor
    """``(B, Mc, 3)``."""
    cyl_texture: torch.Tensor
    """``(B, Mc)``."""
    texture_seed: torch.Tensor
    """``(B,)`` int64 seed for procedural texture images."""
    box_texture_seed: torch.Tensor
    """``(B, Mb)`` int64 seed of each box's texture image; -1: drawn from ``texture_seed``."""
    cyl_texture_seed: torch.Tensor
    """``(B, Mc)`` int64, as ``box_texture_seed``."""
    light_direction: torch.Tensor
    """``(B, 3)`` unit vector the sun light travels along (pointing down)."""
    light_color: torch.Tensor
    """``(B, 3)`` RGB intensity of the directional light."""
    ambient_light: torch.Tensor
    """``(B, 3)`` RGB ambient intensity."""
    target_color: torch.Tensor
    """``(B, 2, 3)`` shirt and trousers colours."""
    target_height_m: torch.Tensor
    """``(B,)`` standing height of the person."""

    @property
    def num_cameras(self) -> int:
        return self.camera_position_m.shape[-2]


_FAR_BELOW_M = -1e3


def _rand(gen: torch.Generator, shape, low, high, device) -> torch.Tensor:
    return low + (high - low) * torch.rand(shape, generator=gen, device=device)


OVERHEAD_BOTTOM_M = 2.0
"""An obstacle whose bottom is this high or higher hangs overhead (a tree's crown, a ceiling, a canopy):
the person walks under it, and plans draw it see-through."""


def footprint_clear(layout: Layout, xy: torch.Tensor, margin_m: float,
                    max_height_m: float = OVERHEAD_BOTTOM_M) -> torch.Tensor:
    """Whether ground points are outside every obstacle footprint (inflated by ``margin_m``).

    Obstacles whose bottom is above ``max_height_m`` (tree canopies) do not block walking.
    Unused obstacle slots sit far away, so they never count.

    Args:
        layout: the worlds, batch ``(B,)``.
        xy: ``(B, K, 2)`` candidate points.
        margin_m: clearance around obstacles.

    Returns:
        ``(B, K)`` bool.
    """
    px, py = (c[:, None] for c in batch_last_components(xy))  # (K, 1, B)
    bcx, bcy, bcz = batch_last_components(layout.box_center_m)  # (Mb, B)
    bhx, bhy, bhz = batch_last_components(layout.box_half_size_m)
    yaw = layout.box_yaw_rad.T.contiguous()
    c, s = yaw.cos(), yaw.sin()
    rx, ry = px - bcx, py - bcy  # (K, Mb, B)
    # Positive inside the inflated footprint; high obstacles are pushed far negative.
    box_in = torch.minimum(bhx + margin_m - (c * rx + s * ry).abs(), bhy + margin_m - (c * ry - s * rx).abs())
    box_in = box_in - (bcz - bhz >= max_height_m).float() * _FAR_PUSH_M
    ccx, ccy = batch_last_components(layout.cyl_center_m)  # (Mc, B)
    radius = layout.cyl_radius_m.T + margin_m
    cyl_in = radius * radius - (px - ccx) ** 2 - (py - ccy) ** 2
    cyl_in = cyl_in - (layout.cyl_z_range_m[..., 0].T >= max_height_m).float() * _FAR_PUSH_M
    inside = torch.maximum(_slot_amax(box_in, 1), _slot_amax(cyl_in, 1))
    return (inside <= 0).T


_FAR_PUSH_M = 1e6


def _slot_amax(values: torch.Tensor, dim: int) -> torch.Tensor:
    """``values.amax(dim)`` over obstacle slots, ``-inf`` where there are none.

    A map may have no boxes or no cylinders (or neither): its layout then has zero slots of
    that shape, and no obstacle of it can contain or block anything.

    Args:
        values: a "positive inside" score per slot along ``dim``.
        dim: the slot dimension.

    Returns:
        ``values`` reduced over ``dim``.
    """
    if values.shape[dim] == 0:
        shape = values.shape[:dim] + values.shape[dim + 1:]
        return values.new_full(shape, -math.inf)
    return values.amax(dim)


def perimeter_points(bounds: torch.Tensor, fractions: torch.Tensor, inset_m: float) -> torch.Tensor:
    """Points at arc-length ``fractions`` (in [0, 1)) along each rectangle's perimeter, counter-clockwise
    from the ``(x_min, y_min)`` corner.

    Args:
        bounds: ``(B, 4)`` rectangles ``x_min, x_max, y_min, y_max``.
        fractions: ``(B, N)``.
        inset_m: distance of the points inside the rectangle's edges.

    Returns:
        ``(B, N, 2)``.

    Examples:
        >>> perimeter_points(torch.tensor([[0.0, 4.0, 0.0, 2.0]]), torch.tensor([[0.0, 0.5]]), 0.0)
        tensor([[[0., 0.],
                 [4., 2.]]])
    """
    x0 = bounds[:, 0:1] + inset_m
    x1 = bounds[:, 1:2] - inset_m
    y0 = bounds[:, 2:3] + inset_m
    y1 = bounds[:, 3:4] - inset_m
    w, h = x1 - x0, y1 - y0
    s = torch.remainder(fractions, 1.0) * 2 * (w + h)
    # Walk counter-clockwise: bottom edge, right edge, top edge, left edge.
    x = torch.where(s < w, x0 + s, torch.where(s < w + h, x1, torch.where(s < 2 * w + h, x1 - (s - w - h), x0)))
    y = torch.where(s < w, y0, torch.where(s < w + h, y0 + (s - w), torch.where(s < 2 * w + h, y1, y1 - (s - 2 * w - h))))
    return torch.stack([x, y], dim=-1)


@dataclass(frozen=True)
class Scenario:
    """A named map.

    Attributes:
        name: registry name.
        training: whether the map is randomised per episode (``random_room``) or fixed.
        sample: ``(num_envs, num_cameras, generator, device) -> Layout``.
        description: one line for docs and error messages.
    """

    name: str
    training: bool
    sample: Callable[[int, int, torch.Generator, torch.device], Layout]
    description: str = ""
    light_schedule: LightSchedule | None = None
    """How the light changes over an episode (``None``: constant); the SAPIEN env reads it."""
    route_clearance_m: float = 0.5
    """The clearance the target's route keeps from obstacle footprints (checked by
    :func:`~pamc_torchrl.world.maps.check_scenario`)."""
    num_cameras: tuple[int, ...] | None = None
    """The camera counts the map has mounts for (``None``: any ``N >= 2``)."""


SCENARIOS: dict[str, Scenario] = {}

def register_scenario(scenario: Scenario, *, replace: bool = False) -> Scenario:
    """Adds a scenario to :data:`SCENARIOS`.

    Args:
        scenario: the scenario.
        replace: replace a registered scenario of the same name (while developing a map);
            otherwise a name clash is an error.
    """
    if not isinstance(scenario, Scenario):
        raise InvalidTypeError(f"register_scenario takes a Scenario, got {type(scenario).__name__} (a MapSpec "
                               "registers itself with spec.register())")
    if scenario.name in SCENARIOS and not replace:
        raise InvalidValueError(f"scenario {scenario.name!r} is already registered; pass replace=True to replace it")
    SCENARIOS[scenario.name] = scenario
    return scenario


# --------------------------------------------------------------------------- random_room

ROOM_SIZE_M = ((12.0, 40.0), (10.0, 36.0))
"""Ranges of the room's length and width. Drawn log-uniformly, so that small rooms stay as
frequent as in the first releases (12-18 x 10-16 m) while large ones reach the test maps' size
(garden 28 x 22 m, urban_city 36 x 36 m) and the person appears as small as it does there."""
ROOM_WALL_HEIGHT_M = (4.0, 8.0)
ROOM_OPEN_PROBABILITY = 0.35
"""Share of rooms without walls: open ground under the sky, as on the test maps."""
ROOM_CAMERA_HEIGHT_M = (2.0, 6.0)
"""Camera mounts; in walled rooms each stays at least ``ROOM_CAMERA_BELOW_WALL_M`` below the walls."""
ROOM_CAMERA_BELOW_WALL_M = 0.5
ROOM_MAX_BOXES = 6
ROOM_MAX_PILLARS = 4
ROOM_PILLAR_RADIUS_M = (0.05, 0.8)
"""Log-uniform: from thin poles (which look like a far person's outline) to thick columns."""
ROOM_PILLAR_TOP_M = (1.0, 6.0)
ROOM_BOX_HALF_SIZE_M = ((0.25, 2.5), (0.4, 2.5))
"""Half extents of the boxes: horizontal (each axis), vertical. Large ones hide the person the
way buildings and big stones do; drawn log-uniformly (most boxes stay small)."""
ROOM_OBSTACLE_CLEARANCE_M = 1.5
"""Obstacles keep this far from the walls, so cameras are never boxed in."""


def _log_rand(gen: torch.Generator, shape, low: float, high: float, device) -> torch.Tensor:
    return torch.exp(_rand(gen, shape, math.log(low), math.log(high), device))


def _sample_random_room(num_envs: int, num_cameras: int, gen: torch.Generator, device: torch.device) -> Layout:
    B, N, Mb, Mc = num_envs, num_cameras, ROOM_MAX_BOXES, ROOM_MAX_PILLARS
    size_x = _log_rand(gen, (B,), *ROOM_SIZE_M[0], device)
    size_y = _log_rand(gen, (B,), *ROOM_SIZE_M[1], device)
    bounds = torch.stack([-size_x / 2, size_x / 2, -size_y / 2, size_y / 2], dim=-1)
    walled = torch.rand((B,), generator=gen, device=device) >= ROOM_OPEN_PROBABILITY
    wall_height = torch.where(walled, _rand(gen, (B,), *ROOM_WALL_HEIGHT_M, device), torch.zeros(B, device=device))

    # Cameras: stratified along the walls, so they surround the room in counter-clockwise order.
    frac = (torch.arange(N, device=device)[None] + _rand(gen, (B, N), 0.15, 0.85, device)) / N
    frac = frac + _rand(gen, (B, 1), 0.0, 1.0, device)
    cam_xy = perimeter_points(bounds, frac, inset_m=0.3)
    cam_top = torch.where(walled, wall_height - ROOM_CAMERA_BELOW_WALL_M, torch.full_like(wall_height, math.inf))
    cam_top = cam_top.clamp(max=ROOM_CAMERA_HEIGHT_M[1])[:, None, None]
    cam_z = ROOM_CAMERA_HEIGHT_M[0] + _rand(gen, (B, N, 1), 0.0, 1.0, device) * (cam_top - ROOM_CAMERA_HEIGHT_M[0])
    cameras = torch.cat([cam_xy, cam_z], dim=-1)

    def inside(shape):
        u = torch.rand((*shape, 2), generator=gen, device=device)
        lo = bounds[:, None, [0, 2]] + ROOM_OBSTACLE_CLEARANCE_M
        hi = bounds[:, None, [1, 3]] - ROOM_OBSTACLE_CLEARANCE_M
        return lo + u * (hi - lo)

    n_box = torch.randint(2, Mb + 1, (B, 1), generator=gen, device=device)
    box_valid = torch.arange(Mb, device=device)[None] < n_box
    (h_lo, h_hi), (v_lo, v_hi) = ROOM_BOX_HALF_SIZE_M
    box_half = torch.stack(
        [_log_rand(gen, (B, Mb), h_lo, h_hi, device), _log_rand(gen, (B, Mb), h_lo, h_hi, device),
         _log_rand(gen, (B, Mb), v_lo, v_hi, device)], dim=-1)
    box_xy = inside((B, Mb))
    box_center = torch.cat([box_xy, box_half[..., 2:3]], dim=-1)
    box_center = torch.where(box_valid[..., None], box_center, torch.full_like(box_center, _FAR_BELOW_M))
    box_half = torch.where(box_valid[..., None], box_half, torch.zeros_like(box_half))
    box_yaw = _rand(gen, (B, Mb), 0.0, math.pi, device)

    n_cyl = torch.randint(1, Mc + 1, (B, 1), generator=gen, device=device)
    cyl_valid = torch.arange(Mc, device=device)[None] < n_cyl
    cyl_xy = torch.where(cyl_valid[..., None], inside((B, Mc)), torch.full((B, Mc, 2), _FAR_BELOW_M, device=device))
    cyl_r = torch.where(cyl_valid, _log_rand(gen, (B, Mc), *ROOM_PILLAR_RADIUS_M, device),
                        torch.zeros(B, Mc, device=device))
    cyl_top = _rand(gen, (B, Mc), *ROOM_PILLAR_TOP_M, device)
    cyl_z = torch.stack([torch.zeros_like(cyl_top), cyl_top], dim=-1)
    cyl_z = torch.where(cyl_valid[..., None], cyl_z, torch.full_like(cyl_z, _FAR_BELOW_M))

    n_tex = len(TEXTURE_PATTERNS)
    sun = torch.stack([_rand(gen, (B,), -1.0, 1.0, device), _rand(gen, (B,), -1.0, 1.0, device),
                       _rand(gen, (B,), -3.0, -1.0, device)], dim=-1)
    return Layout(
        bounds_xy_m=bounds,
        wall_height_m=wall_height,
        camera_position_m=cameras,
        camera_aim_deg=torch.zeros(B, N, 2, device=device),
        camera_aim_given=torch.zeros(B, N, dtype=torch.bool, device=device),
        box_center_m=box_center, box_half_size_m=box_half, box_yaw_rad=box_yaw,
        box_kind=torch.full((B, Mb), KIND["block"], dtype=torch.long, device=device), box_valid=box_valid,
        cyl_center_m=cyl_xy, cyl_radius_m=cyl_r, cyl_z_range_m=cyl_z,
        cyl_kind=torch.full((B, Mc), KIND["pillar"], dtype=torch.long, device=device), cyl_valid=cyl_valid,
        route_xy_m=torch.zeros(B, 0, 2, device=device),
        ground_kind=torch.full((B,), GROUND_KINDS.index("room"), dtype=torch.long, device=device),
        ground_color=_rand(gen, (B, 3), 0.15, 0.9, device),
        ground_texture=torch.randint(0, n_tex, (B,), generator=gen, device=device),
        wall_color=_rand(gen, (B, 3), 0.15, 0.9, device),
        wall_texture=torch.randint(0, n_tex, (B,), generator=gen, device=device),
        box_color=_rand(gen, (B, Mb, 3), 0.05, 0.95, device),
        box_texture=torch.randint(0, n_tex, (B, Mb), generator=gen, device=device),
        cyl_color=_rand(gen, (B, Mc, 3), 0.05, 0.95, device),
        cyl_texture=torch.randint(0, n_tex, (B, Mc), generator=gen, device=device),
        texture_seed=torch.randint(0, 2**31 - 1, (B,), generator=gen, device=device),
        box_texture_seed=torch.full((B, Mb), -1, dtype=torch.long, device=device),
        cyl_texture_seed=torch.full((B, Mc), -1, dtype=torch.long, device=device),
        light_direction=sun / sun.norm(dim=-1, keepdim=True),
        light_color=_rand(gen, (B, 1), 0.6, 3.0, device) * _rand(gen, (B, 3), 0.7, 1.0, device),
        ambient_light=_rand(gen, (B, 1), 0.1, 0.6, device).expand(B, 3).clone(),
        target_color=_rand(gen, (B, 2, 3), 0.0, 1.0, device),
        target_height_m=_rand(gen, (B,), 1.55, 1.95, device),
        batch_size=[B],
        device=device,
    )


register_scenario(Scenario("random_room", True, _sample_random_room,
                           "training room, randomised layout, textures, light and target every episode"))
# garden and urban_city are built with the public map API: pamc_torchrl/world/fixed_maps.py


class ObstacleComponents(NamedTuple):
    """A layout's obstacles as batch-innermost tensors (the sight-line kernel's input).

    Box fields are ``(Mb, B)``, cylinder fields ``(Mc, B)``, the height ranges ``(Mb + Mc, B)``
    (boxes first). Built by :func:`obstacle_components`; plain tensors only, so a kernel that
    reads them can be handed to ``torch.compile``.
    """

    box_cx: torch.Tensor
    box_cy: torch.Tensor
    box_half_x: torch.Tensor
    box_half_y: torch.Tensor
    box_cos_yaw: torch.Tensor
    box_sin_yaw: torch.Tensor
    cyl_cx: torch.Tensor
    cyl_cy: torch.Tensor
    cyl_radius: torch.Tensor
    z_low: torch.Tensor
    z_high: torch.Tensor


def obstacle_components(layout: Layout) -> ObstacleComponents:
    """The obstacles of ``layout`` (batch ``(B,)``) with the world batch innermost."""
    bcx, bcy, _ = batch_last_components(layout.box_center_m)
    bhx, bhy, _ = batch_last_components(layout.box_half_size_m)
    yaw = layout.box_yaw_rad.T.contiguous()
    ccx, ccy = batch_last_components(layout.cyl_center_m)
    z_low, z_high = _z_ranges(layout)
    return ObstacleComponents(bcx, bcy, bhx, bhy, yaw.cos(), yaw.sin(), ccx, ccy,
                              layout.cyl_radius_m.T.contiguous(), z_low, z_high)


def _xy_intervals(o: ObstacleComponents, ox: torch.Tensor, oy: torch.Tensor, dx: torch.Tensor, dy: torch.Tensor,
                  inflate_m: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Footprint intervals of rays in every obstacle, batch innermost.

    Args:
        o: the obstacles of a batch ``(B,)`` of layouts.
        ox, oy, dx, dy: ray origins and directions, ``(R, 1, B)``.
        inflate_m: grows every obstacle horizontally by this much.

    Returns:
        ``(R, Mb + Mc, B)`` ``t_in`` and ``t_out``.
    """
    b_in, b_out = box_xy_interval(ox, oy, dx, dy, o.box_cx, o.box_cy, o.box_half_x + inflate_m,
                                  o.box_half_y + inflate_m, o.box_cos_yaw, o.box_sin_yaw)
    c_in, c_out = circle_xy_interval(ox, oy, dx, dy, o.cyl_cx, o.cyl_cy, o.cyl_radius + inflate_m)
    return torch.cat([b_in, c_in], dim=1), torch.cat([b_out, c_out], dim=1)


def _z_ranges(layout: Layout) -> tuple[torch.Tensor, torch.Tensor]:
    """Bottom and top of every obstacle, ``(Mb + Mc, B)`` each."""
    c, h = layout.box_center_m[..., 2], layout.box_half_size_m[..., 2]
    low = torch.cat([c - h, layout.cyl_z_range_m[..., 0]], dim=1)
    high = torch.cat([c + h, layout.cyl_z_range_m[..., 1]], dim=1)
    return low.T.contiguous(), high.T.contiguous()


_SEGMENT_MARGIN = 1e-4
"""Contacts this close (in segment fraction) to either end point do not block."""
_EMPTY_PUSH = 1e12


def segments_blocked(layout: Layout, start: torch.Tensor, end: torch.Tensor, inflate_m: float = 0.0) -> torch.Tensor:
    """Whether straight segments hit any obstacle of their world.

    Used for walkable paths (with ``inflate_m`` set to the body's clearance) and as the
    general reference for :func:`sightlines_blocked`.

    Args:
        layout: batch ``(B,)``.
        start, end: ``(B, R, 3)`` segment end points.
        inflate_m: grows every obstacle horizontally by this much.

    Returns:
        ``(B, R)`` bool.
    """
    ox, oy, oz = (c[:, None] for c in batch_last_components(start))  # (R, 1, B)
    dx, dy, dz = (c[:, None] for c in batch_last_components(end - start))
    o = obstacle_components(layout)
    xy_in, xy_out = _xy_intervals(o, ox, oy, dx, dy, inflate_m)
    z_in, z_out = z_interval(oz, dz, o.z_low, o.z_high)
    blocked = segment_blocked(torch.maximum(xy_in, z_in), torch.minimum(xy_out, z_out), _SEGMENT_MARGIN)
    return blocked.any(1).T


def sightlines_blocked(layout: Layout, camera_m: torch.Tensor, points_m: torch.Tensor) -> torch.Tensor:
    """Whether the lines of sight from every camera to every body point hit an obstacle.

    The body points lie on one vertical axis, so the work is done per camera and obstacle:
    the footprint interval ``[t_lo, t_hi]`` of the sight line, then the band of point heights
    ``h`` whose line ``z(t) = z_cam + t (h - z_cam)`` meets the obstacle's height range
    ``[z0, z1]`` for some ``t`` in that interval. Each point then only needs a band test.
    Same results as :func:`segments_blocked` on the same segments, at a fraction of the cost.

    Args:
        layout: batch ``(B,)``.
        camera_m: ``(B, N, 3)``.
        points_m: ``(B, S, 3)`` points sharing their ``x, y``.

    Returns:
        ``(B, N, S)`` bool.
    """
    cx, cy, cz = batch_last_components(camera_m)  # (N, B)
    rz = points_m[..., 2].T.contiguous()[None] - cz[:, None]  # (N, S, B)
    return sightlines_blocked_batch_last(layout, cx, cy, cz, points_m[:, 0, 0], points_m[:, 0, 1], rz).permute(2, 0, 1)


def sightlines_blocked_batch_last(layout: Layout, cx: torch.Tensor, cy: torch.Tensor, cz: torch.Tensor,
                                  tx: torch.Tensor, ty: torch.Tensor, rz: torch.Tensor) -> torch.Tensor:
    """:func:`sightlines_blocked` on batch-innermost components.

    Args:
        layout: batch ``(B,)``.
        cx, cy, cz: ``(N, B)`` camera centres.
        tx, ty: ``(B,)`` the body axis.
        rz: ``(N, S, B)`` heights of the body points relative to each camera.

    Returns:
        ``(N, S, B)`` bool.
    """
    return sightlines_blocked_components(obstacle_components(layout), cx, cy, cz, tx, ty, rz)


def sightlines_blocked_components(obstacles: ObstacleComponents, cx: torch.Tensor, cy: torch.Tensor,
                                  cz: torch.Tensor, tx: torch.Tensor, ty: torch.Tensor,
                                  rz: torch.Tensor) -> torch.Tensor:
    """The sight-line test on tensors only (the simulator's hot path; ``torch.compile``-able).

    Same arguments as :func:`sightlines_blocked_batch_last`, with the layout already turned into
    :class:`ObstacleComponents`.
    """
    o = obstacles
    cx, cy, cz = cx[:, None], cy[:, None], cz[:, None]  # (N, 1, B)
    xy_in, xy_out = _xy_intervals(o, cx, cy, tx - cx, ty - cy, 0.0)  # (N, M, B)
    t_lo = xy_in.clamp_min(_SEGMENT_MARGIN)
    t_hi = xy_out.clamp_max(1.0 - _SEGMENT_MARGIN)
    below, above = o.z_low - cz, o.z_high - cz  # obstacle bottom/top relative to the camera, (N, M, B)
    # For t in [t_lo, t_hi]: (h - z_cam) in [below / t, above / t]; the union over t is one
    # band, and min/max pick its ends whatever the signs. Branch-free and reduced with amax
    # on floats: torch.where and bool any are many times slower on CPU.
    inv_lo, inv_hi = 1.0 / t_lo, 1.0 / t_hi.clamp_min(_SEGMENT_MARGIN)
    band_low = torch.minimum(below * inv_hi, below * inv_lo)
    band_high = torch.maximum(above * inv_lo, above * inv_hi)
    band_high = band_high - (t_lo - t_hi).clamp_min(0.0) * _EMPTY_PUSH  # empty footprint interval
    h = rz[:, :, None]  # (N, S, 1, B)
    inside = torch.minimum(h - band_low[:, None], band_high[:, None] - h)  # >= 0 inside the band
    return _slot_amax(inside, 2) >= 0  # a layout without obstacles blocks nothing

"""Target motion: a walking person, batched over worlds.

* Training maps (no route): the person walks straight to a random waypoint at a random
  speed; waypoints are drawn so that the straight path avoids every obstacle and keeps away
  from the cameras. A new waypoint and speed are drawn when one is reached.
* Test maps (``Layout.route_xy_m`` non-empty): the person walks the map's closed route at a
  fixed speed; only the starting point along the route changes between episodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import tensorclass

from pamc_torchrl.world.scenarios import Layout, footprint_clear, segments_blocked

__all__ = ["TargetConfig", "TargetState", "reset_target", "step_target", "route_position"]


@dataclass
class TargetConfig:
    """How the target moves.

    Attributes:
        step_s: simulated seconds per environment step.
        speed_range_mps: uniform range of walking speeds on training maps.
        route_speed_mps: walking speed along the fixed routes of test maps.
        waypoint_tolerance_m: a waypoint counts as reached within this distance.
        obstacle_clearance_m: paths and waypoints keep this far from obstacles.
        camera_clearance_m: waypoints keep this far (horizontally) from every camera.
        waypoint_candidates: candidates drawn per new waypoint (the first valid one is used).
        body_width_m: shoulder width, used for the projected size of the person.
        silhouette_fill: share of the ``height x body_width_m`` rectangle the person's outline
            covers (head, arms, legs and the gaps between them); the rendered mask measures
            0.63-0.71 on the three maps (``area_ratio`` of ``recipes/sapien_consistency.py``).
    """

    step_s: float = 0.2
    speed_range_mps: tuple[float, float] = (0.5, 1.8)
    route_speed_mps: float = 1.2
    waypoint_tolerance_m: float = 0.3
    obstacle_clearance_m: float = 0.5
    camera_clearance_m: float = 2.0
    waypoint_candidates: int = 16
    body_width_m: float = 0.45
    silhouette_fill: float = 0.67

    def __post_init__(self) -> None:
        lo, hi = self.speed_range_mps
        if not 0 <= lo <= hi:
            raise ValueError(f"speed_range_mps={self.speed_range_mps} must satisfy 0 <= low <= high")
        for name in ("step_s", "route_speed_mps", "waypoint_candidates"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}={getattr(self, name)} must be > 0")
        if not 0 < self.silhouette_fill <= 1:
            raise ValueError(f"silhouette_fill={self.silhouette_fill} must be in (0, 1]")


@tensorclass
class TargetState:
    """Batched target state, shape ``(B,)``."""

    position_m: torch.Tensor
    """``(B, 3)`` feet position (``z = 0``)."""
    velocity_mps: torch.Tensor
    """``(B, 3)``."""
    heading_rad: torch.Tensor
    """``(B,)`` walking direction (yaw), for the renderer."""
    speed_mps: torch.Tensor
    """``(B,)``."""
    goal_xy_m: torch.Tensor
    """``(B, 2)`` current waypoint (training maps)."""
    route_progress_m: torch.Tensor
    """``(B,)`` arc length along the route (test maps)."""


def _route_lengths(route: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-segment lengths ``(B, K)`` of a closed route and its cumulative starts ``(B, K)``."""
    seg = (torch.roll(route, -1, dims=1) - route).norm(dim=-1)
    return seg, torch.cumsum(seg, dim=1) - seg


def route_position(route: torch.Tensor, progress_m: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Point and heading at arc length ``progress_m`` along closed routes.

    Args:
        route: ``(B, K, 2)`` waypoints of closed loops.
        progress_m: ``(B,)``, wrapped to the loop length.

    Returns:
        ``xy (B, 2)`` and ``heading_rad (B,)``.
    """
    seg, start = _route_lengths(route)
    s = torch.remainder(progress_m, seg.sum(1))
    idx = (torch.searchsorted(start.contiguous(), s[:, None], right=True) - 1).clamp(0, route.shape[1] - 1)
    a = route.gather(1, idx[..., None].expand(-1, -1, 2))[:, 0]
    b = torch.roll(route, -1, dims=1).gather(1, idx[..., None].expand(-1, -1, 2))[:, 0]
    frac = ((s - start.gather(1, idx)[:, 0]) / seg.gather(1, idx)[:, 0].clamp_min(1e-9)).clamp(0, 1)
    d = b - a
    return a + frac[:, None] * d, torch.atan2(d[:, 1], d[:, 0])


def _sample_free_points(layout: Layout, config: TargetConfig, gen: torch.Generator,
                        start_xy: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
    """First valid of ``waypoint_candidates`` random points per world, and whether one was found."""
    B, K = layout.batch_size[0], config.waypoint_candidates
    device = layout.bounds_xy_m.device
    margin = config.obstacle_clearance_m + 0.5
    lo = layout.bounds_xy_m[:, None, [0, 2]] + margin
    hi = layout.bounds_xy_m[:, None, [1, 3]] - margin
    xy = lo + torch.rand((B, K, 2), generator=gen, device=device) * (hi - lo)
    ok = footprint_clear(layout, xy, config.obstacle_clearance_m)
    cam_d = (xy[:, :, None] - layout.camera_position_m[:, None, :, :2]).norm(dim=-1)
    ok &= (cam_d > config.camera_clearance_m).all(-1)
    if start_xy is not None:
        walk_z_m = 0.5
        end = torch.cat([xy, torch.full_like(xy[..., :1], walk_z_m)], dim=-1)
        start = torch.cat([start_xy, torch.full_like(start_xy[..., :1], walk_z_m)], dim=-1)[:, None]
        ok &= ~segments_blocked(layout, start.expand_as(end), end, inflate_m=config.obstacle_clearance_m)
    first = ok.to(torch.int8).argmax(1)
    found = ok.any(1)
    return xy[torch.arange(B, device=device), first], found


def _random_speed(config: TargetConfig, shape, gen: torch.Generator, device) -> torch.Tensor:
    lo, hi = config.speed_range_mps
    return lo + (hi - lo) * torch.rand(shape, generator=gen, device=device)


def reset_target(layout: Layout, config: TargetConfig, gen: torch.Generator) -> TargetState:
    """A fresh target for every world of ``layout``."""
    B = layout.batch_size[0]
    device = layout.bounds_xy_m.device
    zeros = torch.zeros(B, device=device)
    if layout.route_xy_m.shape[1] > 0:
        seg, _ = _route_lengths(layout.route_xy_m)
        progress = torch.rand(B, generator=gen, device=device) * seg.sum(1)
        xy, heading = route_position(layout.route_xy_m, progress)
        speed = torch.full((B,), config.route_speed_mps, device=device)
        goal = xy
    else:
        xy, found = _sample_free_points(layout, config, gen, None)
        # A world with no free candidate starts at the room centre (always clear of walls).
        xy = torch.where(found[:, None], xy, layout.bounds_xy_m.view(B, 2, 2).mean(-1))
        goal, found = _sample_free_points(layout, config, gen, xy)
        goal = torch.where(found[:, None], goal, xy)
        d = goal - xy
        heading = torch.atan2(d[:, 1], d[:, 0])
        speed = _random_speed(config, (B,), gen, device)
        progress = zeros
    position = torch.cat([xy, zeros[:, None]], dim=-1)
    velocity = torch.stack([heading.cos() * speed, heading.sin() * speed, zeros], dim=-1)
    return TargetState(position_m=position, velocity_mps=velocity, heading_rad=heading, speed_mps=speed,
                       goal_xy_m=goal, route_progress_m=progress, batch_size=[B], device=device)


def step_target(state: TargetState, layout: Layout, config: TargetConfig, gen: torch.Generator) -> TargetState:
    """Advances every target by one step of ``config.step_s`` seconds."""
    B = state.batch_size[0]
    dt = config.step_s
    xy = state.position_m[:, :2]
    if layout.route_xy_m.shape[1] > 0:
        progress = state.route_progress_m + state.speed_mps * dt
        new_xy, heading = route_position(layout.route_xy_m, progress)
        goal, speed = new_xy, state.speed_mps
    else:
        progress = state.route_progress_m
        to_goal = state.goal_xy_m - xy
        dist = torch.hypot(to_goal[:, 0], to_goal[:, 1])
        step = torch.minimum(state.speed_mps * dt, dist)
        new_xy = xy + to_goal * (step / dist.clamp_min(1e-9))[:, None]
        reached = (dist - step) < config.waypoint_tolerance_m
        goal, speed, heading = state.goal_xy_m, state.speed_mps, state.heading_rad
        idx = reached.nonzero().squeeze(-1)
        if idx.numel():
            # Draw new waypoints only for the worlds that need one: cheap at thousands of worlds.
            # The heading is the direction of the current leg, so it only changes here.
            from_xy = new_xy[idx]
            new_goal, found = _sample_free_points(layout[idx], config, gen, from_xy)
            new_speed = _random_speed(config, (idx.numel(),), gen, xy.device)
            d = new_goal - from_xy
            goal, speed, heading = goal.clone(), speed.clone(), heading.clone()
            goal[idx] = torch.where(found[:, None], new_goal, goal[idx])
            speed[idx] = torch.where(found, new_speed, speed[idx])
            heading[idx] = torch.where(found, torch.atan2(d[:, 1], d[:, 0]), heading[idx])
    velocity_xy = (new_xy - xy) / dt
    zeros = torch.zeros(B, 1, device=xy.device)
    return TargetState(
        position_m=torch.cat([new_xy, zeros], dim=-1),
        velocity_mps=torch.cat([velocity_xy, zeros], dim=-1),
        heading_rad=heading, speed_mps=speed, goal_xy_m=goal, route_progress_m=progress,
        batch_size=[B], device=xy.device,
    )


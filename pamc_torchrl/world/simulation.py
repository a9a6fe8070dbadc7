"""The batched tracking world: layout + target + camera rig, stepped with pure torch.

This is the single implementation of the task's dynamics. Both environments
(:class:`~pamc_torchrl.envs.PoseTrackingEnv` and
:class:`~pamc_torchrl.envs.SapienTrackingEnv`) own a :class:`TrackingWorld` and call
:meth:`TrackingWorld.reset`, :meth:`TrackingWorld.step` and :meth:`TrackingWorld.measure`;
the SAPIEN env only replaces the analytic visibility with the rendered segmentation.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import torch
from tensordict import tensorclass

from pamc_torchrl.validation import InvalidValueError, check_device, check_int
from pamc_torchrl.world.geometry import (
    batch_last_components,
    camera_coordinates,
    direction_angles_deg,
    frustum_contains,
    tan_half_fov,
    wrap_deg,
)
from pamc_torchrl.world.maps import resolve_scenario
from pamc_torchrl.world.reward import RewardConfig, expected_zoom, tracking_reward
from pamc_torchrl.world.rig import RigConfig, apply_actions
from pamc_torchrl.world.scenarios import (
    Layout,
    ObstacleComponents,
    Scenario,
    obstacle_components,
    sightlines_blocked_components,
)
from pamc_torchrl.world.target import TargetConfig, TargetState, reset_target, step_target

__all__ = ["WorldConfig", "WorldState", "Measurement", "TrackingWorld", "POSE_FIELDS", "compiled_or_eager", "measure_kernel"]

_MIN_DEPTH_M = 0.1
"""Depth floor for the silhouette-size estimate (a target touching the lens fills the image)."""

#: Layout of ``("agents", "pose")``: position in metres, orientation in degrees, zoom scale.
POSE_FIELDS: tuple[str, ...] = ("x_m", "y_m", "z_m", "pitch_deg", "yaw_deg", "zoom")


@dataclass
class WorldConfig:
    """Everything about the task that is not the map.

    Attributes:
        rig: camera kinematics and field of view.
        reward: reward constants.
        target: target motion.
        body_sample_fractions: heights (fractions of the person's height) of the points
            tested for occlusion; the middle one is the aim point for the angle errors.
        min_visible_fraction: the target counts as visible when its unoccluded, in-frame
            silhouette covers more than this fraction of the image (paper: 0.1 %).
        init_pitch_noise_deg, init_yaw_noise_deg: at reset each camera looks at the target
            plus a uniform error of up to this much.
        lost_patience_steps: a camera has lost the target after this many consecutive
            steps without seeing it.
        min_tracking_cameras: episodes may end early when fewer cameras than this are
            still tracking (see ``early_termination`` of the envs).
        aim_kick_probability: chance per camera and step that a disturbance turns the camera
            away from where its action left it (a training-time perturbation, 0 = off): it
            puts the cameras in the states the held-out maps produce, looking far from the
            target, where a controller must tell "not visible" and recover.
        aim_kick_deg: ``(low, high)`` size of a kick's yaw turn, uniform, random sign.
    """

    rig: RigConfig = field(default_factory=RigConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    target: TargetConfig = field(default_factory=TargetConfig)
    body_sample_fractions: tuple[float, ...] = (0.15, 0.5, 0.85)
    min_visible_fraction: float = 0.001
    init_pitch_noise_deg: float = 10.0
    init_yaw_noise_deg: float = 20.0
    lost_patience_steps: int = 10
    min_tracking_cameras: int = 2
    aim_kick_probability: float = 0.0
    aim_kick_deg: tuple[float, float] = (30.0, 90.0)

    def __post_init__(self) -> None:
        if len(self.body_sample_fractions) % 2 != 1:
            raise ValueError(f"body_sample_fractions={self.body_sample_fractions} needs an odd count "
                             "(the middle one is the aim point)")
        if not 0 <= self.min_visible_fraction < 1:
            raise ValueError(f"min_visible_fraction={self.min_visible_fraction} must be in [0, 1)")
        if not 0 <= self.aim_kick_probability <= 1:
            raise ValueError(f"aim_kick_probability={self.aim_kick_probability} must be in [0, 1]")
        low, high = self.aim_kick_deg
        if not 0 <= low <= high <= 180:
            raise ValueError(f"aim_kick_deg={tuple(self.aim_kick_deg)} must be (low, high) with 0 <= low <= high <= 180")

    @property
    def aim_index(self) -> int:
        return len(self.body_sample_fractions) // 2


@tensorclass
class WorldState:
    """Batched world state, shape ``(B,)``."""

    layout: Layout
    target: TargetState
    orientation: torch.Tensor
    """``(B, N, 3)`` pitch (deg), yaw (deg), zoom of each camera."""
    lost_steps: torch.Tensor
    """``(B, N)`` consecutive steps each camera has not seen the target."""
    step_count: torch.Tensor
    """``(B,)`` steps since reset."""


@dataclass
class Measurement:
    """What each camera sees of the target, all ``(B, N, ...)``."""

    error_deg: torch.Tensor
    """``(B, N, 2)`` signed pitch and yaw error ``target - camera``."""
    in_view: torch.Tensor
    """``(B, N)`` bool: the aim point is inside the field of view."""
    visible: torch.Tensor
    """``(B, N)`` bool: analytic visibility (silhouette fraction above the threshold)."""
    visible_fraction: torch.Tensor
    """``(B, N)`` estimated fraction of the image covered by the unoccluded target."""
    distance_m: torch.Tensor
    """``(B, N)`` camera to aim point."""
    expected_zoom: torch.Tensor
    """``(B, N)`` the zoom the reward asks for."""
    body_points_m: torch.Tensor
    """``(B, S, 3)`` the sampled body points in the world frame."""
    zoom: torch.Tensor
    """``(B, N)`` each camera's zoom scale."""


def compiled_or_eager(fn: Callable) -> Callable:
    """``torch.compile(fn)`` that falls back to ``fn`` (with one warning) if compilation fails.

    The fallback covers machines where inductor cannot build its kernels (no C++ compiler,
    an unsupported platform): the results are the same, only slower.
    """
    compiled = torch.compile(fn, dynamic=False)
    state = {"fn": compiled}

    def call(*args, **kwargs):
        if state["fn"] is compiled:
            try:
                return compiled(*args, **kwargs)
            except Exception as error:  # noqa: BLE001  (inductor raises many kinds)
                warnings.warn(f"torch.compile of {fn.__name__} failed ({type(error).__name__}: "
                              f"{str(error).splitlines()[0][:200] if str(error) else ''}); running it eagerly",
                              RuntimeWarning, stacklevel=2)
                state["fn"] = fn
        return state["fn"](*args, **kwargs)

    call.__wrapped__ = fn
    return call


def measure_kernel(
    cx: torch.Tensor, cy: torch.Tensor, cz: torch.Tensor,
    pitch_deg: torch.Tensor, yaw_deg: torch.Tensor, zoom: torch.Tensor,
    heights_m: torch.Tensor, tx: torch.Tensor, ty: torch.Tensor, target_height_m: torch.Tensor,
    obstacles: ObstacleComponents, aim_index: int, fov_h_deg: float, fov_v_deg: float, silhouette_width_m: float,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """The geometry of :meth:`TrackingWorld.measure` on plain tensors, world batch innermost.

    Pure tensor code (no tensorclass, no Python branching on values), so ``TrackingWorld(...,
    compile=True)`` can hand it to ``torch.compile``, which fuses its ~150 elementwise kernels.

    Args:
        cx, cy, cz: ``(N, B)`` camera centres.
        pitch_deg, yaw_deg, zoom: ``(N, B)`` camera orientations and zoom scales.
        heights_m: ``(S, B)`` heights of the sampled body points.
        tx, ty: ``(B,)`` the target's ground position.
        target_height_m: ``(B,)`` the person's height.
        obstacles: the layout's obstacles (:func:`~pamc_torchrl.world.scenarios.obstacle_components`).
        aim_index: which body point the angle errors aim at.
        fov_h_deg, fov_v_deg: half fields of view at zoom 1.
        silhouette_width_m: effective width of the silhouette (body width x fill).

    Returns:
        ``(B, N, 2)`` error (pitch, yaw, degrees), ``(B, N)`` in view (bool), ``(B, N)`` visible
        fraction of the image, ``(B, N)`` distance to the aim point in metres.
    """
    rx, ry = tx - cx, ty - cy  # (N, B)
    rz = heights_m - cz[:, None]  # (N, S, B)
    horizontal = torch.hypot(rx, ry)
    target_pitch = torch.rad2deg(torch.atan2(rz[:, aim_index], horizontal))
    target_yaw = torch.rad2deg(torch.atan2(ry, rx))
    error = torch.stack([target_pitch - pitch_deg, wrap_deg(target_yaw - yaw_deg)], dim=-1)  # (N, B, 2)

    forward, left, up = camera_coordinates(rx[:, None], ry[:, None], rz, pitch_deg[:, None], yaw_deg[:, None])
    tan_h, tan_v = tan_half_fov(zoom, fov_h_deg, fov_v_deg)  # (N, B)
    inside = frustum_contains(forward, left, up, tan_h[:, None], tan_v[:, None])  # (N, S, B)
    blocked = sightlines_blocked_components(obstacles, cx, cy, cz, tx, ty, rz)
    seen = (inside & ~blocked).float().mean(1)  # (N, B)
    depth = forward[:, aim_index].clamp_min(_MIN_DEPTH_M)
    area = (target_height_m * silhouette_width_m / (4 * depth * depth * tan_h * tan_v)).clamp(max=1.0)
    distance = torch.sqrt(horizontal * horizontal + rz[:, aim_index] * rz[:, aim_index])
    t = lambda x: x.transpose(0, 1).contiguous()  # noqa: E731  (N, B, ...) -> (B, N, ...)
    return t(error), t(inside[:, aim_index]), t(area * seen), t(distance)


class TrackingWorld:
    """Batched worlds of one scenario: ``num_envs`` worlds x ``num_cameras`` cameras.

    Args:
        scenario: a registered scenario name or a :class:`Scenario`.
        num_envs: number of worlds ``B``.
        num_cameras: cameras per world ``N >= 2``.
        config: task constants.
        device: torch device of every tensor.
        compile: run the full-batch :meth:`measure` through ``torch.compile`` (inductor fuses its
            elementwise kernels: the sight-line test about 4x faster at 4,096 worlds on CPU, a
            whole env step 1.1-1.4x, see ``recipes/benchmark.py``; a one-off compilation of a few
            seconds the first time it is called). Needs a C++
            compiler on CPU; without a working one the world warns once and stays eager.

    Examples:
        >>> world = TrackingWorld("garden", num_envs=8, num_cameras=4)
        >>> gen = torch.Generator().manual_seed(0)
        >>> world.reset(gen)
        >>> world.step(torch.zeros(8, 4, dtype=torch.long), gen)
        >>> world.measure().error_deg.shape
        torch.Size([8, 4, 2])
    """

    def __init__(self, scenario: str | Scenario, num_envs: int, num_cameras: int,
                 config: WorldConfig | None = None, device: torch.device | str = "cpu",
                 compile: bool = False) -> None:
        self.scenario = resolve_scenario(scenario)
        self.num_envs = check_int("num_envs", num_envs, minimum=1)
        self.num_cameras = check_int("num_cameras", num_cameras, minimum=2, hint="the camera network needs two or more")
        if self.scenario.num_cameras is not None and self.num_cameras not in self.scenario.num_cameras:
            raise InvalidValueError(
                f"num_cameras={self.num_cameras} is not allowed on map {self.scenario.name!r}: it has mounts for "
                f"{' or '.join(map(str, self.scenario.num_cameras))} cameras")
        self.config = config or WorldConfig()
        self.device = check_device("device", device)
        self._sample_fractions = torch.tensor(self.config.body_sample_fractions, device=self.device)
        self.state: WorldState | None = None
        self.compiled = bool(compile)
        self._measure_kernel = compiled_or_eager(measure_kernel) if compile else measure_kernel

    # ------------------------------------------------------------------ dynamics

    def _fresh(self, num: int, gen: torch.Generator) -> WorldState:
        layout = self.scenario.sample(num, self.num_cameras, gen, self.device)
        target = reset_target(layout, self.config.target, gen)
        aim = self._body_points(layout, target)[:, self.config.aim_index]
        pitch, yaw = direction_angles_deg(layout.camera_position_m, aim[:, None])
        cfg = self.config
        pitch = pitch + cfg.init_pitch_noise_deg * (2 * torch.rand(pitch.shape, generator=gen, device=self.device) - 1)
        yaw = yaw + cfg.init_yaw_noise_deg * (2 * torch.rand(yaw.shape, generator=gen, device=self.device) - 1)
        # Mounts with a given initial aim start there; the others (every built-in map) at the person.
        given, aim_deg = layout.camera_aim_given, layout.camera_aim_deg
        pitch = torch.where(given, aim_deg[..., 0], pitch)
        yaw = torch.where(given, aim_deg[..., 1], yaw)
        limit = cfg.rig.pitch_limit_deg
        orientation = torch.stack([pitch.clamp(-limit, limit), yaw, torch.full_like(yaw, cfg.rig.zoom_range[0])], -1)
        return WorldState(
            layout=layout, target=target, orientation=orientation,
            lost_steps=torch.zeros(num, self.num_cameras, dtype=torch.long, device=self.device),
            step_count=torch.zeros(num, dtype=torch.long, device=self.device),
            batch_size=[num], device=self.device,
        )

    def reset(self, gen: torch.Generator, mask: torch.Tensor | None = None) -> torch.Tensor | None:
        """Starts new episodes in every world, or only where ``mask`` (``(B,)`` bool) is set.

        Returns:
            the indices of the worlds that were reset, or ``None`` when all were.
        """
        idx = None if mask is None else mask.reshape(-1).nonzero().squeeze(-1)
        if self.state is None or idx is None or idx.numel() == self.num_envs:
            self.state = self._fresh(self.num_envs, gen)
            return None
        if idx.numel():
            self.state[idx] = self._fresh(idx.numel(), gen)
        return idx

    def step(self, action: torch.Tensor, gen: torch.Generator) -> None:
        """Applies one action per camera (``(B, N)`` ids), then moves the target."""
        s = self.state
        s.orientation = apply_actions(s.orientation, action, self.config.rig)
        if self.config.aim_kick_probability > 0:
            s.orientation = self._kick(s.orientation, gen)
        s.target = step_target(s.target, s.layout, self.config.target, gen)
        s.step_count = s.step_count + 1

    def _kick(self, orientation: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        """``orientation`` with the yaw of randomly chosen cameras turned by a random kick."""
        shape = orientation.shape[:-1]
        rand = lambda: torch.rand(shape, generator=gen, device=self.device)  # noqa: E731
        low, high = self.config.aim_kick_deg
        kicked = rand() < self.config.aim_kick_probability
        turn = (low + (high - low) * rand()) * torch.where(rand() < 0.5, -1.0, 1.0)
        yaw = wrap_deg(orientation[..., 1] + torch.where(kicked, turn, torch.zeros_like(turn)))
        return torch.stack([orientation[..., 0], yaw, orientation[..., 2]], dim=-1)

    def update_lost(self, visible: torch.Tensor) -> torch.Tensor:
        """Counts consecutive unseen steps per camera; returns ``(B,)`` "too few cameras track"."""
        s = self.state
        s.lost_steps = torch.where(visible, torch.zeros_like(s.lost_steps), s.lost_steps + 1)
        tracking = (s.lost_steps <= self.config.lost_patience_steps).sum(-1)
        return tracking < min(self.config.min_tracking_cameras, self.num_cameras)

    # ------------------------------------------------------------------ observation

    def _body_points(self, layout: Layout, target: TargetState) -> torch.Tensor:
        heights = layout.target_height_m[:, None] * self._sample_fractions  # (B, S)
        points = target.position_m[:, None, :].expand(-1, heights.shape[1], -1).clone()
        points[..., 2] = heights
        return points

    def pose(self, idx: torch.Tensor | None = None) -> torch.Tensor:
        """``(B, N, 6)`` camera poses (fields :data:`POSE_FIELDS`), or those of worlds ``idx``."""
        position, orientation = self.state.layout.camera_position_m, self.state.orientation
        if idx is not None:
            position, orientation = position[idx], orientation[idx]
        return torch.cat([position, orientation], dim=-1)

    def measure(self, idx: torch.Tensor | None = None) -> Measurement:
        """Geometry of every camera with respect to the target (no rendering).

        Computed with the world batch innermost (``(N, S, B)`` tensors): on CPU that is
        several times faster than ``(B, N, S, 3)`` layouts at thousands of worlds.

        Args:
            idx: only measure these worlds (e.g. the ones just reset); default all.
        """
        s, cfg = (self.state if idx is None else self.state[idx]), self.config
        layout = s.layout
        cx, cy, cz = batch_last_components(layout.camera_position_m)  # (N, B)
        pitch, yaw, zoom = batch_last_components(s.orientation)
        heights = self._sample_fractions[:, None] * layout.target_height_m  # (S, B)
        tx, ty = s.target.position_m[:, 0], s.target.position_m[:, 1]
        # Subsets (freshly reset worlds) have another batch size: eager, not a recompile.
        kernel = self._measure_kernel if idx is None else measure_kernel
        error, in_view, visible_fraction, distance = kernel(
            cx, cy, cz, pitch, yaw, zoom, heights, tx, ty, layout.target_height_m, obstacle_components(layout),
            cfg.aim_index, cfg.rig.fov_h_deg, cfg.rig.fov_v_deg, cfg.target.body_width_m * cfg.target.silhouette_fill)
        points = torch.stack([tx[:, None].expand_as(heights.T), ty[:, None].expand_as(heights.T), heights.T], -1)
        return Measurement(
            error_deg=error,
            in_view=in_view,
            visible=visible_fraction > cfg.min_visible_fraction,
            visible_fraction=visible_fraction,
            distance_m=distance,
            expected_zoom=expected_zoom(distance, cfg.reward, cfg.rig.zoom_range),
            body_points_m=points,
            zoom=s.orientation[..., 2],
        )

    def reward(self, m: Measurement, visible: torch.Tensor) -> torch.Tensor:
        """``(B, N)`` reward given the visibility decided by the env (analytic or rendered)."""
        return tracking_reward(m.error_deg, m.zoom, m.expected_zoom, visible, m.in_view, self.config.reward)

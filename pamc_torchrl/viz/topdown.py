"""A top-down map of one world drawn with OpenCV: obstacles, route, target, cameras and their views.

:class:`TopDownRenderer` draws the static part (ground, obstacles, route) once and overlays, per
:class:`~pamc_torchrl.viz.frames.StepFrame`, the target and its trail and each camera's field of
view as a wedge in the acting controller's colour (vision red, pose blue). It is the map panel
of :class:`~pamc_torchrl.viz.MosaicVideoWriter`. North (``+y``) is up, east (``+x``) right.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from pamc_torchrl.viz.frames import StepFrame
from pamc_torchrl.viz.style import VISIBILITY_RGB, controller_rgb, rgb_to_bgr, visibility_state
from pamc_torchrl.world.geometry import tan_half_fov
from pamc_torchrl.world.rig import RigConfig
from pamc_torchrl.world.scenarios import OBSTACLE_KINDS, OVERHEAD_BOTTOM_M, Layout

__all__ = ["TopDownConfig", "TopDownRenderer"]

_CANOPY_KIND = OBSTACLE_KINDS.index("canopy")
_BACKGROUND_BGR = (40, 40, 40)
_ROUTE_BGR = (120, 240, 250)
_TRAIL_BGR = (255, 255, 255)
_TEXT_BGR = (255, 255, 255)
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_LINE = cv2.LINE_AA


@dataclass
class TopDownConfig:
    """How the map panel is drawn."""

    height_px: int = 480
    """Panel height; the width follows the map's aspect ratio."""
    margin_m: float = 1.5
    """Space drawn around the walkable area and the camera mounts."""
    wedge_length_m: float | None = None
    """Length of the field-of-view wedges; ``None``: a third of the map's larger side."""
    wedge_alpha: float = 0.3
    """Opacity of the wedges' fill."""
    canopy_alpha: float = 0.45
    """Opacity of tree canopies (drawn over trunks, target and route stay visible)."""
    target_radius_m: float = 0.35
    """Radius of the target's disc."""
    camera_radius_px: int = 6
    """Radius of a camera's dot."""
    trail_steps: int = 150
    """Past target positions drawn as a trail."""

    def __post_init__(self) -> None:
        if self.height_px < 16:
            raise ValueError(f"height_px={self.height_px} must be >= 16")
        if not 0.0 <= self.wedge_alpha <= 1.0 or not 0.0 <= self.canopy_alpha <= 1.0:
            raise ValueError("wedge_alpha and canopy_alpha must be in [0, 1]")


def _bgr255(rgb01: Sequence[float]) -> tuple[int, int, int]:
    r, g, b = (int(round(min(max(c, 0.0), 1.0) * 255)) for c in rgb01)
    return b, g, r


def _blend(base: np.ndarray, overlay: np.ndarray, alpha: float) -> np.ndarray:
    return cv2.addWeighted(overlay, alpha, base, 1.0 - alpha, 0.0)


class TopDownRenderer:
    """Draws one world seen from above.

    Args:
        layout: the world's layout, batch ``()`` (or ``(B,)`` with ``world``).
        rig: the cameras' field of view (``fov_h_deg``).
        world: row of a batched ``layout``.
        config: drawing settings.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> from pamc_torchrl.viz.frames import step_frame
        >>> env = PoseTrackingEnv("garden", seed=0)
        >>> td = env.reset()
        >>> renderer = TopDownRenderer(env.world.state.layout[0], env.config.rig)
        >>> renderer.draw(step_frame(td)).shape
        (480, 596, 3)
    """

    def __init__(self, layout: Layout, rig: RigConfig | None = None, *, world: int = 0,
                 config: TopDownConfig | None = None) -> None:
        if layout.batch_dims == 1:
            layout = layout[world]
        self.rig = rig or RigConfig()
        self.config = config or TopDownConfig()
        fields = {name: getattr(layout, name).detach().cpu().numpy() for name in (
            "bounds_xy_m", "camera_position_m", "box_center_m", "box_half_size_m", "box_yaw_rad", "box_valid",
            "box_color", "box_kind", "cyl_center_m", "cyl_radius_m", "cyl_valid", "cyl_color", "cyl_kind",
            "route_xy_m", "ground_color", "target_color")}
        x0, x1, y0, y1 = fields["bounds_xy_m"].tolist()
        mounts = fields["camera_position_m"][:, :2]
        m = self.config.margin_m
        self._x_min, self._y_max = min(x0, mounts[:, 0].min()) - m, max(y1, mounts[:, 1].max()) + m
        span_x = max(x1, mounts[:, 0].max()) + m - self._x_min
        span_y = self._y_max - (min(y0, mounts[:, 1].min()) - m)
        self._scale = self.config.height_px / span_y  # pixels per metre
        width = int(math.ceil(span_x * self._scale))
        self.size_hw = (self.config.height_px, width + width % 2)
        self._wedge_m = self.config.wedge_length_m or max(x1 - x0, y1 - y0) / 3
        self._target_bgr = _bgr255(fields["target_color"][0])
        self._background = self._draw_static(fields, (x0, x1, y0, y1))
        self._trail: list[np.ndarray] = []

    def to_pixels(self, xy_m: np.ndarray) -> np.ndarray:
        """``(..., 2)`` metres to integer ``(column, row)`` pixels."""
        xy_m = np.asarray(xy_m, dtype=np.float64)
        col = (xy_m[..., 0] - self._x_min) * self._scale
        row = (self._y_max - xy_m[..., 1]) * self._scale
        return np.stack([col, row], axis=-1).round().astype(np.int32)

    def _draw_static(self, f: dict[str, np.ndarray], bounds: tuple[float, float, float, float]) -> np.ndarray:
        h, w = self.size_hw
        img = np.full((h, w, 3), _BACKGROUND_BGR, dtype=np.uint8)
        x0, x1, y0, y1 = bounds
        cv2.rectangle(img, tuple(self.to_pixels([x0, y1])), tuple(self.to_pixels([x1, y0])),
                      _bgr255(f["ground_color"]), thickness=-1)
        overhead = []  # ceilings and canopy slabs: drawn see-through, over everything on the ground
        for valid, centre, half, yaw, color in zip(f["box_valid"], f["box_center_m"], f["box_half_size_m"],
                                                   f["box_yaw_rad"], f["box_color"]):
            if not valid:
                continue
            c, s = math.cos(yaw), math.sin(yaw)
            corners = np.array([[sx * half[0], sy * half[1]] for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
            world = centre[:2] + corners @ np.array([[c, s], [-s, c]])
            if centre[2] - half[2] >= OVERHEAD_BOTTOM_M:
                overhead.append((world, color))
                continue
            cv2.fillPoly(img, [self.to_pixels(world)], _bgr255(color), lineType=_LINE)
        canopies = img.copy()
        for world, color in overhead:
            cv2.fillPoly(canopies, [self.to_pixels(world)], _bgr255(color), lineType=_LINE)
        for valid, centre, radius, kind, color in zip(f["cyl_valid"], f["cyl_center_m"], f["cyl_radius_m"],
                                                      f["cyl_kind"], f["cyl_color"]):
            if not valid:
                continue
            target = canopies if kind == _CANOPY_KIND else img
            cv2.circle(target, tuple(self.to_pixels(centre)), max(1, int(radius * self._scale)), _bgr255(color),
                       thickness=-1, lineType=_LINE)
        # Canopies: everything drawn so far shows through them (they hang above the ground).
        has_canopy = bool(((f["cyl_kind"] == _CANOPY_KIND) & f["cyl_valid"].astype(bool)).any()) or bool(overhead)
        if has_canopy:
            img = _blend(img, canopies, self.config.canopy_alpha)
        if len(f["route_xy_m"]):
            cv2.polylines(img, [self.to_pixels(f["route_xy_m"])], isClosed=True, color=_ROUTE_BGR, thickness=1,
                          lineType=_LINE)
        return img

    def reset_trail(self) -> None:
        """Forgets the target's past positions (a new episode)."""
        self._trail = []

    def draw(self, frame: StepFrame) -> np.ndarray:
        """The map with the frame's target and cameras, BGR ``uint8`` of :attr:`size_hw`.

        Calls must come in step order: the target's trail accumulates over them.
        """
        cfg = self.config
        img = self._background.copy()
        self._trail = (self._trail + [frame.target_position_m[:2].copy()])[-cfg.trail_steps:]
        if len(self._trail) > 1:
            cv2.polylines(img, [self.to_pixels(np.stack(self._trail))], isClosed=False, color=_TRAIL_BGR,
                          thickness=1, lineType=_LINE)
        wedges = img.copy()
        half_angles = np.arctan(tan_half_fov(frame.pose[:, 5], self.rig.fov_h_deg, self.rig.fov_v_deg)[0])
        target_px = self.to_pixels(frame.target_position_m[:2])
        for i in range(frame.num_cameras):
            ctrl = None if frame.controller is None else int(frame.controller[i])
            color = rgb_to_bgr(controller_rgb(ctrl))
            x, y, yaw = frame.pose[i, 0], frame.pose[i, 1], math.radians(frame.pose[i, 4])
            rays = [(x + self._wedge_m * math.cos(yaw + a), y + self._wedge_m * math.sin(yaw + a))
                    for a in (half_angles[i], -half_angles[i])]
            polygon = self.to_pixels(np.array([(x, y), *rays]))
            cv2.fillPoly(wedges, [polygon], color, lineType=_LINE)
            cv2.polylines(img, [polygon], isClosed=True, color=color, thickness=1, lineType=_LINE)
            state = visibility_state(bool(frame.visible[i]), bool(frame.in_view[i]))
            cv2.line(img, tuple(self.to_pixels([x, y])), tuple(target_px), rgb_to_bgr(VISIBILITY_RGB[state]), 1, _LINE)
        img = _blend(img, wedges, cfg.wedge_alpha)
        cv2.circle(img, tuple(target_px), max(2, int(cfg.target_radius_m * self._scale)), self._target_bgr, -1, _LINE)
        cv2.circle(img, tuple(target_px), max(2, int(cfg.target_radius_m * self._scale)), _TRAIL_BGR, 1, _LINE)
        for i in range(frame.num_cameras):
            ctrl = None if frame.controller is None else int(frame.controller[i])
            centre = tuple(self.to_pixels(frame.pose[i, :2]))
            cv2.circle(img, centre, cfg.camera_radius_px, rgb_to_bgr(controller_rgb(ctrl)), -1, _LINE)
            cv2.putText(img, str(i), (centre[0] + cfg.camera_radius_px + 1, centre[1] - cfg.camera_radius_px),
                        _FONT, 0.45, _TEXT_BGR, 1, _LINE)
        return img

"""Rerun recordings of an episode: the 3D world, every camera's frustum and image, the controllers.

A recording (``.rrd``, open it with ``rerun PATH.rrd``) holds, on the timelines ``step`` and
``sim_time``:

* ``world/``: the ground, walls, obstacles (boxes, cylinders), the target's route (test maps),
  the target (a person-sized box) and its trail, and each camera's line of sight to the target,
  coloured by what the camera sees (green seen, orange occluded, grey out of view);
* ``world/cameras/camera_i``: a ``Transform3D`` (pose) and a ``Pinhole`` (zoom-scaled focal
  lengths, ``camera_xyz = FLU``, the package's camera frame) drawn in the acting controller's
  colour (vision red, pose blue, as in the paper's figure), the camera image under it, and a
  border in the same colour in the image view;
* ``plots/<series>/camera_i``: per-camera scalars: the paper's per-step error
  ``(|d_pitch| + |d_yaw|) / 2`` and the signed pitch and yaw errors (degrees), the reward, zoom,
  ground-truth visibility, the acting controller (1 vision, 0 pose) and the switcher's
  probability (when the policy writes them);
* ``description``: what ran (markdown).

A default blueprint lays out the 3D view, one 2D view per camera and the time series.

Use it step by step (``record(td)`` inside a loop) or on a finished rollout
(``record_rollout(rollout)``); both go through :class:`~pamc_torchrl.viz.frames.StepFrame`.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType

import cv2
import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from rerun.chunk import RrdReader
from tensordict import TensorDictBase

from pamc_torchrl.world.camera import camera_rotation, focal_lengths_px
from pamc_torchrl.viz.frames import StepFrame, rollout_frames, step_frame
from pamc_torchrl.viz.style import (
    POSE_RGB,
    VISIBILITY_RGB,
    VISION_RGB,
    camera_rgb,
    controller_name,
    controller_rgb,
    visibility_state,
)
from pamc_torchrl.world.scenarios import OBSTACLE_KINDS, Layout
from pamc_torchrl.world.simulation import WorldConfig

__all__ = [
    "RecorderConfig",
    "RerunRecorder",
    "SERIES",
    "RecordedEntity",
    "recording_contents",
    "recorded_values",
    "verify_recording",
]

#: Time-series groups under ``plots/``: name -> (title, unit).
SERIES: dict[str, str] = {
    "error_deg": "error (|d_pitch| + |d_yaw|) / 2, deg",
    "pitch_error_deg": "signed pitch error, deg",
    "yaw_error_deg": "signed yaw error, deg",
    "reward": "reward",
    "zoom": "zoom scale",
    "visible": "target visible (ground truth)",
    "controller": "acting controller (1 vision, 0 pose)",
    "switch_prob": "switcher probability of visible",
}

GROUND_THICKNESS_M = 0.02
"""The ground is drawn as a thin slab just below ``z = 0``."""
WALL_THICKNESS_M = 0.1
ROUTE_HEIGHT_M = 0.03
"""The route is drawn slightly above the ground so it is not hidden by it."""
DEFAULT_TARGET_HEIGHT_M = 1.75
"""Height of the drawn person when no layout is known."""
AIM_HEIGHT_FRACTION = 0.5
"""Lines of sight end at this fraction of the person's height (the world's aim point)."""
CANOPY_ALPHA = 140
"""Tree canopies are drawn half transparent so the trunks and the target stay visible."""
_OPAQUE = 255
_CANOPY_KIND = OBSTACLE_KINDS.index("canopy")
_ROUTE_RGB = (250, 240, 120)
_TRAIL_RGB = (255, 255, 255)
_WALL_RGB = (200, 200, 200)
_MOUNT_RGB = (30, 30, 30)


@dataclass
class RecorderConfig:
    """What a recording holds and how it is drawn."""

    frustum_depth_m: float = 1.5
    """Distance of each camera's drawn image plane from its centre (metres)."""
    frustum_line_width: float = 2.0
    """Width of the frustum wireframe (ui points)."""
    border_width_px: float = 1.5
    """Half width of the controller-coloured border in each camera's image view (pixels)."""
    sightline_radius_m: float = 0.03
    """Radius of the camera-to-target lines."""
    jpeg_quality: int | None = 90
    """Camera images are stored as JPEG of this quality (1-100); ``None`` stores raw RGB (8x larger)."""
    trail_steps: int = 150
    """The target's trail shows this many past steps."""
    default_resolution_hw: tuple[int, int] = (80, 80)
    """``(height, width)`` the frustums are drawn with when the env renders no images (pose env)."""
    log_images: bool = True
    """Log the camera images (when the env renders them)."""
    application_id: str = "pamc_torchrl"
    """Rerun application id (the viewer groups recordings by it)."""

    def __post_init__(self) -> None:
        if self.jpeg_quality is not None and not 1 <= int(self.jpeg_quality) <= 100:
            raise ValueError(f"jpeg_quality={self.jpeg_quality} must be in [1, 100] or None (raw images)")
        if self.trail_steps < 1:
            raise ValueError(f"trail_steps={self.trail_steps} must be >= 1")
        if self.frustum_depth_m <= 0:
            raise ValueError(f"frustum_depth_m={self.frustum_depth_m} must be > 0")


def _numpy(layout: Layout, name: str) -> np.ndarray:
    return getattr(layout, name).detach().cpu().numpy()


def _rgb255(rgb01: np.ndarray, alpha: np.ndarray | int | None = None) -> np.ndarray:
    rgb = np.clip(np.asarray(rgb01) * 255.0, 0, 255).astype(np.uint8)
    if alpha is None:
        return rgb
    alpha = np.broadcast_to(np.asarray(alpha, dtype=np.uint8), rgb.shape[:-1])
    return np.concatenate([rgb, alpha[..., None]], axis=-1)


class RerunRecorder:
    """Writes one episode of a tracking env to a rerun ``.rrd`` file.

    Args:
        path: the ``.rrd`` file to write (its folder is created).
        num_cameras: cameras per world.
        world_config: the env's task constants (field of view, step duration, body width);
            default :class:`~pamc_torchrl.world.WorldConfig`.
        layout: the world's layout (batch ``()``, or ``(B,)`` with ``world``); ``None``: only the
            cameras and the target are drawn, unless :meth:`log_world` is called.
        world: which world of a batched ``layout``.
        resolution_hw: camera image size, for the frustums; default: the images' size, else
            ``config.default_resolution_hw``.
        description: a line or two on what ran (shown in the recording, markdown).
        config: drawing settings.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> from pamc_torchrl.modules import VirtualTracker
        >>> env = PoseTrackingEnv("garden", seed=0)
        >>> rollout = env.rollout(20, VirtualTracker.from_env(env))
        >>> with RerunRecorder.for_env(env, "/tmp/garden.rrd", description="virtual tracker") as rec:
        ...     rec.record_rollout(rollout)
        20

        Step by step::

            recorder = RerunRecorder.for_env(env, "episode.rrd")
            td = env.reset()
            for _ in range(500):
                td = env.step(policy(td))
                recorder.record(td)
                td = step_mdp(td)
            recorder.close()
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        num_cameras: int,
        world_config: WorldConfig | None = None,
        layout: Layout | None = None,
        world: int = 0,
        resolution_hw: tuple[int, int] | None = None,
        description: str = "",
        config: RecorderConfig | None = None,
    ) -> None:
        if int(num_cameras) < 1:
            raise ValueError(f"num_cameras={num_cameras} must be >= 1")
        self.path = Path(path)
        self.num_cameras = int(num_cameras)
        self.world_config = world_config or WorldConfig()
        self.config = config or RecorderConfig()
        self.resolution_hw = None if resolution_hw is None else (int(resolution_hw[0]), int(resolution_hw[1]))
        self.description = description
        self.frames_logged = 0
        self._next_step = 0
        self._layout_source: Callable[[], Layout | None] | None = None
        self._world_logged = False
        self._target_height_m = DEFAULT_TARGET_HEIGHT_M
        self._target_rgb = np.array([200, 60, 60], dtype=np.uint8)
        self._trail: deque[np.ndarray] = deque(maxlen=self.config.trail_steps)
        self._closed = False

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.stream = rr.RecordingStream(self.config.application_id)
        self.stream.save(self.path, default_blueprint=self.blueprint())
        self._log_static()
        if layout is not None:
            self.log_world(layout, world)

    @classmethod
    def for_env(cls, env, path: str | os.PathLike, *, world: int = 0, description: str = "",
                config: RecorderConfig | None = None) -> RerunRecorder:
        """A recorder for world ``world`` of a tracking env (pose or SAPIEN).

        The world's layout is read from the env when the first step is recorded, so the
        recorder can be made before ``env.reset()``. Transformed envs are unwrapped.
        """
        base = getattr(env, "base_env", env)
        recorder = cls(path, num_cameras=base.num_cameras, world_config=base.config,
                       resolution_hw=getattr(base, "resolution", None), description=description, config=config)

        def layout() -> Layout | None:
            state = base.world.state
            return None if state is None else state.layout[world]

        recorder._layout_source = layout
        return recorder

    # ------------------------------------------------------------------ layout of the recording

    def blueprint(self) -> rrb.Blueprint:
        """3D world and camera images on the left, time series tabs and the description on the right."""
        cameras = [rrb.Spatial2DView(name=f"camera_{i}", origin=f"world/cameras/camera_{i}")
                   for i in range(self.num_cameras)]
        plots = [rrb.TimeSeriesView(name=title, origin=f"plots/{name}") for name, title in SERIES.items()]
        return rrb.Blueprint(
            rrb.Horizontal(
                rrb.Vertical(rrb.Spatial3DView(name="world", origin="world"), rrb.Grid(*cameras), row_shares=[3, 2]),
                rrb.Vertical(rrb.Tabs(*plots), rrb.TextDocumentView(name="description", origin="description"),
                             row_shares=[4, 1]),
                column_shares=[3, 2],
            ),
            collapse_panels=True,
        )

    def _log_static(self) -> None:
        log = self.stream.log
        log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for name in SERIES:
            for i in range(self.num_cameras):
                log(f"plots/{name}/camera_{i}", rr.SeriesLines(colors=[camera_rgb(i)], names=[f"camera_{i}"]),
                    static=True)
        legend = (f"**Controllers:** frustum and image border red = vision-based controller "
                  f"(rgb{VISION_RGB}), blue = pose-based controller (rgb{POSE_RGB}), grey = the policy "
                  f"wrote no controller id.  \n**Lines of sight:** green seen, orange occluded, grey out of view.")
        text = f"{self.description}\n\n{legend}" if self.description else legend
        log("description", rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)

    def log_world(self, layout: Layout, world: int = 0) -> None:
        """Logs the static world: ground, walls, obstacles, route and camera mounts.

        Args:
            layout: batch ``()``, or ``(B,)`` with ``world`` picking the row.
            world: row of a batched layout.
        """
        if layout.batch_dims == 1:
            layout = layout[world]
        log = self.stream.log
        x0, x1, y0, y1 = _numpy(layout, "bounds_xy_m").tolist()
        centre, half = [(x0 + x1) / 2, (y0 + y1) / 2], [(x1 - x0) / 2, (y1 - y0) / 2]
        log("world/ground", rr.Boxes3D(centers=[[*centre, -GROUND_THICKNESS_M / 2]],
                                       half_sizes=[[*half, GROUND_THICKNESS_M / 2]],
                                       colors=[_rgb255(_numpy(layout, "ground_color"))], fill_mode="solid"),
            static=True)
        wall_h = float(_numpy(layout, "wall_height_m"))
        if wall_h > 0:
            t = WALL_THICKNESS_M / 2
            walls_c = [[centre[0], y0 - t, wall_h / 2], [centre[0], y1 + t, wall_h / 2],
                       [x0 - t, centre[1], wall_h / 2], [x1 + t, centre[1], wall_h / 2]]
            walls_h = [[half[0] + 2 * t, t, wall_h / 2]] * 2 + [[t, half[1] + 2 * t, wall_h / 2]] * 2
            log("world/walls", rr.Boxes3D(centers=walls_c, half_sizes=walls_h, colors=[_WALL_RGB]), static=True)

        valid = _numpy(layout, "box_valid").astype(bool)
        if valid.any():
            kinds = _numpy(layout, "box_kind")[valid]
            log("world/obstacles/boxes", rr.Boxes3D(
                centers=_numpy(layout, "box_center_m")[valid],
                half_sizes=_numpy(layout, "box_half_size_m")[valid],
                rotation_axis_angles=[rr.RotationAxisAngle(axis=(0, 0, 1), radians=float(a))
                                      for a in _numpy(layout, "box_yaw_rad")[valid]],
                colors=_rgb255(_numpy(layout, "box_color")[valid]),
                labels=[OBSTACLE_KINDS[k] for k in kinds], show_labels=False, fill_mode="solid"), static=True)
        valid = _numpy(layout, "cyl_valid").astype(bool)
        if valid.any():
            z = _numpy(layout, "cyl_z_range_m")[valid]
            kinds = _numpy(layout, "cyl_kind")[valid]
            alpha = np.where(kinds == _CANOPY_KIND, CANOPY_ALPHA, _OPAQUE)
            log("world/obstacles/cylinders", rr.Cylinders3D(
                lengths=z[:, 1] - z[:, 0], radii=_numpy(layout, "cyl_radius_m")[valid],
                centers=np.concatenate([_numpy(layout, "cyl_center_m")[valid], z.mean(-1, keepdims=True)], -1),
                colors=_rgb255(_numpy(layout, "cyl_color")[valid], alpha),
                labels=[OBSTACLE_KINDS[k] for k in kinds], show_labels=False, fill_mode="solid"), static=True)
        route = _numpy(layout, "route_xy_m")
        if len(route):
            loop = np.concatenate([route, route[:1]], axis=0)
            strip = np.concatenate([loop, np.full((len(loop), 1), ROUTE_HEIGHT_M)], axis=-1)
            log("world/route", rr.LineStrips3D([strip], colors=[_ROUTE_RGB], radii=[0.04]), static=True)
        mounts = _numpy(layout, "camera_position_m")
        log("world/camera_mounts", rr.Points3D(mounts, colors=[_MOUNT_RGB], radii=[0.12],
                                               labels=[f"camera_{i}" for i in range(len(mounts))]), static=True)
        self._target_height_m = float(_numpy(layout, "target_height_m"))
        self._target_rgb = _rgb255(_numpy(layout, "target_color")[0])
        self._world_logged = True

    # ------------------------------------------------------------------ per step

    def record(self, td: TensorDictBase, *, world: int = 0, step: int | None = None) -> int:
        """Logs one step of world ``world`` (see :func:`~pamc_torchrl.viz.frames.step_frame`).

        Args:
            td: one step of the env, batch ``(B,)`` or ``()``: ``env.step`` output or a rollout slice.
            world: which world of a batched ``td``.
            step: the step index; default: one more than the last one recorded.

        Returns:
            The step index logged.
        """
        step = self._next_step if step is None else int(step)
        self.record_frame(step_frame(td, world=world, step=step))
        return step

    def record_rollout(self, rollout: TensorDictBase, *, world: int = 0) -> int:
        """Logs the first episode of world ``world`` of a ``(B, T)`` (or ``(T,)``) rollout.

        Returns:
            The number of steps logged.
        """
        count = 0
        for frame in rollout_frames(rollout, world):
            self.record_frame(frame)
            count += 1
        return count

    def record_frame(self, frame: StepFrame) -> None:
        """Logs a :class:`StepFrame` at its step."""
        if self._closed:
            raise RuntimeError(f"the recorder of {self.path} is closed")
        if frame.num_cameras != self.num_cameras:
            raise ValueError(f"the frame has {frame.num_cameras} cameras, the recorder was made for "
                             f"{self.num_cameras}")
        if not self._world_logged and self._layout_source is not None:
            layout = self._layout_source()
            if layout is not None:
                self.log_world(layout)
        s = self.stream
        s.set_time("step", sequence=frame.step)
        s.set_time("sim_time", duration=frame.step * self.world_config.target.step_s)
        self._log_target(frame)
        self._log_cameras(frame)
        self._log_scalars(frame)
        self.frames_logged += 1
        self._next_step = frame.step + 1

    def _log_target(self, frame: StepFrame) -> None:
        h, w = self._target_height_m, self.world_config.target.body_width_m
        feet = frame.target_position_m
        self.stream.log("world/target", rr.Boxes3D(centers=[[feet[0], feet[1], h / 2]], half_sizes=[[w / 2, w / 2, h / 2]],
                                                   colors=[self._target_rgb], fill_mode="solid", labels=["target"]))
        self._trail.append(np.array([feet[0], feet[1], ROUTE_HEIGHT_M]))
        if len(self._trail) > 1:
            self.stream.log("world/target_trail", rr.LineStrips3D([np.stack(self._trail)], colors=[_TRAIL_RGB],
                                                                  radii=[0.05]))

    def _resolution(self, frame: StepFrame) -> tuple[int, int]:
        if frame.pixels is not None:
            return int(frame.pixels.shape[1]), int(frame.pixels.shape[2])
        return self.resolution_hw or tuple(self.config.default_resolution_hw)

    def _log_cameras(self, frame: StepFrame) -> None:
        cfg, rig, log = self.config, self.world_config.rig, self.stream.log
        height, width = self._resolution(frame)
        pose = frame.pose
        focal = focal_lengths_px(pose[:, 5], (height, width), rig.fov_h_deg, rig.fov_v_deg)
        rotation = camera_rotation(pose[:, 3], pose[:, 4])
        aim = np.array([*frame.target_position_m[:2], self._target_height_m * AIM_HEIGHT_FRACTION])
        strips, strip_colors = [], []
        for i in range(self.num_cameras):
            ctrl = None if frame.controller is None else int(frame.controller[i])
            color = controller_rgb(ctrl)
            path = f"world/cameras/camera_{i}"
            log(path, rr.Transform3D(translation=pose[i, :3], mat3x3=rotation[i]))
            log(path, rr.Pinhole(focal_length=focal[i], width=width, height=height, camera_xyz=rr.ViewCoordinates.FLU,
                                 image_plane_distance=cfg.frustum_depth_m, color=color,
                                 line_width=cfg.frustum_line_width))
            if cfg.log_images and frame.pixels is not None:
                log(f"{path}/image", self._image(frame.pixels[i]))
            label = f"camera_{i}: {controller_name(ctrl)}, {frame.abs_error_deg[i]:.1f} deg"
            log(f"{path}/controller", rr.Boxes2D(mins=[[0, 0]], sizes=[[width, height]], colors=[color],
                                                 radii=[cfg.border_width_px], labels=[label]))
            strips.append(np.stack([pose[i, :3], aim]))
            strip_colors.append(VISIBILITY_RGB[visibility_state(bool(frame.visible[i]), bool(frame.in_view[i]))])
        log("world/sightlines", rr.LineStrips3D(strips, colors=strip_colors, radii=[cfg.sightline_radius_m]))

    def _image(self, rgb: np.ndarray) -> rr.Image | rr.EncodedImage:
        quality = self.config.jpeg_quality
        if quality is None:
            return rr.Image(rgb)
        ok, jpeg = cv2.imencode(".jpg", rgb[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
        if not ok:
            raise RuntimeError(f"OpenCV could not JPEG-encode an image of shape {rgb.shape}")
        return rr.EncodedImage(contents=jpeg.tobytes(), media_type="image/jpeg")

    def _log_scalars(self, frame: StepFrame) -> None:
        values: dict[str, np.ndarray | None] = {
            "error_deg": frame.abs_error_deg,
            "pitch_error_deg": frame.error_deg[:, 0],
            "yaw_error_deg": frame.error_deg[:, 1],
            "reward": frame.reward,
            "zoom": frame.pose[:, 5],
            "visible": frame.visible.astype(np.float64),
            "controller": None if frame.controller is None else frame.controller.astype(np.float64),
            "switch_prob": frame.switch_prob,
        }
        for name, value in values.items():
            if value is None:
                continue
            for i in range(self.num_cameras):
                self.stream.log(f"plots/{name}/camera_{i}", rr.Scalars(float(value[i])))

    # ------------------------------------------------------------------ life cycle

    def close(self) -> None:
        """Flushes and closes the file (idempotent)."""
        if self._closed:
            return
        self.stream.flush()
        self.stream.disconnect()
        self._closed = True

    def __enter__(self) -> RerunRecorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


# ---------------------------------------------------------------------- reading recordings back


@dataclass
class RecordedEntity:
    """What a recording holds for one entity path.

    Attributes:
        components: ``"Archetype:field"`` names logged at this path.
        rows: logged rows on the timelines (0 for static-only entities).
        static: whether some of its data is static.
    """

    components: set[str] = field(default_factory=set)
    rows: int = 0
    static: bool = False


def recording_contents(path: str | os.PathLike) -> dict[str, RecordedEntity]:
    """Entity paths of an ``.rrd`` file (its first recording) with their components and row counts.

    Examples:
        >>> contents = recording_contents("episode.rrd")  # doctest: +SKIP
        >>> contents["/world/cameras/camera_0"].components  # doctest: +SKIP
        {'Pinhole:image_from_camera', 'Transform3D:mat3x3', ...}
    """
    entities: dict[str, RecordedEntity] = {}
    for chunk in RrdReader(str(path)).stream():
        entry = entities.setdefault(chunk.entity_path, RecordedEntity())
        names = chunk.to_record_batch().schema.names
        entry.components.update(n for n in names if ":" in n)
        if chunk.is_static:
            entry.static = True
        else:
            entry.rows += chunk.num_rows
    return entities


def recorded_values(path: str | os.PathLike, entity_path: str, component: str,
                    timeline: str = "step") -> list[tuple[int | None, list]]:
    """Every logged value of one component of one entity, in timeline order.

    Args:
        path: the ``.rrd`` file.
        entity_path: e.g. ``"/world/cameras/camera_0"`` (the leading ``/`` is optional).
        component: ``"Archetype:field"``, e.g. ``"Pinhole:image_from_camera"``.
        timeline: the sequence timeline to order by (static rows have ``None``).

    Returns:
        ``(time, instances)`` pairs; ``instances`` is the list of the row's values (one per
        logged instance, e.g. a flat column-major 3x3 matrix for ``image_from_camera``).
    """
    entity_path = entity_path if entity_path.startswith("/") else f"/{entity_path}"
    rows: list[tuple[int | None, list]] = []
    for chunk in RrdReader(str(path)).stream():
        if chunk.entity_path != entity_path:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        values = batch.column(component).to_pylist()
        times = batch.column(timeline).to_pylist() if timeline in batch.schema.names else [None] * len(values)
        rows.extend((t, v) for t, v in zip(times, values) if v is not None)
    return sorted(rows, key=lambda row: -1 if row[0] is None else row[0])


def _rerun_cli() -> str:
    beside = Path(sys.executable).with_name("rerun")
    if beside.is_file():
        return str(beside)
    found = shutil.which("rerun")
    if found is None:
        raise FileNotFoundError("the `rerun` command-line tool is not installed (it comes with `pip install rerun-sdk`)")
    return found


def verify_recording(path: str | os.PathLike) -> str:
    """Runs ``rerun rrd verify PATH``.

    Returns:
        The tool's output.

    Raises:
        RuntimeError: the file does not verify (the tool's output is in the message).
    """
    result = subprocess.run([_rerun_cli(), "rrd", "verify", str(path)], capture_output=True, text=True, check=False)
    output = (result.stdout + result.stderr).strip()
    if result.returncode != 0:
        raise RuntimeError(f"`rerun rrd verify {path}` failed (exit {result.returncode}): {output}")
    return output

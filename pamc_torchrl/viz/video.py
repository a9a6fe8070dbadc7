"""MP4 of the camera mosaic: every camera's image with overlays, and a top-down map.

Each frame (:func:`render_mosaic`) is a header line (title, step, simulated time) over a grid of
the ``N`` camera images, scaled up with nearest-neighbour sampling, each with

* a border in the acting controller's colour (vision red, pose blue, grey: unknown);
* its id and controller (top left), the switcher's probability when present (top right);
* the error ``(|d_pitch| + |d_yaw|) / 2`` in degrees (bottom left) and whether the target is
  seen, occluded or out of view (bottom right, green / orange / grey);

and, right of the grid, the :class:`~pamc_torchrl.viz.topdown.TopDownRenderer` map when a layout
is known. Frames are written with OpenCV's ``mp4v`` codec (no external encoder needed).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import TracebackType

import cv2
import numpy as np
from tensordict import TensorDictBase

from pamc_torchrl.viz.frames import StepFrame, rollout_frames, step_frame
from pamc_torchrl.viz.style import (
    VISIBILITY_RGB,
    controller_name,
    controller_rgb,
    rgb_to_bgr,
    visibility_state,
)
from pamc_torchrl.viz.topdown import TopDownConfig, TopDownRenderer
from pamc_torchrl.world.scenarios import Layout
from pamc_torchrl.world.simulation import WorldConfig

__all__ = ["VideoConfig", "render_mosaic", "MosaicVideoWriter", "VideoInfo", "read_video_info"]

_FONT = cv2.FONT_HERSHEY_SIMPLEX
_LINE = cv2.LINE_AA
_TEXT_BGR = (255, 255, 255)
_STRIP_BGR = (0, 0, 0)
_EMPTY_TILE_BGR = (60, 60, 60)
_HEADER_BGR = (25, 25, 25)
_STATE_TEXT = {"seen": "seen", "occluded": "occluded", "out_of_view": "out of view"}


@dataclass
class VideoConfig:
    """How the mosaic video looks."""

    fps: float = 10.0
    """Frames per second; a step is 0.2 s of simulated time, so 10 fps plays at twice real time."""
    tile_height_px: int = 240
    """Each camera image is scaled to this height (its width keeps the image's aspect ratio)."""
    columns: int | None = None
    """Camera tiles per row; ``None``: ``ceil(sqrt(N))``."""
    border_px: int = 5
    """Width of the controller-coloured border of each tile."""
    header_px: int = 26
    """Height of the title line above the mosaic."""
    font_scale: float = 0.5
    """OpenCV font scale of the overlays."""
    top_down: bool = True
    """Add the top-down map right of the camera grid (when a layout is known)."""
    top_down_config: TopDownConfig = field(default_factory=TopDownConfig)
    """Map settings; its ``height_px`` is replaced by the camera grid's height."""
    codec: str = "mp4v"
    """OpenCV FourCC of the MP4 stream."""

    def __post_init__(self) -> None:
        if self.fps <= 0:
            raise ValueError(f"fps={self.fps} must be > 0")
        if self.tile_height_px < 16:
            raise ValueError(f"tile_height_px={self.tile_height_px} must be >= 16")
        if len(self.codec) != 4:
            raise ValueError(f"codec={self.codec!r} must be a four-character code such as 'mp4v'")


def _put_text(img: np.ndarray, text: str, origin: tuple[int, int], scale: float, color=_TEXT_BGR,
              align_right: bool = False) -> None:
    """Text on a dark strip, so it reads on any image."""
    (w, h), base = cv2.getTextSize(text, _FONT, scale, 1)
    x, y = origin
    if align_right:
        x -= w
    cv2.rectangle(img, (x - 2, y - h - 3), (x + w + 2, y + base), _STRIP_BGR, thickness=-1)
    cv2.putText(img, text, (x, y), _FONT, scale, color, 1, _LINE)


def _tile(frame: StepFrame, i: int, size_hw: tuple[int, int], cfg: VideoConfig) -> np.ndarray:
    h, w = size_hw
    if frame.pixels is not None:
        img = cv2.resize(np.ascontiguousarray(frame.pixels[i][..., ::-1]), (w, h), interpolation=cv2.INTER_NEAREST)
    else:
        img = np.full((h, w, 3), _EMPTY_TILE_BGR, dtype=np.uint8)
        _put_text(img, "no image (pose env)", (8, h // 2), cfg.font_scale)
    ctrl = None if frame.controller is None else int(frame.controller[i])
    b = cfg.border_px
    cv2.rectangle(img, (b // 2, b // 2), (w - 1 - b // 2, h - 1 - b // 2), rgb_to_bgr(controller_rgb(ctrl)), b)
    pad, scale = b + 4, cfg.font_scale
    line = int(22 * scale / 0.5)
    _put_text(img, f"cam {i}  {controller_name(ctrl)}", (pad, pad + line - 6), scale)
    if frame.switch_prob is not None:
        _put_text(img, f"p={frame.switch_prob[i]:.2f}", (w - pad, pad + line - 6), scale, align_right=True)
    _put_text(img, f"err {frame.abs_error_deg[i]:.1f} deg", (pad, h - pad), scale)
    state = visibility_state(bool(frame.visible[i]), bool(frame.in_view[i]))
    _put_text(img, _STATE_TEXT[state], (w - pad, h - pad), scale, rgb_to_bgr(VISIBILITY_RGB[state]), align_right=True)
    return img


def _even(n: int) -> int:
    return n + n % 2


def render_mosaic(frame: StepFrame, config: VideoConfig | None = None, top_down: TopDownRenderer | None = None,
                  title: str = "", step_s: float = 0.2) -> np.ndarray:
    """One video frame, BGR ``uint8`` with even height and width.

    Args:
        frame: the step to draw.
        config: layout and overlay settings.
        top_down: a map renderer (its height must equal the camera grid's); ``None``: no map.
        title: left part of the header line.
        step_s: simulated seconds per step (for the header's clock).
    """
    cfg = config or VideoConfig()
    n = frame.num_cameras
    cols = cfg.columns or math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    tile_h = cfg.tile_height_px
    if frame.pixels is not None:
        tile_w = int(round(tile_h * frame.pixels.shape[2] / frame.pixels.shape[1]))
    else:
        tile_w = tile_h
    grid = np.zeros((rows * tile_h, cols * tile_w, 3), dtype=np.uint8)
    for i in range(n):
        r, c = divmod(i, cols)
        grid[r * tile_h:(r + 1) * tile_h, c * tile_w:(c + 1) * tile_w] = _tile(frame, i, (tile_h, tile_w), cfg)
    body = grid
    if top_down is not None:
        panel = top_down.draw(frame)
        if panel.shape[0] != grid.shape[0]:
            raise ValueError(f"the map is {panel.shape[0]} px high, the camera grid {grid.shape[0]} px")
        body = np.concatenate([grid, panel], axis=1)
    height, width = _even(body.shape[0] + cfg.header_px), _even(body.shape[1])
    out = np.full((height, width, 3), _HEADER_BGR, dtype=np.uint8)
    out[cfg.header_px:cfg.header_px + body.shape[0], :body.shape[1]] = body
    header = f"{title}   step {frame.step}   t = {frame.step * step_s:.1f} s" if title else \
        f"step {frame.step}   t = {frame.step * step_s:.1f} s"
    cv2.putText(out, header, (8, cfg.header_px - 8), _FONT, cfg.font_scale, _TEXT_BGR, 1, _LINE)
    return out


class MosaicVideoWriter:
    """Writes an episode's camera mosaic to an MP4 file, frame by frame.

    Args:
        path: the ``.mp4`` file (its folder is created).
        world_config: the env's task constants (field of view, step duration).
        layout: the world's layout for the map panel (batch ``()``, or ``(B,)`` with ``world``);
            ``None``: no map.
        world: row of a batched ``layout``.
        title: shown in every frame's header.
        config: video settings.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> from pamc_torchrl.modules import VirtualTracker
        >>> env = PoseTrackingEnv("garden", seed=0)
        >>> rollout = env.rollout(20, VirtualTracker.from_env(env))
        >>> with MosaicVideoWriter.for_env(env, "/tmp/garden.mp4", title="virtual tracker") as video:
        ...     video.write_rollout(rollout)
        20
    """

    def __init__(self, path: str | os.PathLike, *, world_config: WorldConfig | None = None,
                 layout: Layout | None = None, world: int = 0, title: str = "",
                 config: VideoConfig | None = None) -> None:
        self.path = Path(path)
        self.world_config = world_config or WorldConfig()
        self.config = config or VideoConfig()
        self.title = title
        self.frames_written = 0
        self.frame_size_hw: tuple[int, int] | None = None
        self._layout = None if layout is None else (layout[world] if layout.batch_dims == 1 else layout)
        self._layout_source: Callable[[], Layout | None] | None = None
        self._top_down: TopDownRenderer | None = None
        self._writer: cv2.VideoWriter | None = None
        self._closed = False
        self.path.parent.mkdir(parents=True, exist_ok=True)

    @classmethod
    def for_env(cls, env, path: str | os.PathLike, *, world: int = 0, title: str = "",
                config: VideoConfig | None = None) -> MosaicVideoWriter:
        """A writer for world ``world`` of a tracking env; the layout is read at the first frame."""
        base = getattr(env, "base_env", env)
        writer = cls(path, world_config=base.config, title=title, config=config)

        def layout() -> Layout | None:
            state = base.world.state
            return None if state is None else state.layout[world]

        writer._layout_source = layout
        return writer

    def _open(self, frame: StepFrame) -> None:
        cfg = self.config
        if self._layout is None and self._layout_source is not None:
            self._layout = self._layout_source()
        if cfg.top_down and self._layout is not None:
            rows = math.ceil(frame.num_cameras / (cfg.columns or math.ceil(math.sqrt(frame.num_cameras))))
            map_cfg = replace(cfg.top_down_config, height_px=rows * cfg.tile_height_px)
            self._top_down = TopDownRenderer(self._layout, self.world_config.rig, config=map_cfg)

    def write(self, td: TensorDictBase, *, world: int = 0, step: int | None = None) -> None:
        """Adds one step of world ``world`` (``env.step`` output or a rollout slice)."""
        self.write_frame(step_frame(td, world=world, step=self.frames_written if step is None else step))

    def write_rollout(self, rollout: TensorDictBase, *, world: int = 0) -> int:
        """Adds the first episode of world ``world`` of a ``(B, T)`` rollout; returns the frames added."""
        count = 0
        for frame in rollout_frames(rollout, world):
            self.write_frame(frame)
            count += 1
        return count

    def write_frame(self, frame: StepFrame) -> None:
        """Adds one :class:`StepFrame`."""
        if self._closed:
            raise RuntimeError(f"the video {self.path} is closed")
        if self._writer is None:
            self._open(frame)
        image = render_mosaic(frame, self.config, self._top_down, self.title, self.world_config.target.step_s)
        if self._writer is None:
            h, w = image.shape[:2]
            self._writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*self.config.codec),
                                           self.config.fps, (w, h))
            if not self._writer.isOpened():
                raise RuntimeError(f"OpenCV cannot write {self.path} with codec {self.config.codec!r}")
            self.frame_size_hw = (h, w)
        elif image.shape[:2] != self.frame_size_hw:
            raise ValueError(f"frame {frame.step} is {image.shape[:2]}, the video is {self.frame_size_hw} "
                             "(the image size changed)")
        self._writer.write(image)
        self.frames_written += 1

    def close(self) -> None:
        """Finishes the file (idempotent)."""
        if self._writer is not None:
            self._writer.release()
        self._closed = True

    def __enter__(self) -> MosaicVideoWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


@dataclass
class VideoInfo:
    """What a video file holds, as OpenCV decodes it."""

    frames: int
    """Frames decoded (counted by reading, not from the container's header)."""
    height: int
    width: int
    fps: float


def read_video_info(path: str | os.PathLike) -> VideoInfo:
    """Decodes a video and counts its frames.

    Raises:
        RuntimeError: OpenCV cannot open the file.
    """
    capture = cv2.VideoCapture(str(path))
    if not capture.isOpened():
        raise RuntimeError(f"OpenCV cannot open the video {path}")
    try:
        frames = 0
        while capture.grab():
            frames += 1
        return VideoInfo(frames=frames, height=int(capture.get(cv2.CAP_PROP_FRAME_HEIGHT)),
                         width=int(capture.get(cv2.CAP_PROP_FRAME_WIDTH)), fps=float(capture.get(cv2.CAP_PROP_FPS)))
    finally:
        capture.release()

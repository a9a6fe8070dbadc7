"""Two-stage baselines of the paper: a classical video tracker + a heuristic camera controller.

Paper, section "Compare with Two-stage Methods": each camera runs a video tracker on its own
images, initialised with the ground-truth box at the first frame of an episode and never
re-initialised, and a rule turns the camera toward the tracked box ("when the bounding box is
at the left of the image, the controller outputs a turn-left signal"). Here the rule also
zooms by the box size (zoom in on a small box, out on a large one), since the reward asks for
a distance-dependent zoom.

Trackers (OpenCV, no model files needed; see ``/work/shared/SETUP-NOTES.md``):

* ``tld``: TLD (Kalal et al. 2012), the paper's, ``cv2.legacy.TrackerTLD_create``;
* ``csrt``: CSRT (discriminative correlation filter with channel and spatial reliability),
  the closest available relative of the paper's BACF;
* ``kcf``: KCF; ``mil``: MIL.

The paper's third tracker, DaSiamRPN, cannot be run here: OpenCV's ``TrackerDaSiamRPN``
(like Nano and ViT) needs ONNX weight files that cannot be downloaded on these machines.

The ground-truth box of the first frame (:class:`FirstFrameBoxes`) is the bounding box of the
person's rendered segmentation mask (what an annotator would draw) when enough of the person
is visible, otherwise the projection of the person's body (feet at ``gt_target_position``, head
at the person's height from the env's layout), the "amodal" box of a partly hidden target.
A camera whose first frame has neither (target behind it or outside the image) keeps still
for the whole episode, since the baseline is never re-initialised. Nothing privileged is read
after the first frame.

OpenCV tracker objects are Python state kept inside :class:`TwoStageTracker` (one per world and
camera), so the module is for evaluation with ``env.rollout`` in one process; it cannot be sent
to collector worker processes, and ``deepcopy`` / pickling drops nothing useful.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.world.camera import focal_lengths_px, project_points
from pamc_torchrl.world.reward import RewardConfig
from pamc_torchrl.world.rig import ACTION_DIRECTIONS, ACTION_NAMES, RigConfig
from pamc_torchrl.world.target import TargetConfig

_has_cv2 = importlib.util.find_spec("cv2") is not None


class _LazyCv2:
    """``cv2``, imported on first use: OpenCV is only needed by the classical trackers."""

    def __getattr__(self, name: str) -> Any:
        import cv2 as module

        return getattr(module, name)


cv2 = _LazyCv2()

__all__ = [
    "TRACKER_NAMES", "HeuristicControllerConfig", "heuristic_actions", "make_cv_tracker", "mask_box",
    "projected_body_box", "FirstFrameBoxes", "TwoStageTracker",
]

TRACKER_NAMES: tuple[str, ...] = ("tld", "csrt", "kcf", "mil")
"""Classical trackers that run without model files (``cv2`` contrib build)."""

KEEP_STILL = ACTION_NAMES.index("keep_still")
ZOOM_IN = ACTION_NAMES.index("zoom_in")
ZOOM_OUT = ACTION_NAMES.index("zoom_out")

REFERENCE_PERSON_HEIGHT_M = 1.75
"""Height of the person the zoom rule is tuned for (the garden's walker)."""
DEAD_ZONE_STEP_FRACTION = 0.5
"""The dead zone is this fraction of the image shift one turn makes (so a turn never overshoots it)."""
ZOOM_BAND_LOW = 0.8
"""Zoom in when the box is shorter than this times the height the reward asks for."""
ZOOM_BAND_HIGH = 1.3
"""Zoom out when the box is taller than this times the height the reward asks for."""
MIN_MASK_PIXELS = 4
"""A first-frame segmentation mask with fewer pixels is too small to initialise a tracker on."""
MIN_BOX_PX = 2.0
"""Boxes are widened to at least this many pixels (OpenCV trackers reject empty boxes)."""
MIN_BOX_PX_BY_TRACKER: dict[str, float] = {"mil": 8.0}
"""Larger minimum first boxes, grown about their centre: OpenCV MIL's update does not return for
minutes on a 2 x 4 px box, and takes ~60 ms from 6 px up (measured on the 2-core CI machine)."""
_UNSET = -1


@dataclass
class HeuristicControllerConfig:
    """The rule from a tracked box to an action.

    Box centres are measured from the image centre in half-image units: ``-1`` is the left
    (top) border, ``+1`` the right (bottom) one.

    Attributes:
        dead_zone_x: no horizontal turn while ``|centre_x| <= dead_zone_x``.
        dead_zone_y: no vertical turn while ``|centre_y| <= dead_zone_y``.
        zoom_in_below: a centred box shorter than this fraction of the image height zooms in.
        zoom_out_above: a centred box taller than this fraction of the image height zooms out.
    """

    dead_zone_x: float = 0.134
    dead_zone_y: float = 0.153
    zoom_in_below: float = 0.20
    zoom_out_above: float = 0.33

    def __post_init__(self) -> None:
        if not (0.0 <= self.dead_zone_x < 1.0 and 0.0 <= self.dead_zone_y < 1.0):
            raise ValueError(f"dead zones must be in [0, 1), got {self.dead_zone_x}, {self.dead_zone_y}")
        if not 0.0 < self.zoom_in_below < self.zoom_out_above:
            raise ValueError(f"need 0 < zoom_in_below < zoom_out_above, got {self.zoom_in_below}, "
                             f"{self.zoom_out_above}")

    @classmethod
    def from_rig(cls, rig: RigConfig | None = None, reward: RewardConfig | None = None,
                 person_height_m: float = REFERENCE_PERSON_HEIGHT_M) -> "HeuristicControllerConfig":
        """Thresholds derived from the rig and the reward.

        The dead zone is half the image shift of one turn, ``tan(step) / tan(half_fov)`` (about
        the same at every zoom). The reward's expected zoom ``distance / d_ref`` makes a person of
        height ``h`` appear ``h / (2 d_ref tan(fov_v))`` of the image height; the zoom band is
        ``[ZOOM_BAND_LOW, ZOOM_BAND_HIGH]`` times that.

        Examples:
            >>> c = HeuristicControllerConfig.from_rig()
            >>> round(c.dead_zone_x, 3), round(c.zoom_in_below, 3)
            (0.134, 0.202)
        """
        rig = rig or RigConfig()
        reward = reward or RewardConfig()
        tan_h, tan_v = math.tan(math.radians(rig.fov_h_deg)), math.tan(math.radians(rig.fov_v_deg))
        wanted = person_height_m / (2.0 * reward.zoom_reference_distance_m * tan_v)
        return cls(
            dead_zone_x=DEAD_ZONE_STEP_FRACTION * math.tan(math.radians(rig.yaw_step_deg)) / tan_h,
            dead_zone_y=DEAD_ZONE_STEP_FRACTION * math.tan(math.radians(rig.pitch_step_deg)) / tan_v,
            zoom_in_below=ZOOM_BAND_LOW * wanted,
            zoom_out_above=ZOOM_BAND_HIGH * wanted,
        )


def _turn_table() -> np.ndarray:
    """``table[pitch_sign + 1, yaw_sign + 1]`` = the turn action with those signs (no zoom)."""
    table = np.full((3, 3), KEEP_STILL, dtype=np.int64)
    for action, (pitch, yaw, zoom) in enumerate(ACTION_DIRECTIONS.long().tolist()):
        if zoom == 0:
            table[pitch + 1, yaw + 1] = action
    return table


_TURN_TABLE = _turn_table()


def heuristic_actions(box_xywh: np.ndarray, image_hw: tuple[int, int],
                      config: HeuristicControllerConfig | None = None) -> np.ndarray:
    """The heuristic controller: turn toward the box centre, else zoom by the box height.

    A box left of the dead zone turns left (the image's left is the camera's ``+left``, and
    turning left increases yaw), above it turns up; off-centre in both gives a diagonal. A box
    inside the dead zone zooms in when it is short, out when it is tall, and otherwise keeps
    still. A missing box (any NaN) keeps still.

    Args:
        box_xywh: ``(..., 4)`` boxes ``x, y, w, h`` in pixels (``x`` right, ``y`` down, from
            the top-left corner).
        image_hw: image ``(height, width)`` in pixels.
        config: thresholds (default: :meth:`HeuristicControllerConfig.from_rig`).

    Returns:
        ``(...,)`` int64 action ids (``ACTION_NAMES``).

    Examples:
        >>> a = heuristic_actions(np.array([[2.0, 36, 8, 8], [36.0, 36, 8, 8]]), (80, 80))
        >>> [ACTION_NAMES[i] for i in a]
        ['turn_left', 'zoom_in']
    """
    config = config or HeuristicControllerConfig.from_rig()
    box = np.asarray(box_xywh, dtype=np.float64)
    height, width = image_hw
    x, y, w, h = np.moveaxis(box, -1, 0)
    cx = (x + w / 2) / (width / 2) - 1.0
    cy = (y + h / 2) / (height / 2) - 1.0
    # Target left of centre -> yaw up (turn left); above centre (cy < 0) -> pitch up.
    yaw_sign = np.where(cx < -config.dead_zone_x, 1, np.where(cx > config.dead_zone_x, -1, 0))
    pitch_sign = np.where(cy < -config.dead_zone_y, 1, np.where(cy > config.dead_zone_y, -1, 0))
    action = _TURN_TABLE[pitch_sign + 1, yaw_sign + 1]
    fraction = h / height
    zoom = np.where(fraction < config.zoom_in_below, ZOOM_IN,
                    np.where(fraction > config.zoom_out_above, ZOOM_OUT, KEEP_STILL))
    action = np.where((yaw_sign == 0) & (pitch_sign == 0), zoom, action)
    return np.where(np.isnan(box).any(-1), KEEP_STILL, action).astype(np.int64)


def make_cv_tracker(name: str) -> Any:
    """A fresh OpenCV tracker of ``name`` (one of :data:`TRACKER_NAMES`).

    Raises:
        ImportError: no ``cv2``.
        ValueError: unknown name.
        RuntimeError: the installed ``cv2`` lacks it (the contrib build is needed for TLD/CSRT/KCF).
    """
    if not _has_cv2:
        raise ImportError("two-stage baselines need OpenCV: `make setup` installs opencv-contrib-python-headless")
    factories = {"tld": ("legacy", "TrackerTLD_create"), "csrt": (None, "TrackerCSRT_create"),
                 "kcf": (None, "TrackerKCF_create"), "mil": (None, "TrackerMIL_create")}
    if name not in factories:
        raise ValueError(f"tracker={name!r} is not available; valid trackers: {TRACKER_NAMES} (DaSiamRPN needs "
                         f"ONNX weights that cannot be downloaded here)")
    namespace, factory = factories[name]
    owner = getattr(cv2, namespace, None) if namespace else cv2
    if owner is None or not hasattr(owner, factory):
        raise RuntimeError(f"cv2 {cv2.__version__} lacks {namespace + '.' if namespace else ''}{factory}; install "
                           f"opencv-contrib-python-headless (`make setup`)")
    return getattr(owner, factory)()


def mask_box(mask: np.ndarray, min_pixels: int = MIN_MASK_PIXELS) -> np.ndarray | None:
    """``x, y, w, h`` bounding box of a boolean ``(H, W)`` mask; ``None`` below ``min_pixels``.

    Examples:
        >>> m = np.zeros((8, 8), bool); m[2:5, 3:4] = True
        >>> mask_box(m, min_pixels=1).tolist()
        [3.0, 2.0, 1.0, 3.0]
    """
    if np.count_nonzero(mask) < min_pixels:
        return None
    rows, cols = np.nonzero(mask)
    return np.array([cols.min(), rows.min(), cols.max() - cols.min() + 1, rows.max() - rows.min() + 1],
                    dtype=np.float64)


def projected_body_box(pose: np.ndarray, feet_m: np.ndarray, height_m: float, image_hw: tuple[int, int],
                       fov_h_deg: float, fov_v_deg: float,
                       body_width_m: float = TargetConfig.body_width_m) -> np.ndarray:
    """``(N, 4)`` boxes of a standing person projected into each camera (NaN where not in the image).

    The box spans the projections of the feet and the top of the head vertically, and the
    shoulder width at the body's middle depth horizontally; it is clipped to the image and
    NaN when the body is behind the camera or entirely outside the image.

    Args:
        pose: ``(N, 6)`` camera poses (``POSE_FIELDS``).
        feet_m: ``(3,)`` the person's feet position.
        height_m: the person's height.
        image_hw: image ``(height, width)``.
        fov_h_deg, fov_v_deg: half fields of view at zoom 1.
        body_width_m: shoulder width.
    """
    feet = np.asarray(feet_m, dtype=np.float64)
    head = feet + np.array([0.0, 0.0, height_m])
    middle = feet + np.array([0.0, 0.0, height_m / 2])
    (uv_feet, front_feet), (uv_head, front_head) = (project_points(p, pose, image_hw, fov_h_deg, fov_v_deg)
                                                    for p in (feet, head))
    uv_mid, _ = project_points(middle, pose, image_hw, fov_h_deg, fov_v_deg)
    cam = np.asarray(pose, dtype=np.float64)
    depth = np.linalg.norm(middle[None] - cam[:, :3], axis=-1).clip(min=1e-6)
    half_w = focal_lengths_px(cam[:, 5], image_hw, fov_h_deg, fov_v_deg)[:, 0] * body_width_m / 2 / depth
    height, width = image_hw
    x0, x1 = (uv_mid[:, 0] - half_w).clip(0, width), (uv_mid[:, 0] + half_w).clip(0, width)
    top = np.minimum(uv_head[:, 1], uv_feet[:, 1]).clip(0, height)
    bottom = np.maximum(uv_head[:, 1], uv_feet[:, 1]).clip(0, height)
    box = np.stack([x0, top, x1 - x0, bottom - top], axis=-1)
    empty = ~(front_feet & front_head) | (x1 - x0 <= 0) | (bottom - top <= 0)
    box[empty] = np.nan
    return box


class FirstFrameBoxes:
    """The ground-truth boxes a two-stage tracker is initialised with (first frame only).

    Args:
        image_hw: image ``(height, width)``.
        fov_h_deg, fov_v_deg: half fields of view at zoom 1.
        target_height_m: the person's height per world: a float, or a callable returning a
            ``(B,)`` tensor (e.g. the env layout's ``target_height_m``, read at the first frame).
        segmentation: ``segmentation(world, camera) -> (H, W) bool`` mask of the person in the
            current picture (SAPIEN's), or ``None`` to use the projected body box only.
        min_mask_pixels: the segmentation box is used when the mask has at least this many pixels.

    Examples:
        >>> boxes = FirstFrameBoxes((80, 80), 45.0, 30.0, target_height_m=1.75)
        >>> pose = np.array([[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]])
        >>> boxes(0, pose, np.array([5.0, 0.0, 0.0]))[0].round(1).tolist()
        [38.2, 29.6, 3.6, 24.2]
    """

    def __init__(self, image_hw: tuple[int, int], fov_h_deg: float, fov_v_deg: float,
                 target_height_m: float | Callable[[], torch.Tensor] = REFERENCE_PERSON_HEIGHT_M,
                 segmentation: Callable[[int, int], np.ndarray] | None = None,
                 min_mask_pixels: int = MIN_MASK_PIXELS) -> None:
        self.image_hw = (int(image_hw[0]), int(image_hw[1]))
        self.fov_h_deg, self.fov_v_deg = float(fov_h_deg), float(fov_v_deg)
        self.target_height_m = target_height_m
        self.segmentation = segmentation
        self.min_mask_pixels = int(min_mask_pixels)

    def _height(self, world: int) -> float:
        h = self.target_height_m
        return float(h()[world]) if callable(h) else float(h)

    def __call__(self, world: int, pose: np.ndarray, feet_m: np.ndarray) -> np.ndarray:
        """``(N, 4)`` boxes ``x, y, w, h`` of one world's cameras; NaN rows have no box."""
        boxes = projected_body_box(pose, feet_m, self._height(world), self.image_hw, self.fov_h_deg, self.fov_v_deg)
        if self.segmentation is not None:
            for camera in range(boxes.shape[0]):
                seg_box = mask_box(self.segmentation(world, camera), self.min_mask_pixels)
                if seg_box is not None:
                    boxes[camera] = seg_box
        return boxes


class TwoStageTracker(TensorDictModuleBase):
    """Per-camera OpenCV tracker + :func:`heuristic_actions`, as a TensorDict module.

    At the first step of an episode (``is_init``, from TorchRL's ``InitTracker``; without it,
    the first call after construction or :meth:`reset_state`) each camera's tracker is
    initialised on the current image with the :class:`FirstFrameBoxes` box; afterwards only the
    images are read. A camera without a first-frame box, or whose tracker reports a failure,
    keeps still. An OpenCV error inside ``update`` (CSRT raises once its search window has left the
    image) counts as a failure of that step.

    Args:
        tracker: one of :data:`TRACKER_NAMES`.
        first_frame_boxes: the initialisation boxes.
        controller: the box -> action rule (default: :meth:`HeuristicControllerConfig.from_rig`).
        upscale: images (and boxes) are enlarged by this integer factor before tracking; small
            renders give OpenCV's trackers too few pixels.
        in_keys: ``[pixels, pose, gt_target_position, is_init]``; ``pose`` and the target
            position are read at the first frame only.
        out_keys: ``[action]``.

    Attributes:
        stats: counters over the module's life: ``initialised`` / ``uninitialised`` camera
            episodes, ``tracked`` / ``lost`` camera-steps (tracker updates that succeeded / failed).

    Examples:
        >>> from pamc_torchrl.envs import SapienTrackingEnv
        >>> from torchrl.envs import InitTracker, TransformedEnv
        >>> base = SapienTrackingEnv("garden", resolution=(64, 64), seed=0)
        >>> policy = TwoStageTracker.from_env(base, "csrt")
        >>> td = TransformedEnv(base, InitTracker()).rollout(10, policy)  # doctest: +SKIP
    """

    def __init__(
        self,
        tracker: str,
        first_frame_boxes: FirstFrameBoxes,
        controller: HeuristicControllerConfig | None = None,
        upscale: int = 1,
        in_keys: Sequence = (keys.PIXELS, keys.POSE, keys.GT_TARGET_POSITION, keys.IS_INIT),
        out_keys: Sequence = (keys.ACTION,),
    ) -> None:
        super().__init__()
        make_cv_tracker(tracker)  # fail early on a missing tracker
        if int(upscale) != upscale or upscale < 1:
            raise ValueError(f"upscale={upscale!r} must be an integer >= 1")
        self.tracker_name = tracker
        self.first_frame_boxes = first_frame_boxes
        self.controller = controller or HeuristicControllerConfig.from_rig()
        self.upscale = int(upscale)
        self.in_keys = list(in_keys)
        self.out_keys = list(out_keys)
        if len(self.in_keys) != 4 or len(self.out_keys) != 1:
            raise ValueError(f"TwoStageTracker needs 4 in_keys (pixels, pose, gt_target_position, is_init) and "
                             f"1 out_key, got in_keys={self.in_keys}, out_keys={self.out_keys}")
        self.stats = {"initialised": 0, "uninitialised": 0, "tracked": 0, "lost": 0}
        self.reset_state()

    @classmethod
    def from_env(cls, env, tracker: str, **kwargs) -> "TwoStageTracker":
        """A two-stage tracker for a :class:`~pamc_torchrl.envs.SapienTrackingEnv` (or any env with
        ``resolution`` and ``config.rig``): person heights from its layout, first-frame boxes from
        its segmentation when it has SAPIEN scenes."""
        rig = env.config.rig
        scenes = getattr(env, "scenes", None)
        segmentation = (lambda world, camera: env.scenes[world].segmentation(camera)) if scenes else None
        boxes = FirstFrameBoxes(env.resolution, rig.fov_h_deg, rig.fov_v_deg,
                                target_height_m=lambda: env.world.state.layout.target_height_m,
                                segmentation=segmentation)
        kwargs.setdefault("controller", HeuristicControllerConfig.from_rig(rig, env.config.reward))
        return cls(tracker, boxes, **kwargs)

    def reset_state(self) -> None:
        """Drops every tracker; the next call initialises all worlds."""
        self._trackers: list[list[Any]] = []

    def _frame(self, image_hwc: np.ndarray) -> np.ndarray:
        frame = np.ascontiguousarray(image_hwc[..., ::-1])  # the env's (H, W, 3) RGB -> OpenCV's BGR
        if self.upscale > 1:
            frame = cv2.resize(frame, None, fx=self.upscale, fy=self.upscale, interpolation=cv2.INTER_LINEAR)
        return frame

    def _initialise(self, world: int, frames: list[np.ndarray], pose: np.ndarray, feet_m: np.ndarray) -> np.ndarray:
        boxes = self.first_frame_boxes(world, pose, feet_m)
        trackers: list[Any] = []
        for camera, frame in enumerate(frames):
            box = boxes[camera]
            if np.isnan(box).any():
                trackers.append(None)
                self.stats["uninitialised"] += 1
                continue
            x, y, w, h = (box * self.upscale).tolist()
            grown = MIN_BOX_PX_BY_TRACKER.get(self.tracker_name)
            if grown is not None:  # keep the box centred on the person
                x, y = x - max(grown - w, 0.0) / 2, y - max(grown - h, 0.0) / 2
                w, h = max(w, grown), max(h, grown)
            w, h = max(w, MIN_BOX_PX), max(h, MIN_BOX_PX)
            cv_tracker = make_cv_tracker(self.tracker_name)
            cv_tracker.init(frame, (int(round(x)), int(round(y)), int(round(w)), int(round(h))))
            trackers.append(cv_tracker)
            self.stats["initialised"] += 1
        self._trackers[world] = trackers
        return boxes

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        pixels_key, pose_key, target_key, init_key = self.in_keys
        pixels = tensordict.get(pixels_key)
        B, N = pixels.shape[:2]
        image_hw = tuple(pixels.shape[-3:-1])  # (B, N, H, W, 3)
        is_init = tensordict.get(init_key, None)
        if is_init is None:
            fresh = np.full(B, len(self._trackers) != B)
        else:
            fresh = is_init.reshape(B, -1).any(-1).cpu().numpy()
        if len(self._trackers) != B:
            self._trackers = [[None] * N for _ in range(B)]
            fresh[:] = True
        images = pixels.detach().cpu().numpy()
        boxes = np.full((B, N, 4), np.nan)
        for world in range(B):
            frames = [self._frame(images[world, camera]) for camera in range(N)]
            if fresh[world]:
                pose = tensordict.get(pose_key)[world].detach().cpu().numpy()
                feet = tensordict.get(target_key)[world].detach().cpu().numpy()
                boxes[world] = self._initialise(world, frames, pose, feet)
                continue
            for camera, cv_tracker in enumerate(self._trackers[world]):
                if cv_tracker is None:
                    continue
                try:
                    ok, box = cv_tracker.update(frames[camera])
                except cv2.error:  # CSRT asserts once its search window has left the image
                    ok, box = False, None
                self.stats["tracked" if ok else "lost"] += 1
                if ok:
                    boxes[world, camera] = np.asarray(box, dtype=np.float64) / self.upscale
        action = torch.from_numpy(heuristic_actions(boxes, image_hw, self.controller))
        return tensordict.set(self.out_keys[0], action.to(pixels.device))

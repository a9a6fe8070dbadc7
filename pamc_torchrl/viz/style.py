"""Colours and names shared by the recordings and the videos, so both read the same.

The paper's figure colours the acting controller of each camera: red for the vision-based
controller, blue for the pose-based one. A policy that writes no ``("agents", "controller")``
(e.g. the VirtualTracker alone) is drawn in a neutral grey.
"""

from __future__ import annotations

from pamc_torchrl.modules.policy import POSE_SIDE, VISION_SIDE

__all__ = [
    "RGB",
    "VISION_RGB",
    "POSE_RGB",
    "UNKNOWN_CONTROLLER_RGB",
    "CONTROLLER_NAMES",
    "controller_rgb",
    "controller_name",
    "VISIBILITY_RGB",
    "visibility_state",
    "camera_rgb",
    "rgb_to_bgr",
]

RGB = tuple[int, int, int]

VISION_RGB: RGB = (225, 35, 35)
"""The vision-based controller acted (paper: red)."""
POSE_RGB: RGB = (40, 100, 240)
"""The pose-based controller acted (paper: blue)."""
UNKNOWN_CONTROLLER_RGB: RGB = (190, 190, 190)
"""The policy wrote no controller id."""

CONTROLLER_NAMES: dict[int, str] = {VISION_SIDE: "vision", POSE_SIDE: "pose"}

#: Colour of a camera's line of sight by what it sees of the target.
VISIBILITY_RGB: dict[str, RGB] = {
    "seen": (60, 200, 60),
    "occluded": (245, 160, 20),
    "out_of_view": (150, 150, 150),
}

_CAMERA_PALETTE: tuple[RGB, ...] = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
    (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207),
)
"""Matplotlib's tab10: one colour per camera in the time series."""


def controller_rgb(controller: int | None) -> RGB:
    """Red (vision), blue (pose) or grey (``None`` / unknown id)."""
    if controller == VISION_SIDE:
        return VISION_RGB
    if controller == POSE_SIDE:
        return POSE_RGB
    return UNKNOWN_CONTROLLER_RGB


def controller_name(controller: int | None, unknown: str = "n/a") -> str:
    """``"vision"``, ``"pose"`` or ``unknown``."""
    return CONTROLLER_NAMES.get(controller, unknown) if controller is not None else unknown


def visibility_state(visible: bool, in_view: bool) -> str:
    """``"seen"``, ``"occluded"`` (in the field of view but hidden) or ``"out_of_view"``."""
    if visible:
        return "seen"
    return "occluded" if in_view else "out_of_view"


def camera_rgb(index: int) -> RGB:
    """A distinct colour per camera index (cycles after 10)."""
    return _CAMERA_PALETTE[index % len(_CAMERA_PALETTE)]


def rgb_to_bgr(rgb: RGB) -> RGB:
    """OpenCV draws in BGR order."""
    return rgb[2], rgb[1], rgb[0]

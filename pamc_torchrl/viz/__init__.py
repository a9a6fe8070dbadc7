"""Recordings and videos of episodes: rerun-sdk ``.rrd`` files and MP4 camera mosaics.

* :class:`RerunRecorder`: the 3D world, every camera's frustum (pose + zoom) and image, the
  acting controller (vision red, pose blue), switcher output, errors and rewards over time.
* :class:`MosaicVideoWriter`: an MP4 of the camera images with the same overlays and a
  top-down map (:class:`TopDownRenderer`).

Both consume :class:`StepFrame` (one world's step read from an env TensorDict), so they work
step by step in a loop or on a finished rollout.

Names load on first use (PEP 562): ``import pamc_torchrl.viz`` does not import rerun-sdk or OpenCV
until a recorder or a video writer is asked for. The cameras' pinhole model the recordings draw is
:mod:`pamc_torchrl.world.camera`.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "BYTES_PER_MB": "episode",
    "fixed_map_layout": "episode",
    "write_episode": "episode",
    "StepFrame": "frames",
    "episode_length": "frames",
    "rollout_frames": "frames",
    "step_frame": "frames",
    "SERIES": "recorder",
    "RecordedEntity": "recorder",
    "RecorderConfig": "recorder",
    "RerunRecorder": "recorder",
    "recorded_values": "recorder",
    "recording_contents": "recorder",
    "verify_recording": "recorder",
    "POSE_RGB": "style",
    "UNKNOWN_CONTROLLER_RGB": "style",
    "VISION_RGB": "style",
    "controller_rgb": "style",
    "TopDownConfig": "topdown",
    "TopDownRenderer": "topdown",
    "MosaicVideoWriter": "video",
    "VideoConfig": "video",
    "VideoInfo": "video",
    "read_video_info": "video",
    "render_mosaic": "video",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f"pamc_torchrl.viz.{_EXPORTS[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pamc_torchrl.viz' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)

"""Recordings and videos of episodes: rerun-sdk ``.rrd`` files and MP4 camera mosaics.

* :class:`RerunRecorder`: the 3D world, every camera's frustum (pose + zoom) and image, the
  acting controller (vision red, pose blue), switcher output, errors and rewards over time.
* :class:`MosaicVideoWriter`: an MP4 of the camera images with the same overlays and a
  top-down map (:class:`TopDownRenderer`).

Both consume :class:`StepFrame` (one world's step read from an env TensorDict), so they work
step by step in a loop or on a finished rollout.
"""

from pamc_torchrl.viz.camera import camera_rotation, focal_lengths_px, project_points
from pamc_torchrl.viz.episode import BYTES_PER_MB, fixed_map_layout, write_episode
from pamc_torchrl.viz.frames import StepFrame, episode_length, rollout_frames, step_frame
from pamc_torchrl.viz.recorder import (
    SERIES,
    RecordedEntity,
    RecorderConfig,
    RerunRecorder,
    recorded_values,
    recording_contents,
    verify_recording,
)
from pamc_torchrl.viz.style import POSE_RGB, UNKNOWN_CONTROLLER_RGB, VISION_RGB, controller_rgb
from pamc_torchrl.viz.topdown import TopDownConfig, TopDownRenderer
from pamc_torchrl.viz.video import MosaicVideoWriter, VideoConfig, VideoInfo, read_video_info, render_mosaic

__all__ = [
    "camera_rotation", "focal_lengths_px", "project_points",
    "BYTES_PER_MB", "fixed_map_layout", "write_episode",
    "StepFrame", "episode_length", "rollout_frames", "step_frame",
    "SERIES", "RecordedEntity", "RecorderConfig", "RerunRecorder", "recorded_values", "recording_contents",
    "verify_recording",
    "POSE_RGB", "UNKNOWN_CONTROLLER_RGB", "VISION_RGB", "controller_rgb",
    "TopDownConfig", "TopDownRenderer",
    "MosaicVideoWriter", "VideoConfig", "VideoInfo", "read_video_info", "render_mosaic",
]

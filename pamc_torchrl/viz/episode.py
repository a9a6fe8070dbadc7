"""One call for the recipes: an episode of a finished rollout to a ``.rrd`` recording and/or an MP4.

``recipes/demo.py`` and ``recipes/evaluate.py ... record=PATH.rrd video=PATH.mp4`` both use
:func:`write_episode`, so their artefacts are made the same way.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys
from pamc_torchrl.viz.recorder import RecorderConfig, RerunRecorder, verify_recording
from pamc_torchrl.viz.video import MosaicVideoWriter, VideoConfig, read_video_info
from pamc_torchrl.world.maps import resolve_scenario
from pamc_torchrl.world.scenarios import Layout, Scenario
from pamc_torchrl.world.simulation import WorldConfig

__all__ = ["write_episode", "fixed_map_layout", "BYTES_PER_MB"]

BYTES_PER_MB = 1e6


def fixed_map_layout(scenario: str | Scenario, num_cameras: int) -> Layout | None:
    """The layout of a fixed (test) map, which every episode shares; ``None`` for a randomised map.

    A rollout does not carry its worlds' layouts; for ``garden`` and ``urban_city`` it can be
    rebuilt exactly, for ``random_room`` it cannot (it is re-drawn at every reset).
    """
    scenario = resolve_scenario(scenario)
    if scenario.training:
        return None
    return scenario.sample(1, int(num_cameras), torch.Generator(), torch.device("cpu"))[0]


def write_episode(
    rollout: TensorDictBase,
    *,
    world_config: WorldConfig | None = None,
    layout: Layout | None = None,
    world: int = 0,
    rrd_path: str | os.PathLike | None = None,
    mp4_path: str | os.PathLike | None = None,
    description: str = "",
    title: str = "",
    recorder_config: RecorderConfig | None = None,
    video_config: VideoConfig | None = None,
    verify: bool = True,
) -> dict[str, dict[str, Any]]:
    """Writes the first episode of world ``world`` of a rollout.

    Args:
        rollout: ``(B, T)`` rollout of a tracking env.
        world_config: the env's task constants (``env.config``); default ``WorldConfig()``.
        layout: the world's layout (batch ``()`` or ``(B,)``); ``None``: no static world, no map.
        world: which world.
        rrd_path: rerun recording to write (``None``: none).
        mp4_path: video to write (``None``: none).
        description: markdown shown in the recording.
        title: header of the video frames.
        recorder_config, video_config: drawing settings.
        verify: check the recording with ``rerun rrd verify``.

    Returns:
        ``{"recording": {...}, "video": {...}}`` (those written): ``path``, ``mb``, ``frames``,
        and the video's ``width`` / ``height``.
    """
    artefacts: dict[str, dict[str, Any]] = {}
    num_cameras = rollout.get(keys.POSE).shape[-2]
    if rrd_path is not None:
        path = Path(rrd_path)
        pixels = rollout.get(keys.PIXELS, None)
        recorder = RerunRecorder(path, num_cameras=num_cameras, world_config=world_config, layout=layout, world=world,
                                 resolution_hw=None if pixels is None else tuple(pixels.shape[-3:-1]),
                                 description=description, config=recorder_config)
        with recorder:
            frames = recorder.record_rollout(rollout, world=world)
        if verify:
            verify_recording(path)
        artefacts["recording"] = {"path": str(path), "mb": path.stat().st_size / BYTES_PER_MB, "frames": frames}
    if mp4_path is not None:
        path = Path(mp4_path)
        with MosaicVideoWriter(path, world_config=world_config, layout=layout, world=world, title=title,
                               config=video_config) as video:
            video.write_rollout(rollout, world=world)
        info = read_video_info(path)
        artefacts["video"] = {"path": str(path), "mb": path.stat().st_size / BYTES_PER_MB, "frames": info.frames,
                              "width": info.width, "height": info.height}
    return artefacts

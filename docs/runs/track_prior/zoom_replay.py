"""Open loop only: :mod:`replay` with the zoom read as a range only up to a zoom cap.

    python docs/runs/track_prior/zoom_replay.py TRACE.pt [TRACE.pt ...]

The vision controller zooms a far person in too little: on the platform traces a seeing camera 30 m or more away
whose zoom is inside the rig's range reads a median 18 m against a true 35 m, and the range prior pulls the estimate
toward the camera. This replays the memory with the zoom taken as a range only at or below each cap (3.3, the rig's
top, is the shipped reading) and prints the aim error of the memory's point where it drives. A candidate for a
closed-loop rule, not a result.
"""

from __future__ import annotations

import sys

import torch
from estimate_error import load
from replay import aim_error

import pamc_torchrl.modules.memory as memory_module
from pamc_torchrl.modules import baselines
from pamc_torchrl.world.rig import RigConfig

CAPS = (3.3, 2.5, 2.0, 1.5)


def capped_triangulate_poses(max_zoom: float):
    """``triangulate_poses`` whose zoom says a range only at or below ``max_zoom``: a camera zoomed in further is
    handed over at the rig's top zoom, where the zoom says nothing."""

    def triangulate(pose, label, **kwargs):
        top = (kwargs.get("zoom_range") or RigConfig().zoom_range)[1]
        zoom = pose[..., 5:6]
        pose = torch.cat([pose[..., :5], torch.where(zoom > max_zoom, torch.full_like(zoom, top), zoom)], dim=-1)
        return baselines.triangulate_poses(pose, label, **kwargs)

    return triangulate


def main(paths: list[str]) -> None:
    traces = load(paths)
    for cap in CAPS:
        memory_module.triangulate_poses = capped_triangulate_poses(cap)
        error = aim_error(traces, 0.3)
        print(f"zoom read as a range up to {cap}, track prior 0.3: aim error {error.mean():.2f} deg on {error.numel()} steps")


if __name__ == "__main__":
    main(sys.argv[1:])

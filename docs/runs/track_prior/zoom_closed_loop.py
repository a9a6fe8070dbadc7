"""Closed loop on one batch: :mod:`trace` with the memory reading the zoom as a range only up to a cap.

    .venv/bin/python docs/runs/track_prior/zoom_closed_loop.py CAP GENERATOR SEED WORLDS OUT.pt [SYSTEM]

The memory's estimator is swapped for :func:`zoom_replay.capped_triangulate_poses` (the library is unchanged), then
the study's ``trace.py`` runs the batch. A study of the next lever, not a shipped setting.
"""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

from zoom_replay import capped_triangulate_poses

import pamc_torchrl.modules.memory as memory_module


def main(cap: str, *args: str) -> None:
    memory_module.triangulate_poses = capped_triangulate_poses(float(cap))
    runpy.run_path(str(Path(__file__).with_name("trace.py")), run_name="study_trace")["main"](*args)


if __name__ == "__main__":
    main(*sys.argv[1:])

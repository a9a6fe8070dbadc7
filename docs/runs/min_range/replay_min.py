"""Open loop only: the memory replayed on trace files, the zoom read three ways.

    python docs/runs/min_range/replay_min.py TRACE.pt [TRACE.pt ...]

``TRACE.pt``: ``../track_prior/trace.py`` files. Prints the aim error of the memory's point where it drives
(``../track_prior/replay.py``'s measure) with the zoom read as the distance (release 0.14), as a range only up to
zoom 2 (``../track_prior/zoom_replay.py``) and as a least distance (``zoom_is_minimum_range``). Ranks estimators; the
closed loop decides.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "track_prior"))

from estimate_error import load  # noqa: E402
from replay import aim_error  # noqa: E402
from zoom_replay import capped_triangulate_poses  # noqa: E402

import pamc_torchrl.modules.memory as memory_module  # noqa: E402
from pamc_torchrl.modules import baselines  # noqa: E402


def main(paths: list[str]) -> None:
    traces = load(paths)
    readings = (("the distance (release 0.14)", baselines.triangulate_poses, False),
                ("a range only up to zoom 2", capped_triangulate_poses(2.0), False),
                ("a least distance", baselines.triangulate_poses, True))
    for name, estimator, minimum in readings:
        memory_module.triangulate_poses = estimator
        error = aim_error(traces, 0.3, zoom_is_minimum_range=minimum)
        print(f"zoom read as {name}: aim error {error.mean():.2f} deg (median {error.median():.2f}) "
              f"on {error.numel()} steps")


if __name__ == "__main__":
    main(sys.argv[1:])

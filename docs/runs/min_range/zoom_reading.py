"""How far the seeing cameras' zoom says the person is, against how far they are, by distance.

    python docs/runs/min_range/zoom_reading.py TRACE.pt [TRACE.pt ...]

``TRACE.pt``: ``../track_prior/trace.py`` files. Over the camera-steps called seeing that truly see, prints the share
whose zoom is inside the rig's range (read as a distance) and the reading over the true distance (median, p10, p90).
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "track_prior"))

from estimate_error import load  # noqa: E402

from pamc_torchrl.world.reward import RewardConfig, distance_from_zoom  # noqa: E402
from pamc_torchrl.world.rig import RigConfig  # noqa: E402

BINS_M = ((0, 5), (5, 10), (10, 15), (15, 20), (20, 30), (30, float("inf")))


def main(paths: list[str]) -> None:
    t = load(paths)
    pose = t["pose"]
    seen = (t["label"].squeeze(-1) > 0.5) & (t["visible"].squeeze(-1) > 0.5)
    distance = (pose[..., :3] - t["person"][:, :, None]).norm(dim=-1)[seen]
    reading, informative = distance_from_zoom(pose[..., 5], RewardConfig(), RigConfig().zoom_range)
    reading, informative = reading[seen], informative[seen]
    print("| true distance | camera-steps | zoom read as a range | read / true, median | p10 | p90 |")
    print("|---|---|---|---|---|---|")
    for low, high in BINS_M:
        inside = (distance >= low) & (distance < high)
        read = inside & informative
        if not read.any():
            continue
        ratio = reading[read] / distance[read]
        print(f"| {low}-{high} m | {int(inside.sum())} | {read.sum() / inside.sum():.0%} | {ratio.median():.2f} | "
              f"{ratio.quantile(0.1):.2f} | {ratio.quantile(0.9):.2f} |")


if __name__ == "__main__":
    main(sys.argv[1:])

"""Curves of a `schedule=a2c_warmup` run (recipes/train_vision.py): critic loss, switcher BCE, the batch's error
and, in the joint stage, the regulariser and entropy, against world-steps over all its stages.

    python docs/runs/a2c_warmup/plot.py RUN_DIR OUT.png
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = (("loss_critic", "critic loss"), ("loss_switcher", "switcher BCE"), ("error_all_deg", "batch error (deg)"),
          ("reference_kl", "KL to the start policy"), ("entropy", "entropy"))


def rows(run: Path) -> list[dict[str, float]]:
    """Every stage's metrics.csv in order, world-steps counted across stages."""
    out, offset = [], 0.0
    for metrics in sorted(run.glob("stages/*/metrics.csv")):
        last = 0.0
        for r in csv.DictReader(metrics.open()):
            row = {k: float(v) for k, v in r.items() if v not in ("", None)}
            last = row["frames"]
            row["world_steps"] = offset + last
            out.append(row)
        offset += last
    return out


def running_mean(values: list[float], width: int = 25) -> list[float]:
    return [sum(values[max(0, i - width + 1):i + 1]) / (i + 1 - max(0, i - width + 1)) for i in range(len(values))]


def main(run: str, out: str) -> None:
    data = rows(Path(run))
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(7, 2.0 * len(PANELS)), sharex=True)
    for ax, (key, label) in zip(axes, PANELS):
        points = [(r["world_steps"], r[key]) for r in data if key in r]
        if points:
            x, y = zip(*points)
            ax.plot(x, y, lw=0.5, alpha=0.4, color="tab:blue")
            ax.plot(x, running_mean(list(y)), lw=1.5, color="tab:blue")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("world-steps (all stages)")
    fig.tight_layout()
    fig.savefig(out, dpi=90)


if __name__ == "__main__":
    main(*sys.argv[1:3])

"""Curves of `recipes/train_vision.py` runs side by side (schedule=a2c_warmup against schedule=more_dagger):
reward where vision acted, critic loss, entropy, switcher BCE, the KL to the start policy and the in-training
validation error per map, against world-steps over all of a run's stages.

    python docs/runs/a2c_warmup/plot.py OUT.png NAME=RUN_DIR [NAME=RUN_DIR ...]
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = (("reward_vision", "reward (vision-driven)"), ("loss_critic", "critic loss"), ("entropy", "entropy"),
          ("loss_switcher", "switcher BCE"), ("reference_kl", "KL to the start policy"))
EVAL_MAPS = ("random_room", "office", "car_park")


def rows(run: Path) -> list[dict[str, float]]:
    """Every stage's metrics.csv in order, world-steps counted across stages (a run without stages: its metrics.csv)."""
    out, offset = [], 0.0
    for metrics in sorted(run.glob("stages/*/metrics.csv")) or [run / "metrics.csv"]:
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


def main(out: str, runs: list[str]) -> None:
    named = [(a.split("=", 1)[0], rows(Path(a.split("=", 1)[1]))) for a in runs]
    panels = [*PANELS, *((f"eval_{m}_error_deg", f"{m} error (deg, 4 worlds)") for m in EVAL_MAPS)]
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 1.8 * len(panels)), sharex=True)
    for ax, (key, label) in zip(axes, panels):
        for (name, data), colour in zip(named, ("tab:blue", "tab:orange", "tab:green", "tab:red")):
            points = [(r["world_steps"], r[key]) for r in data if key in r]
            if not points:
                continue
            x, y = zip(*points)
            if key.startswith("eval_"):
                ax.plot(x, y, "o-", lw=1.2, ms=3, color=colour, label=name)
            else:
                ax.plot(x, y, lw=0.5, alpha=0.3, color=colour)
                ax.plot(x, running_mean(list(y)), lw=1.5, color=colour, label=name)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("world-steps (all stages)")
    fig.tight_layout()
    fig.savefig(out, dpi=80)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])

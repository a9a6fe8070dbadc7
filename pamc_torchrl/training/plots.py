"""Training curves from the CSV log."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path

from pamc_torchrl.training.csvlog import read_csv_log

__all__ = ["plot_training_curve", "plot_vision_curve", "dagger_to_a2c_frames"]

_SMOOTHING_WINDOW = 10
"""Iterations averaged in the training-batch curves."""


def _smooth(values: list[float], window: int) -> list[float]:
    out, acc = [], []
    for v in values:
        acc.append(v)
        acc = acc[-window:]
        finite = [a for a in acc if not math.isnan(a)]
        out.append(sum(finite) / len(finite) if finite else math.nan)
    return out


def plot_training_curve(csv_path: str | os.PathLike, png_path: str | os.PathLike, *,
                        references: Mapping[str, Mapping[str, float]] | None = None,
                        title: str = "Phase 1: pose controller (gated A2C)") -> Path:
    """Reward and pose-camera Mean Error versus frames.

    Args:
        csv_path: the training log (``frames``, ``reward_pose``, ``error_pose_deg`` and
            ``eval_<map>_error_pose_deg`` columns).
        png_path: the figure.
        references: ``{label: {map: error_deg}}`` drawn as dashed lines (e.g. oracle, triangulation).
        title: figure title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = read_csv_log(csv_path)
    frames = [f / 1e6 for f in log["frames"]]
    fig, (ax_r, ax_e) = plt.subplots(1, 2, figsize=(11, 4))
    ax_r.plot(frames, _smooth(log["reward_pose"], _SMOOTHING_WINDOW), label="pose cameras (random_room, sampled)")
    ax_r.plot(frames, _smooth(log["reward_all"], _SMOOTHING_WINDOW), label="all cameras", alpha=0.6)
    ax_r.set_xlabel("frames (M world-steps)")
    ax_r.set_ylabel("reward per camera-step")
    ax_r.legend(fontsize=8)
    ax_r.grid(alpha=0.3)

    ax_e.plot(frames, _smooth(log["error_pose_deg"], _SMOOTHING_WINDOW), label="train batch (random_room)", alpha=0.6)
    colours = {}
    for key in log:
        if key.startswith("eval_") and key.endswith("_error_pose_deg"):
            name = key[len("eval_"):-len("_error_pose_deg")]
            points = [(f, v) for f, v in zip(frames, log[key]) if not math.isnan(v)]
            if points:
                line, = ax_e.plot(*zip(*points), marker="o", ms=3, label=f"{name} (eval, deterministic)")
                colours[name] = line.get_color()
    for (label, per_map), style in zip((references or {}).items(), ("--", ":", "-.")):
        for name, value in per_map.items():
            ax_e.axhline(value, ls=style, lw=1, color=colours.get(name, "grey"), label=f"{label} {name}")
    ax_e.set_yscale("log")
    ax_e.set_xlabel("frames (M world-steps)")
    ax_e.set_ylabel("Mean Error of blind cameras (deg)")
    ax_e.legend(fontsize=7)
    ax_e.grid(alpha=0.3, which="both")
    return save_figure(fig, title, png_path)


def save_figure(fig, title: str, png_path: str | os.PathLike) -> Path:
    """Titles, lays out and writes a training-curve figure to ``png_path`` (parents created), then closes it."""
    import matplotlib.pyplot as plt

    fig.suptitle(title)
    fig.tight_layout()
    png_path = Path(png_path)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png_path, dpi=110)
    plt.close(fig)
    return png_path


def dagger_to_a2c_frames(log: dict[str, list[float]]) -> list[float]:
    """Frames of a phase-2 log (``read_csv_log`` of ``metrics.csv``) where DAgger hands over to A2C.

    The switch is where the logged ``dagger_stage`` flag drops from 1 to 0, not where beta reaches
    0: a DAgger stage may run with beta 0 (the learner driving alone) and still imitate.
    """
    stage, frames = log.get("dagger_stage", []), log.get("frames", [])
    return [f for f, d, d_next in zip(frames, stage, stage[1:]) if d > 0 and d_next == 0]


def plot_vision_curve(csv_path: str | os.PathLike, png_path: str | os.PathLike, *,
                      title: str = "Phase 2: vision controller + learned switcher (SAPIEN random_room)") -> Path:
    """Training batch and periodic evaluation of a phase-2 run versus frames.

    Left: Mean Error of all cameras in the training batches (random_room) and of the
    deterministic evaluations per map. Right: switcher accuracy (training batch, evaluation) and
    the imitation accuracy of the DAgger stage.

    Args:
        csv_path: the ``metrics.csv`` of ``recipes/train_vision.py``.
        png_path: the figure.
        title: figure title.
    """
    import math

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pamc_torchrl.training.csvlog import read_csv_log

    log = read_csv_log(csv_path)
    frames = [f / 1e3 for f in log["frames"]]
    fig, (ax_e, ax_s) = plt.subplots(1, 2, figsize=(11, 4))
    ax_e.plot(frames, _smooth(log["error_all_deg"], _SMOOTHING_WINDOW), label="train batch, all cameras", alpha=0.7)
    ax_e.plot(frames, _smooth(log["error_vision_deg"], _SMOOTHING_WINDOW), label="train batch, vision-driven",
              alpha=0.7)
    for key in log:
        if key.startswith("eval_") and key.endswith("_error_deg"):
            points = [(f, v) for f, v in zip(frames, log[key]) if not math.isnan(v)]
            if points:
                ax_e.plot(*zip(*points), marker="o", ms=3, label=f"{key[5:-10]} (eval, deterministic)")
    switch = [f / 1e3 for f in dagger_to_a2c_frames(log)]
    for ax in (ax_e, ax_s):
        for f in switch:
            ax.axvline(f, color="grey", ls="--", lw=1)
    ax_e.set_xlabel("frames (k world-steps; dashed: DAgger -> A2C)")
    ax_e.set_ylabel("Mean Error (deg)")
    ax_e.legend(fontsize=7)
    ax_e.grid(alpha=0.3)
    ax_s.plot(frames, _smooth(log["batch_switcher_accuracy"], _SMOOTHING_WINDOW), label="switcher, train batch")
    ax_s.plot(frames, _smooth(log["imitation_accuracy"], _SMOOTHING_WINDOW), label="imitation accuracy (DAgger)")
    ax_s.plot(frames, _smooth(log["vision_fraction"], _SMOOTHING_WINDOW), label="vision-driven share", alpha=0.6)
    for key in log:
        if key.startswith("eval_") and key.endswith("_switcher_accuracy"):
            points = [(f, v) for f, v in zip(frames, log[key]) if not math.isnan(v)]
            if points:
                ax_s.plot(*zip(*points), marker="o", ms=3, label=f"switcher, {key[5:-18]} (eval)")
    ax_s.set_ylim(0, 1)
    ax_s.set_xlabel("frames (k world-steps)")
    ax_s.legend(fontsize=7)
    ax_s.grid(alpha=0.3)
    return save_figure(fig, title, png_path)

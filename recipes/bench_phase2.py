"""Phase-2 training throughput: the loop as it was against the loop as it is, in one run.

Each variant is a short ``recipes/train_vision.py`` DAgger run (the same settings, the same
updates per collected frame) that differs only in how it computes and collects:

* ``baseline``: the loop of the previous release: one process renders, then learns
  (``collector.backend=single``), float32 NCHW CNN;
* ``fast_compute``: the same single process, CNN on NHWC images under bfloat16 autocast
  (``compute.channels_last=true compute.autocast=auto``);
* ``async``: ``fast_compute`` with rendering in a collector worker process that renders the
  next batch while the learner learns from this one (``collector.backend=multiprocess
  collector.num_workers=1 collector.sync=false``), the recipe's default.

A row's ``world_steps_per_s`` counts the world-steps of the iterations after ``warmup`` over
the wall time they took (from the run's ``metrics.csv``), median of ``repeats`` runs; ``over_baseline``
is its ratio to the baseline's median of the same benchmark run. ``updates_per_world_step`` shows
that the learning per frame is the same in every row.

    python recipes/benchmark.py suites=[phase2]
"""

from __future__ import annotations

import statistics
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pamc_torchrl.training.csvlog import read_csv_log
from pamc_torchrl.training.vision_config import train_vision_config

__all__ = ["PHASE2_VARIANTS", "benchmark_phase2"]

PHASE2_VARIANTS: dict[str, dict[str, Any]] = {
    "baseline": {"collector": {"backend": "single"}, "compute": {"channels_last": False, "autocast": "none"}},
    "fast_compute": {"collector": {"backend": "single"}, "compute": {"channels_last": True, "autocast": "auto"}},
    "async": {"collector": {"backend": "multiprocess", "num_workers": 1, "sync": False},
              "compute": {"channels_last": True, "autocast": "auto"}},
}
"""Settings each variant changes on top of the common ones."""


def _one_run(settings: DictConfig, warmup: int) -> float:
    from train_vision import train  # recipes/ is on sys.path (benchmark.py, the tests)

    with tempfile.TemporaryDirectory(prefix="bench_phase2_") as tmp:
        train(train_vision_config(OmegaConf.merge(settings, {"output_dir": tmp})))
        log = read_csv_log(Path(tmp) / "metrics.csv")
    frames, wall = log["frames"], log["wall_time_s"]
    return (frames[-1] - frames[warmup - 1]) / (wall[-1] - wall[warmup - 1])


def benchmark_phase2(variants: Sequence[str] = tuple(PHASE2_VARIANTS), *, iterations: int = 16, warmup: int = 4,
                     repeats: int = 3, num_envs: int = 4, rollout_steps: int = 20, updates_per_iteration: int = 4,
                     resolution: Sequence[int] = (80, 80), num_threads: int = 1,
                     pose_checkpoint: str = "checkpoints/pose_controller.pt", print_rows: bool = True) -> list[dict]:
    """Rows of world-steps/s per variant (see the module docstring); the first variant is the baseline.

    Args:
        variants: names in :data:`PHASE2_VARIANTS`, the baseline first.
        iterations: collected batches per run (``num_envs x rollout_steps`` world-steps each).
        warmup: first iterations not timed (process start, allocations, the first batch).
        repeats: runs per variant; rows report the median.
        num_envs, rollout_steps, updates_per_iteration, resolution: the common training settings.
        num_threads: torch threads of the learner.
        pose_checkpoint: the frozen pose controller.
        print_rows: print a line per variant.
    """
    if not 0 < warmup < iterations:
        raise ValueError(f"warmup={warmup} must be in [1, iterations={iterations})")
    unknown = [v for v in variants if v not in PHASE2_VARIANTS]
    if unknown:
        raise ValueError(f"unknown phase2 variants {unknown}; valid: {list(PHASE2_VARIANTS)}")
    frames = num_envs * rollout_steps * iterations
    common = {"progress": False, "num_threads": num_threads, "pose_checkpoint": pose_checkpoint,
              "env": {"num_envs": num_envs, "resolution": list(resolution)},
              "model": {"image_size": list(resolution)},
              "dagger": {"frames": frames, "updates_per_iteration": updates_per_iteration},
              "collector": {"rollout_steps": rollout_steps, "total_frames": frames},
              "eval": {"scenarios": []}, "checkpoint": {"every_iters": iterations}}
    rows: list[dict] = []
    for name in variants:
        runs = [_one_run(OmegaConf.merge(common, PHASE2_VARIANTS[name]), warmup) for _ in range(repeats)]
        row = {"suite": "phase2", "variant": name, "settings": PHASE2_VARIANTS[name],
               "world_steps_per_s": statistics.median(runs), "runs_world_steps_per_s": runs,
               "camera_frames_per_s": 4 * statistics.median(runs),
               "updates_per_world_step": updates_per_iteration / (num_envs * rollout_steps),
               "images_per_update": num_envs * rollout_steps * 4, "timed_iterations": iterations - warmup}
        row["over_baseline"] = row["world_steps_per_s"] / rows[0]["world_steps_per_s"] if rows else 1.0
        rows.append(row)
        if print_rows:
            print(f"phase2  {name:13s} {row['world_steps_per_s']:7.1f} world-steps/s  x{row['over_baseline']:.2f}  "
                  f"(runs {', '.join(f'{r:.1f}' for r in runs)}; {row['updates_per_world_step']:.3f} updates per "
                  f"world-step)", flush=True)
    return rows

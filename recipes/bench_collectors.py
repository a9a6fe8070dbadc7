"""Collection throughput with 1 and 2 env workers, and what each backend costs to start.

For each env kind (``pose``, ``sapien``) the same per-worker env (``num_envs`` worlds) is
collected by TorchRL collectors with the ``VirtualTracker`` as policy:

* ``single``: the env in this process (the baseline of the ratios);
* ``multiprocess`` with 1 and 2 local worker processes;
* ``ray`` with 1 and 2 workers on a local Ray cluster (when Ray is installed).

``start_s`` is construction to the first batch (process or cluster start, env build, first
rollout); ``frames_per_s`` counts world-steps of the following ``batches`` batches (median
of ``repeats``). Each worker has one torch thread.

    python recipes/bench_collectors.py --kinds pose sapien --repeats 3
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import statistics
import time
from collections.abc import Sequence

import torch

from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.training.collectors import CollectorBackend, TrackingEnvFactory, make_collector

__all__ = ["benchmark_collectors"]

_HAS_RAY = importlib.util.find_spec("ray") is not None


def _run(kind: str, backend: CollectorBackend, num_envs: int, rollout_steps: int, batches: int,
         env_kwargs: dict) -> tuple[float, list[float]]:
    workers = 1 if backend.backend == "single" else backend.num_workers
    env_fn = TrackingEnvFactory(kind, "random_room", policy=VirtualTracker(), seed=0, num_threads=1,
                                num_envs=num_envs, num_cameras=4, max_steps=500, **env_kwargs)
    frames_per_batch = num_envs * rollout_steps * workers
    start = time.perf_counter()
    collector = make_collector(env_fn, VirtualTracker(), frames_per_batch=frames_per_batch,
                               total_frames=frames_per_batch * (batches + 1), backend=backend)
    times = []
    try:
        tick = None
        for i, _ in enumerate(collector):
            now = time.perf_counter()
            if i == 0:
                start_s = now - start
            else:
                times.append(frames_per_batch / (now - tick))
            tick = time.perf_counter()
    finally:
        collector.shutdown()
        if backend.backend == "ray":
            import ray

            ray.shutdown()
    return start_s, times


def benchmark_collectors(
    kinds: Sequence[str] = ("pose", "sapien"),
    repeats: int = 3,
    batches: int = 5,
    pose_num_envs: int = 1024,
    sapien_num_envs: int = 4,
    rollout_steps: int = 20,
    verbose: bool = True,
) -> list[dict]:
    """Rows of frames/s and start-up seconds per (env kind, backend, workers).

    Args:
        kinds: ``pose`` and/or ``sapien``.
        repeats: full runs (start + ``batches`` batches) per row; medians are reported.
        batches: timed batches per run after the first.
        pose_num_envs, sapien_num_envs: worlds per worker.
        rollout_steps: steps per world per batch.
    """
    torch.set_num_threads(1)
    setups = [("single", 1), ("multiprocess", 1), ("multiprocess", 2)]
    if _HAS_RAY:
        setups += [("ray", 1), ("ray", 2)]
    rows = []
    for kind in kinds:
        num_envs = pose_num_envs if kind == "pose" else sapien_num_envs
        env_kwargs = {} if kind == "pose" else {"resolution": (80, 80)}
        baseline = None
        for name, workers in setups:
            backend = CollectorBackend(name, workers, ray_memory_gib=1.0)
            starts, rates = [], []
            for _ in range(repeats):
                start_s, per_batch = _run(kind, backend, num_envs, rollout_steps, batches, env_kwargs)
                starts.append(start_s)
                rates.append(statistics.median(per_batch))
            row = {"suite": "collectors", "env": kind, "backend": name, "workers": workers,
                   "worlds_per_worker": num_envs, "rollout_steps": rollout_steps,
                   "frames_per_s": statistics.median(rates), "start_s": statistics.median(starts),
                   "runs": {"frames_per_s": rates, "start_s": starts}}
            baseline = baseline or row["frames_per_s"]
            row["over_single"] = row["frames_per_s"] / baseline
            rows.append(row)
            if verbose:
                print(f"collectors  {kind:6s} {name:12s} x{workers}  {row['frames_per_s']:10,.1f} frames/s "
                      f"({row['over_single']:.2f}x single)  start {row['start_s']:.1f} s", flush=True)
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kinds", nargs="+", default=["pose", "sapien"])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batches", type=int, default=5)
    parser.add_argument("--output", default=None, help="also write the rows as JSON here")
    args = parser.parse_args()
    result = benchmark_collectors(args.kinds, args.repeats, args.batches)
    if args.output:
        with open(args.output, "w") as f:
            json.dump(result, f, indent=2)

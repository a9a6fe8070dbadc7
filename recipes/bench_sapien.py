"""Throughput of SapienTrackingEnv against the raw SAPIEN loop on the same scene.

For every map, image size and shadow setting, three loops run on one env, interleaved in
each repeat so that they share the machine's state:

* ``env``: the TorchRL loop a collector runs, ``policy(td)`` then
  ``env.step_and_maybe_reset(td)``, with the ``VirtualTracker`` as the policy (its cost is
  measured alone and reported as ``policy_ms_per_step``);
* ``raw``: ``scene.update_render()`` and ``take_picture()`` for every camera of the same
  scene, nothing else (the baseline the issue names);
* ``raw_read``: the same plus reading every camera's RGB and segmentation pictures, which
  the env needs for its observation and labels: the floor of any env built on SAPIEN.

Rows report the median of ``repeats`` runs of ``steps`` steps after one warm-up run.

    python recipes/bench_sapien.py --repeats 5 --steps 200
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from pamc_torchrl.envs import SapienTrackingEnv
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.world.maps import import_scenario_modules

__all__ = ["benchmark_sapien"]


def _resolution(r: int | Sequence[int]) -> tuple[int, int]:
    return (int(r), int(r)) if isinstance(r, int) else (int(r[0]), int(r[1]))


def _seconds(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def benchmark_sapien(
    scenarios: Sequence[str] = ("random_room", "garden", "urban_city"),
    resolutions: Sequence[int | Sequence[int]] = (80, 160),
    shadows: Sequence[bool] = (False, True),
    steps: int = 200,
    repeats: int = 5,
    shader: str | Sequence[str] = "minimal",
    num_cameras: int = 4,
    seed: int = 0,
    verbose: bool = True,
) -> list[dict]:
    """Env-steps/s and camera-frames/s of the SAPIEN env and of the raw render loop.

    Args:
        scenarios: maps to run.
        resolutions: image sizes, ``H`` (square) or ``(H, W)``.
        shadows: shadow settings to run.
        steps: env steps (and raw-loop frames) per timed run.
        repeats: timed runs per loop; rows hold the medians.
        shader: SAPIEN camera shader, or several (e.g. ``["minimal", "minimal_fast"]``).
        num_cameras: cameras per world.
        seed: env seed.
        verbose: print one line per row.

    Returns:
        One dict per configuration: ``env_steps_per_s``, ``env_camera_frames_per_s``,
        ``raw_steps_per_s``, ``raw_read_steps_per_s``, ``env_over_raw`` and
        ``env_over_raw_read`` (speed ratios, 1.0 = as fast as the baseline),
        ``env_ms_per_step`` and the raw loops' ms per step, ``policy_ms_per_step``, and every
        run's seconds under ``runs_s``.
    """
    rows = []
    shader_names = [shader] if isinstance(shader, str) else list(shader)
    for scenario in scenarios:
        for resolution in map(_resolution, resolutions):
            for shadow in shadows:
                for shader_name in shader_names:
                    rows.append(_bench_one(scenario, resolution, bool(shadow), shader_name, steps, repeats,
                                           num_cameras, seed))
                    if verbose:
                        r = rows[-1]
                        print(f"sapien {scenario:12s} {resolution[1]:3d}x{resolution[0]:<3d} {shader_name:13s} "
                              f"shadows={str(bool(shadow)):5s}"
                              f"  env {r['env_steps_per_s']:6.1f} steps/s ({r['env_camera_frames_per_s']:6.0f} "
                              f"frames/s)  raw {r['raw_steps_per_s']:6.1f}  raw+read {r['raw_read_steps_per_s']:6.1f}"
                              f"  env/raw {r['env_over_raw']:.2f}  env/raw+read {r['env_over_raw_read']:.2f}",
                              flush=True)
    return rows


def _bench_one(scenario: str, resolution: tuple[int, int], shadows: bool, shader: str, steps: int, repeats: int,
               num_cameras: int, seed: int) -> dict:
    """One row of :func:`benchmark_sapien`."""
    env = SapienTrackingEnv(scenario, num_cameras=num_cameras, resolution=resolution, seed=seed, shader=shader,
                            shadows=shadows)
    policy = VirtualTracker.from_env(env)
    scene = env.scenes[0]
    buffer = np.empty((num_cameras, 3, *resolution), dtype=np.uint8)
    state = {"td": env.reset()}

    def env_loop():
        td = state["td"]
        for _ in range(steps):
            _, td = env.step_and_maybe_reset(policy(td))
        state["td"] = td

    def raw_loop():
        for _ in range(steps):
            scene.render()

    def raw_read_loop():
        for _ in range(steps):
            scene.render()
            scene.read(buffer)

    def policy_loop():
        td = state["td"]
        for _ in range(steps):
            policy(td)

    loops = {"env": env_loop, "raw": raw_loop, "raw_read": raw_read_loop, "policy": policy_loop}
    for fn in loops.values():  # warm-up
        fn()
    runs = {name: [] for name in loops}
    for _ in range(repeats):
        for name, fn in loops.items():
            runs[name].append(_seconds(fn))
    env.close()
    med = {name: statistics.median(t) for name, t in runs.items()}
    return {
        "suite": "sapien", "scenario": scenario, "resolution": list(resolution), "shader": shader,
        "shadows": shadows, "num_cameras": num_cameras, "steps": steps, "repeats": repeats,
        "env_steps_per_s": steps / med["env"],
        "env_camera_frames_per_s": steps * num_cameras / med["env"],
        "raw_steps_per_s": steps / med["raw"],
        "raw_read_steps_per_s": steps / med["raw_read"],
        "env_over_raw": med["raw"] / med["env"],
        "env_over_raw_read": med["raw_read"] / med["env"],
        "env_ms_per_step": 1e3 * med["env"] / steps,
        "raw_ms_per_step": 1e3 * med["raw"] / steps,
        "raw_read_ms_per_step": 1e3 * med["raw_read"] / steps,
        "policy_ms_per_step": 1e3 * med["policy"] / steps,
        "runs_s": runs,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="+", default=["random_room", "garden", "urban_city"])
    parser.add_argument("--resolutions", nargs="+", type=int, default=[80, 160])
    parser.add_argument("--shadows", nargs="+", type=int, default=[0, 1], help="0: no shadows, 1: shadows")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--shaders", nargs="+", default=["minimal"])
    parser.add_argument("--output", type=Path, default=None, help="write the rows as JSON here")
    parser.add_argument("--scenario-modules", nargs="*", default=[],
                        help="modules (or .py files) that register your maps; --scenarios may then name them")
    args = parser.parse_args()
    import_scenario_modules(args.scenario_modules)
    torch.set_num_threads(1)
    rows = benchmark_sapien(args.scenarios, args.resolutions, [bool(s) for s in args.shadows], args.steps,
                            args.repeats, args.shaders)
    if args.output:
        args.output.write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()

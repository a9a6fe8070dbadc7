"""Throughput of the environments, as ratios against a baseline measured in the same run.

Pose env: camera-steps/s of ``PoseTrackingEnv.rollout`` driven by the ``VirtualTracker``
against the raw world loop that does the same work without TorchRL (``TrackingWorld.step``
+ ``measure`` + reward + termination + partial resets + the same greedy actions).
SAPIEN env (``recipes/bench_sapien.py``): env-steps/s and camera-frames/s against the raw
SAPIEN render loop on the same scene. Collectors (``recipes/bench_collectors.py``): frames/s
with 1 and 2 env workers (processes, Ray) against one in-process env, and start-up seconds.
Phase-1 training (``recipes/bench_phase1.py``): milliseconds per phase-1 update and iteration of this tree
against a baseline checkout (``phase1.baseline_tree``) in alternating subprocesses, with the loss values of
both at the same seed. Phase-2 training (``recipes/bench_phase2.py``): world-steps/s of short DAgger runs of
``recipes/train_vision.py``, the previous release's loop against the current one. Crop switcher
(``recipes/bench_crop.py``): world-steps/s of the full system with the crop rendered and classified,
against the shipped layout.

Every row is the median of ``repeats`` timed runs after one warm-up run. Prints a table and
writes JSON (``output``).

    python recipes/benchmark.py                       # everything
    python recipes/benchmark.py suites=[pose] repeats=7 pose.num_envs=[4096]
"""

from __future__ import annotations

import json
import platform
import statistics
import sys
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

sys.path.insert(0, str(Path(__file__).resolve().parent))

from pamc_torchrl.envs import PoseTrackingEnv  # noqa: E402
from pamc_torchrl.modules import VirtualTracker  # noqa: E402
from pamc_torchrl.modules.oracle import greedy_actions  # noqa: E402
from pamc_torchrl.runtime import configure_cpu  # noqa: E402
from pamc_torchrl.training.cli import hydra_recipe  # noqa: E402
from pamc_torchrl.validation import check_choice, check_int  # noqa: E402
from pamc_torchrl.world import get_scenario, import_scenario_modules  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def _median_seconds(fn, repeats: int) -> tuple[float, list[float]]:
    fn()  # warm-up (allocations, first reset, torch.compile)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), times


def bench_pose(cfg: DictConfig, repeats: int) -> list[dict]:
    """Camera-steps/s of the pose env through ``env.rollout`` and through the raw world.

    Each ``num_envs`` runs once per ``cfg.compile_geometry`` value; compiled rows carry
    ``over_eager``, their env camera-steps/s over the eager row's of the same run.
    """
    rows = []
    for num_envs, compile_geometry in [(n, bool(c)) for n in cfg.num_envs for c in cfg.compile_geometry]:
        env = PoseTrackingEnv(cfg.scenario, num_envs=int(num_envs), num_cameras=cfg.num_cameras, seed=0,
                              compile_geometry=compile_geometry)
        oracle = VirtualTracker.from_env(env)
        steps = int(cfg.steps)

        def rollout():
            env.rollout(steps, oracle, break_when_any_done=False)

        world, gen = env.world, torch.Generator().manual_seed(0)
        world_cfg = env.config

        def raw():
            world.reset(gen)
            m = world.measure()
            for _ in range(steps):
                pose = world.pose()
                action = greedy_actions(pose, m.error_deg, m.expected_zoom, world_cfg.rig, world_cfg.reward)
                world.step(action, gen)
                m = world.measure()
                world.reward(m, m.visible)
                lost = world.update_lost(m.visible)
                # the same partial resets as the env's auto-reset
                done = (lost & env.early_termination) | (world.state.step_count >= env.max_steps)
                if bool(done.any()):
                    world.measure(world.reset(gen, done))

        camera_steps = int(num_envs) * cfg.num_cameras * steps
        t_env, all_env = _median_seconds(rollout, repeats)
        t_raw, all_raw = _median_seconds(raw, repeats)
        rows.append({
            "suite": "pose", "scenario": cfg.scenario, "num_envs": int(num_envs), "num_cameras": cfg.num_cameras,
            "steps": steps, "compile_geometry": compile_geometry,
            "env_camera_steps_per_s": camera_steps / t_env,
            "raw_camera_steps_per_s": camera_steps / t_raw,
            "env_over_raw": t_raw / t_env,
            "env_ms_per_step": 1e3 * t_env / steps,
            "raw_ms_per_step": 1e3 * t_raw / steps,
            "runs_s": {"env": all_env, "raw": all_raw},
        })
        r = rows[-1]
        eager = [e for e in rows if e["num_envs"] == r["num_envs"] and not e["compile_geometry"]]
        if compile_geometry and eager:
            r["over_eager"] = r["env_camera_steps_per_s"] / eager[0]["env_camera_steps_per_s"]
        vs = f"  x{r['over_eager']:.2f} eager" if "over_eager" in r else ""
        print(f"pose  {cfg.scenario:12s} worlds={r['num_envs']:5d} {'compiled' if compile_geometry else 'eager   '}"
              f"  env {r['env_camera_steps_per_s']:12,.0f} cam-steps/s  raw {r['raw_camera_steps_per_s']:12,.0f}"
              f"  env/raw {r['env_over_raw']:.2f}  ({r['env_ms_per_step']:.2f} ms/step){vs}", flush=True)
    return rows


SUITES: tuple[str, ...] = ("pose", "sapien", "collectors", "phase1", "phase2", "crop")


def benchmark_config(cfg: DictConfig) -> DictConfig:
    """The composed config, with its top-level fields checked."""
    for suite in cfg.suites:
        check_choice("suites", suite, SUITES)
    check_int("repeats", cfg.repeats, minimum=1)
    check_int("threads", cfg.threads, minimum=1)
    import_scenario_modules(list(cfg.get("scenario_modules") or []))
    get_scenario(cfg.pose.scenario)
    return cfg


@hydra_recipe("benchmark", schema=benchmark_config)
def main(cfg: DictConfig) -> None:
    configure_cpu(int(cfg.threads), keep_freed_memory=bool(cfg.keep_heap))
    rows: list[dict] = []
    if "pose" in cfg.suites:
        rows += bench_pose(cfg.pose, int(cfg.repeats))
    if "sapien" in cfg.suites:
        try:
            from bench_sapien import benchmark_sapien
        except ImportError as exc:  # the rendered env is optional for this script
            print(f"sapien suite skipped: {exc}")
        else:
            rows += benchmark_sapien(**OmegaConf.to_container(cfg.sapien), repeats=int(cfg.repeats))
    if "collectors" in cfg.suites:
        from bench_collectors import benchmark_collectors

        rows += benchmark_collectors(**OmegaConf.to_container(cfg.collectors), repeats=int(cfg.repeats))
    if "phase1" in cfg.suites:
        from bench_phase1 import benchmark_phase1

        settings = OmegaConf.to_container(cfg.get("phase1") or {})  # defaults: benchmark_phase1's
        rows += benchmark_phase1(**{"repeats": int(cfg.repeats), **settings})
    if "phase2" in cfg.suites:
        from bench_phase2 import benchmark_phase2

        settings = OmegaConf.to_container(cfg.phase2)
        rows += benchmark_phase2(**settings, repeats=int(cfg.phase2_repeats or cfg.repeats))
    if "crop" in cfg.suites:
        from bench_crop import benchmark_crop

        rows += benchmark_crop(**OmegaConf.to_container(cfg.crop), repeats=int(cfg.repeats))
    out = {
        "machine": {"platform": platform.platform(), "processor": platform.processor(),
                    "cpu_count": torch.get_num_threads(), "torch": torch.__version__},
        "config": OmegaConf.to_container(cfg),
        "rows": rows,
    }
    path = Path(cfg.output)
    path = path if path.is_absolute() else REPO / path
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(out, indent=2))
    tmp.replace(path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

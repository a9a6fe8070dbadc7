"""Phase-2 quality table: the shipped full system against vision-only and the ground-truth gate.

Runs ``recipes/evaluate.py``'s evaluation in the SAPIEN env for ``ours`` (vision controller +
learned switcher + pose controller), ``sv`` (the vision controller on every camera) and
``gt_gate`` (ours with the ground-truth visibility as the gate) on both held-out maps,
``--workers`` evaluations at a time (one process each), and writes one JSON file (``--output``,
default ``runs/eval_vision.json``; the previous release's is
``docs/runs/previous_release/vision_controller_eval.json``) with each run's metrics and the
switcher's accuracy against ``gt_visible``.

    python recipes/eval_vision.py --output runs/eval_vision.json
    python recipes/eval_vision.py --maps random_room --policies ours --seed 1000 --no-early-termination
                                                       # a validation set (episodes run on after a loss)
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tqdm import tqdm

from pamc_torchrl.world.maps import import_scenario_modules

REPO = Path(__file__).resolve().parents[1]
POLICIES = ("ours", "sv", "gt_gate")
MAPS = ("garden", "urban_city")

__all__ = ["vision_table"]


def _summary(result: dict) -> dict:
    out = {"mean_error_deg": round(result["mean_error_deg"], 3), "success_rate": round(result["success_rate"], 3)}
    out.update({k: round(v, 3) for k, v in result.get("switcher", {}).items()})
    out["per_controller"] = {name: {k: round(v, 3) for k, v in c.items()} for name, c in result["per_controller"].items()}
    out["per_camera"] = {k: [round(x, 2) for x in v] for k, v in result["per_camera"].items()}
    return out


def vision_table(vision_checkpoint: str, pose_checkpoint: str, *, policies=POLICIES, maps=MAPS, episodes: int = 20,
                 max_steps: int = 500, seed: int = 0, workers: int = 2,
                 early_termination: bool | None = None, scenario_modules: list[str] | None = None,
                 pose_memory: bool | None = None) -> dict[str, dict]:
    """``{"<policy>/<map>": metrics}``; each evaluation runs ``recipes/evaluate.py`` in its own process.

    ``early_termination``: the env's rule (``None``: each map's default; the test maps never end early).
    ``scenario_modules``: modules that register ``maps`` the evaluations must know (passed on to them).
    ``pose_memory``: :class:`~pamc_torchrl.modules.LastSeenMemory` on the pose side of ``ours`` / ``gt_gate``
    (``None``: evaluate.py's default, which is on for them; ``False``: the paper's memoryless system).
    """
    jobs = [(p, m) for p in policies for m in maps]
    extra = [] if early_termination is None else [f"early_termination={str(bool(early_termination)).lower()}"]
    if scenario_modules:
        extra.append(f"scenario_modules=[{','.join(scenario_modules)}]")
    memory = [] if pose_memory is None else [f"pose_memory={str(bool(pose_memory)).lower()}"]
    with tempfile.TemporaryDirectory() as tmp:
        def run(job):
            policy, scenario = job
            out = Path(tmp) / f"{policy}_{scenario}"
            start = time.perf_counter()
            subprocess.run([sys.executable, str(REPO / "recipes" / "evaluate.py"), f"policy={policy}", "env=sapien",
                            f"scenario={scenario}", f"episodes={episodes}", f"max_steps={max_steps}", f"seed={seed}",
                            f"checkpoint={pose_checkpoint}", f"vision_checkpoint={vision_checkpoint}",
                            f"output_dir={out}", *extra, *(memory if policy != "sv" else [])], check=True, cwd=REPO, stdout=subprocess.DEVNULL)
            result = _summary(json.loads((out / "metrics.json").read_text()))
            result["seconds"] = round(time.perf_counter() - start, 1)
            return f"{policy}/{scenario}", result

        with ThreadPoolExecutor(max_workers=workers) as pool:
            results = dict(tqdm(pool.map(run, jobs), total=len(jobs), desc="vision table", unit="eval"))
    return {f"{p}/{m}": results[f"{p}/{m}"] for p, m in jobs}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vision-checkpoint", default="checkpoints/vision_controller.pt")
    parser.add_argument("--pose-checkpoint", default="checkpoints/pose_controller.pt")
    parser.add_argument("--output", type=Path, default=Path("runs/eval_vision.json"))
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--max-steps", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--policies", nargs="+", default=list(POLICIES), choices=POLICIES)
    parser.add_argument("--maps", nargs="+", default=list(MAPS),
                        help="held-out maps (default); random_room with another --seed is a validation set "
                             "for choosing between checkpoints without looking at the test maps")
    parser.add_argument("--early-termination", action=argparse.BooleanOptionalAction, default=None,
                        help="end episodes once fewer than two cameras track (default: each map's own rule; "
                             "random_room ends them, the test maps never do); --no-early-termination on random_room "
                             "keeps the lost-target stretches that dominate the test maps' errors")
    parser.add_argument("--scenario-modules", nargs="*", default=[],
                        help="modules (or .py files) that register your maps; --maps may then name them")
    parser.add_argument("--pose-memory", action=argparse.BooleanOptionalAction, default=None,
                        help="ours / gt_gate: when no camera has seen for 3 steps, aim every camera at the last seen "
                             "target moved on at its velocity (default: on, evaluate.py's pose_memory=null); "
                             "--no-pose-memory: the paper's memoryless pose side")
    args = parser.parse_args()
    import_scenario_modules(args.scenario_modules)
    results = vision_table(args.vision_checkpoint, args.pose_checkpoint, policies=args.policies, maps=args.maps,
                           episodes=args.episodes, max_steps=args.max_steps, seed=args.seed, workers=args.workers,
                           early_termination=args.early_termination, scenario_modules=args.scenario_modules,
                           pose_memory=args.pose_memory)
    print(f"\n{'run':20s} {'Mean Error':>10s} {'Success':>8s} {'switcher acc (recall / specificity)':>36s}")
    for name, r in results.items():
        sw = (f"{r['switcher_accuracy']:.3f} ({r['switcher_recall']:.3f} / {r['switcher_specificity']:.3f})"
              if "switcher_accuracy" in r else "-")
        print(f"{name:20s} {r['mean_error_deg']:10.2f} {r['success_rate']:8.3f} {sw:>36s}")
    note = (f"recipes/eval_vision.py --vision-checkpoint {args.vision_checkpoint} --pose-checkpoint "
            f"{args.pose_checkpoint}: recipes/evaluate.py policy=<{'|'.join(args.policies)}> env=sapien "
            f"scenario=<{'|'.join(args.maps)}> "
            f"episodes={args.episodes} max_steps={args.max_steps} seed={args.seed}"
            + ("" if args.early_termination is None else f" early_termination={str(args.early_termination).lower()}")
            + ("" if args.pose_memory is None else f" pose_memory={str(args.pose_memory).lower()} (ours, gt_gate)")
            + " (80x80, the shader of the "
            "vision controller's training settings, no shadows)")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({"note": note, "results": results}, indent=1))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()

"""Phase-1 quality table: the pose controller's blind cameras against the pose-only baselines.

For every camera count and held-out map, runs ``recipes/evaluate.py``'s evaluation in the pose
env for the trained pose controller and the references (oracle, triangulation, hold_still,
random): at each reset 1..N-1 random cameras are blind and driven by the row's policy, the
others follow the VirtualTracker. ``blind`` figures count the blind cameras only, ``all``
every camera. Writes one JSON file (the shipped one is ``checkpoints/pose_controller_eval.json``)
and prints a table with each row's blind Mean Error as a multiple of the oracle's.

    python recipes/eval_pose.py --checkpoint checkpoints/pose_controller.pt \
        --output checkpoints/pose_controller_eval.json
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
from pathlib import Path

from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from evaluate import evaluate  # noqa: E402

from pamc_torchrl.training.config import EvaluateConfig  # noqa: E402
from pamc_torchrl.world.maps import import_scenario_modules  # noqa: E402

__all__ = ["pose_table"]

POLICIES = ("pose", "oracle", "triangulation", "hold_still", "random")


def pose_table(checkpoint: str, *, cameras=(4, 3, 6), maps=("garden", "urban_city"), policies=POLICIES,
               episodes: int = 20, seed: int = 0, max_steps: int = 500) -> list[dict]:
    """One row per (cameras, map, policy): blind and all-camera Mean Error and Success Rate."""
    rows = []
    jobs = [(n, m, p) for n in cameras for m in maps for p in policies]
    with tempfile.TemporaryDirectory() as tmp:
        for n, m, p in tqdm(jobs, desc="pose table", unit="eval"):
            cfg = EvaluateConfig(policy=p, env="pose", scenario=m, episodes=episodes, seed=seed, num_cameras=n,
                                 max_steps=max_steps, checkpoint=checkpoint, output_dir=f"{tmp}/{p}_{m}_{n}")
            with contextlib.redirect_stdout(io.StringIO()):  # evaluate() prints a table per run
                r = evaluate(cfg)
            blind = r["blind_cameras"]
            rows.append({"n": n, "map": m, "policy": p, "blind_err": round(blind["mean_error_deg"], 4),
                         "blind_sr": round(blind["success_rate"], 4), "all_err": round(r["mean_error_deg"], 4),
                         "all_sr": round(r["success_rate"], 4),
                         "blind_err_by_seeing": {k: round(v["mean_error_deg"], 4)
                                                 for k, v in r["blind_by_seeing"].items()}})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", default="checkpoints/pose_controller.pt")
    parser.add_argument("--output", type=Path, default=Path("runs/eval_pose.json"))
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-steps", type=int, default=500)
    parser.add_argument("--cameras", type=int, nargs="+", default=[4, 3, 6])
    parser.add_argument("--scenario-modules", nargs="*", default=[],
                        help="modules (or .py files) that register your maps; --maps may then name them")
    args = parser.parse_args()
    import_scenario_modules(args.scenario_modules)
    rows = pose_table(args.checkpoint, cameras=args.cameras, episodes=args.episodes, seed=args.seed,
                      max_steps=args.max_steps)
    oracle = {(r["n"], r["map"]): r["blind_err"] for r in rows if r["policy"] == "oracle"}
    print(f"\n{'N':>2} {'map':11s} {'policy':14s} {'blind err':>9s} {'x oracle':>8s} {'blind SR':>8s} {'all err':>8s}"
          "  blind err with 1 / 2 / ... cameras seeing")
    for r in rows:
        ratio = r["blind_err"] / oracle[(r["n"], r["map"])]
        by_seeing = " / ".join(f"{v:.2f}" for _, v in sorted(r["blind_err_by_seeing"].items(), key=lambda kv: int(kv[0])))
        print(f"{r['n']:>2} {r['map']:11s} {r['policy']:14s} {r['blind_err']:9.2f} {ratio:8.2f} {r['blind_sr']:8.3f} "
              f"{r['all_err']:8.2f}  {by_seeing}")
    source = (f"recipes/eval_pose.py --checkpoint {args.checkpoint} (pose env, {args.episodes} episodes of "
              f"{args.max_steps} steps per map, seed {args.seed}, switcher: 1..N-1 random blind cameras per "
              "episode); blind = cameras driven by `policy`, the others follow the VirtualTracker")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({"source": source, "checkpoint": args.checkpoint, "rows": rows}, indent=1))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()

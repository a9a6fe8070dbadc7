"""The search's zoom in the pose env, where a sweep is cheap: the system's pose side on occlusion labels.

    .venv/bin/python docs/runs/search_zoom/pose_env_sweep.py SYSTEM OUT.json SCALE [SCALE ...] \
        [--generators=a,b] [--worlds=30] [--seed=4242] [--min_visible_fraction=0.001]

Runs the pose env's phase-1 system (the greedy tracker on the cameras that see, the system file's pose controller
and memory on the others, labels = the truth) on ``worlds`` worlds of each generator, once per search zoom scale
(``memory.search_zoom_scale``), and writes each generator's Mean Error and Success. ``min_visible_fraction``: the
share of the image the person must cover to count as seen (0.001, the env's, is 6.4 pixels of 80x80; the rendered
switcher calls about half the views of 6.4-10 pixels seeing and nearly all above 15, so 0.002 is closer to it).
"""

from __future__ import annotations

import dataclasses
import json
import sys

import torch

from pamc_torchrl.evaluation.metrics import tracking_metrics
from pamc_torchrl.evaluation.rollouts import deterministic_rollout, make_base_env
from pamc_torchrl.modules.policy import make_phase1_policy
from pamc_torchrl.modules.switchers import RandomSwitcher
from pamc_torchrl.training.system import load_system_parts, load_system_spec, pose_env_side
from pamc_torchrl.world.simulation import WorldConfig

VALIDATION = ("office", "car_park", "open_lot", "tall_rows", "low_room", "hall", "square", "street", "courtyard",
              "corridor", "market")


def run(spec, parts, generator: str, worlds: int, seed: int, scale: float, world: WorldConfig) -> dict:
    base = make_base_env("pose", generator, num_envs=worlds, num_cameras=4, max_steps=500, seed=seed,
                         early_termination=False, config=world)
    spec = dataclasses.replace(spec, memory=dataclasses.replace(spec.memory, search_zoom_scale=scale))
    policy = make_phase1_policy(base, pose_env_side(spec, parts, base.config),
                                switcher=RandomSwitcher(4, mode="occlusion", seed=seed + 1))
    m = tracking_metrics(deterministic_rollout(base, policy, 500))
    return {"mean_error_deg": m["mean_error_deg"], "success_rate": m["success_rate"],
            "per_world": m["per_world"]["mean_error_deg"]}


def main(argv: list[str]) -> None:
    options = dict(a[2:].split("=", 1) for a in argv if a.startswith("--"))
    system, out, *scales = [a for a in argv if not a.startswith("--")]
    generators = options.get("generators", ",".join(VALIDATION)).split(",")
    worlds, seed = int(options.get("worlds", 30)), int(options.get("seed", 4242))
    world = dataclasses.replace(WorldConfig(), min_visible_fraction=float(options.get("min_visible_fraction", 0.001)))
    spec = load_system_spec(system)
    if spec.memory is None or spec.memory.after_horizon != "search":
        raise SystemExit(f"{system}: the memory's after_horizon is not search")
    parts = load_system_parts(spec)
    torch.set_num_threads(1)
    results: dict = {"worlds": worlds, "seed": seed, "min_visible_fraction": world.min_visible_fraction, "runs": {}}
    for scale in map(float, scales):
        row = {g: run(spec, parts, g, worlds, seed, scale, world) for g in generators}
        mean = sum(r["mean_error_deg"] for r in row.values()) / len(row)
        results["runs"][f"{scale:g}"] = {"mean_error_deg": mean, "generators": row}
        print(f"zoom scale {scale:g}: {mean:.3f} | " + " ".join(f"{g} {r['mean_error_deg']:.2f}" for g, r in row.items()),
              flush=True)
        with open(out, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])

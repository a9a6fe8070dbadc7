"""Evaluate a camera-network policy: the paper's Mean Error and Success Rate, per camera and controller.

Every policy here is the phase-1 gated system: at each reset a random switcher makes 1..N-1
cameras blind; the seeing cameras follow the VirtualTracker and the blind ones are driven by
``policy``:

* ``pose``: the trained pose controller (``checkpoint=``, default the shipped
  ``checkpoints/pose_controller.pt``), deterministic (argmax);
* ``oracle``: the VirtualTracker as well (ground truth; the upper bound);
* ``hold_still``: keep still; ``random``: uniformly random actions;
* ``triangulation``: the classical baseline (least-squares intersection of the seeing cameras'
  pointing rays, then the greedy action toward that point).

The blind cameras' figures (``per_controller.pose``) are the headline. Episodes run in
parallel worlds; the env and the switcher are seeded from ``seed``, so every policy sees the same
starts and the same blind cameras.

    .venv/bin/python recipes/evaluate.py policy=pose scenario=garden episodes=20 seed=0
    .venv/bin/python recipes/evaluate.py policy=triangulation scenario=urban_city num_cameras=6
    .venv/bin/python recipes/evaluate.py -m policy=pose,oracle,triangulation scenario=garden,urban_city

Writes ``<output_dir>/metrics.json`` and prints a table.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import hydra
import torch
from omegaconf import DictConfig

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import HoldStill, RandomActions, TriangulationController, VirtualTracker
from pamc_torchrl.training import evaluate_config, evaluate_gated_system, load_pose_controller
from pamc_torchrl.training.config import EvaluateConfig, to_dict

POLICIES: tuple[str, ...] = ("pose", "oracle", "hold_still", "random", "triangulation")
RANDOM_POLICY_SEED_OFFSET = 2
"""The random policy's generator is seeded with ``seed + 2`` (env: ``seed``, switcher: ``seed + 1``)."""


def pose_side_factory(cfg: EvaluateConfig):
    """What drives the blind cameras, as a function of the env."""
    if cfg.policy == "pose":
        controller, _ = load_pose_controller(cfg.checkpoint, map_location=cfg.device)
        controller.to(cfg.device)
        return lambda env: controller
    if cfg.policy == "oracle":
        return lambda env: VirtualTracker.from_env(env, out_keys=[keys.POSE_ACTION])
    if cfg.policy == "hold_still":
        return lambda env: HoldStill()
    if cfg.policy == "random":
        return lambda env: RandomActions(seed=cfg.seed + RANDOM_POLICY_SEED_OFFSET)
    if cfg.policy == "triangulation":
        return TriangulationController.from_env
    raise ValueError(f"policy={cfg.policy!r} is not an evaluable policy; valid policies: {POLICIES}")


def format_table(result: dict[str, Any]) -> str:
    """Plain-text table: all cameras, blind (pose side), seeing (vision side), then per camera."""
    s = result["settings"]
    lines = [f"policy={s['policy']}  env={s['env']}  scenario={s['scenario']}  cameras={s['num_cameras']}  "
             f"episodes={s['episodes']}  seed={s['seed']}",
             f"{'cameras':<28}{'Mean Error (deg)':>18}{'Success Rate':>14}{'share':>8}"]
    lines.append(f"{'all':<28}{result['mean_error_deg']:>18.2f}{result['success_rate']:>14.3f}{1.0:>8.2f}")
    labels = {"pose": f"blind ({s['policy']})", "vision": "seeing (VirtualTracker)"}
    for name in ("pose", "vision"):
        m = result["per_controller"].get(name)
        if m:
            lines.append(f"{labels[name]:<28}{m['mean_error_deg']:>18.2f}{m['success_rate']:>14.3f}"
                         f"{m['fraction_of_steps']:>8.2f}")
    per_cam = result["per_camera"]
    for i, (e, r) in enumerate(zip(per_cam["mean_error_deg"], per_cam["success_rate"])):
        lines.append(f"{'  camera_' + str(i):<28}{e:>18.2f}{r:>14.3f}")
    return "\n".join(lines)


def evaluate(cfg: EvaluateConfig) -> dict[str, Any]:
    """Runs the evaluation, writes ``metrics.json``, prints the table; returns the result."""
    if cfg.policy not in POLICIES:
        raise ValueError(f"policy={cfg.policy!r} is not an evaluable policy; valid policies: {POLICIES}")
    torch.set_num_threads(cfg.num_threads)
    metrics = evaluate_gated_system(
        pose_side_factory(cfg), cfg.scenario, episodes=cfg.episodes, num_cameras=cfg.num_cameras, seed=cfg.seed,
        max_steps=cfg.max_steps, env_kind=cfg.env, switcher_mode=cfg.switcher.mode,
        min_blind=cfg.switcher.min_blind, max_blind=cfg.switcher.max_blind, device=cfg.device,
    )
    result = {
        "mean_error_deg": metrics["mean_error_deg"],
        "success_rate": metrics["success_rate"],
        "blind_cameras": metrics["per_controller"].get("pose"),
        "per_camera": metrics["per_camera"],
        "per_controller": metrics["per_controller"],
        "camera_steps": metrics["camera_steps"],
        "settings": to_dict(cfg),
    }
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(result, indent=2))
    print(format_table(result))
    print(f"wrote {out / 'metrics.json'}")
    return result


@hydra.main(version_base="1.3", config_path="conf", config_name="evaluate")
def main(cfg: DictConfig) -> None:
    evaluate(evaluate_config(cfg))


if __name__ == "__main__":
    main()

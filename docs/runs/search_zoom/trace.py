"""Per-step trace of one batch, rendered and in the pose env, on the same walks.

    .venv/bin/python docs/runs/search_zoom/trace.py SYSTEM GENERATOR SEED WORLDS OUT.pt [--variant=ours]

Runs ``SYSTEM`` on SAPIEN (the variant given) and its pose side in the pose env (occlusion labels, the greedy tracker
on the seeing cameras) on the batch ``GENERATOR``/``SEED`` of ``WORLDS`` worlds (the same layouts and walks: the two
envs share the world's dynamics) and saves, per step, camera and world: error, in view, visible, label, controller,
pose, the person's position and the memory state, for both runs.
"""

from __future__ import annotations

import sys

import torch

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, deterministic_rollout, make_base_env
from pamc_torchrl.evaluation.runners import evaluate_gated_system
from pamc_torchrl.modules.memory import MEMORY_KEY
from pamc_torchrl.training.system import compose_system, load_system_parts, load_system_spec, pose_env_side

FIELDS = {"error": keys.GT_ERROR, "in_view": keys.GT_IN_VIEW, "visible": keys.GT_VISIBLE,
          "fraction": keys.GT_VISIBLE_FRACTION, "label": keys.SWITCH_LABEL, "controller": keys.CONTROLLER,
          "pose": keys.POSE, "target": keys.GT_TARGET_POSITION, "memory": MEMORY_KEY}


def pick(rollout) -> dict[str, torch.Tensor]:
    names = rollout.keys(True)
    return {k: rollout.get(v).clone() for k, v in FIELDS.items() if v in names}


def main(argv: list[str]) -> None:
    options = dict(a[2:].split("=", 1) for a in argv if a.startswith("--"))
    system, generator, seed, worlds, out = [a for a in argv if not a.startswith("--")]
    seed, worlds = int(seed), int(worlds)
    torch.set_num_threads(1)
    spec = load_system_spec(system)
    parts = load_system_parts(spec)
    common = dict(num_envs=worlds, num_cameras=4, max_steps=500, seed=seed, early_termination=False)
    _, pose_run = evaluate_gated_system(lambda env: pose_env_side(spec, parts, env.config), generator,
                                        episodes=worlds, num_cameras=4, seed=seed, switcher_mode="occlusion",
                                        early_termination=False, return_rollout=True)
    base = make_base_env("sapien", generator, **common, **parts.env_kwargs)
    rendered = deterministic_rollout(base, compose_system(spec, base, parts, variant=options.get("variant", "ours")),
                                     500, exclude=IMAGE_KEYS)
    torch.save({"pose_env": pick(pose_run), "rendered": pick(rendered), "generator": generator, "seed": seed,
                "worlds": worlds}, out)
    print("saved", out)


if __name__ == "__main__":
    main(sys.argv[1:])

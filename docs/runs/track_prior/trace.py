"""One failure-finder batch under a system file, step by step, kept for the study's other scripts.

    .venv/bin/python docs/runs/track_prior/trace.py GENERATOR SEED WORLDS OUT.pt [SYSTEM]

Runs the batch ``GENERATOR`` / ``SEED`` of ``WORLDS`` worlds (a world's walk depends on its batch size) for 500 steps
under ``SYSTEM`` (default ``checkpoints/system.yaml``) on SAPIEN and saves, per world and step, the poses, labels,
controllers, the memory's state, the person's position and velocity, whether each camera has the person in view and
unhidden, the motion cue and the error. Prints each world's Mean Error and their mean.
"""

from __future__ import annotations

import sys

import torch

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, deterministic_rollout, make_base_env
from pamc_torchrl.training.system import compose_system, load_system_parts, load_system_spec

STEPS = 500
KEPT = {"pose": keys.POSE, "label": keys.SWITCH_LABEL, "controller": keys.CONTROLLER, "memory": keys.TARGET_MEMORY,
        "person": keys.GT_TARGET_POSITION, "person_velocity": keys.GT_TARGET_VELOCITY, "in_view": keys.GT_IN_VIEW,
        "visible": keys.GT_VISIBLE, "visible_fraction": keys.GT_VISIBLE_FRACTION, "cue": keys.MOTION_CUE,
        "error": ("next", *keys.GT_ERROR)}


def main(generator: str, seed: str, worlds: str, out: str, system: str = "checkpoints/system.yaml") -> None:
    torch.set_num_threads(1)
    spec = load_system_spec(system)
    parts = load_system_parts(spec)
    base = make_base_env("sapien", generator, num_envs=int(worlds), num_cameras=4, max_steps=STEPS, seed=int(seed),
                         early_termination=False, **parts.env_kwargs)
    rollout = deterministic_rollout(base, compose_system(spec, base, parts), STEPS, exclude=IMAGE_KEYS)
    kept = {name: rollout.get(key).clone() for name, key in KEPT.items() if key in rollout.keys(True)}
    torch.save(kept, out)
    error = kept["error"].abs().mean(-1).mean(-1).mean(-1)
    print("per-world Mean Error", [round(float(e), 2) for e in error], "mean", round(float(error.mean()), 3))


if __name__ == "__main__":
    main(*sys.argv[1:])

"""One validation world under release 0.12 and with the motion cue, step by step, as a picture.

    .venv/bin/python docs/runs/motion_cue/refound.py GENERATOR SEED WORLDS WORLD OUT.png

Runs the failure finder's batch ``GENERATOR`` / ``SEED`` (``WORLDS`` worlds: a world's walk depends on its batch) for
500 steps under ``checkpoints/system.yaml`` with ``memory.motion_cue_pixels`` 0 (release 0.12's memory) and 3 (the
cue), and plots world ``WORLD``: the cameras' mean error per step, the steps with no camera called seeing, and the
steps at which a still camera was cued while nobody was called seeing.
"""

from __future__ import annotations

import sys
from dataclasses import replace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402

from pamc_torchrl.envs import keys  # noqa: E402
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, deterministic_rollout, make_base_env  # noqa: E402
from pamc_torchrl.training.system import compose_system, load_system_parts, load_system_spec  # noqa: E402

STEPS = 500


def run(generator: str, seed: int, worlds: int, world: int, pixels: int) -> dict[str, torch.Tensor]:
    spec = load_system_spec("checkpoints/system.yaml")
    spec = replace(spec, memory=replace(spec.memory, motion_cue_pixels=pixels))
    parts = load_system_parts(spec)
    base = make_base_env("sapien", generator, num_envs=worlds, num_cameras=4, max_steps=STEPS, seed=seed,
                         early_termination=False, **parts.env_kwargs)
    ro = deterministic_rollout(base, compose_system(spec, base, parts), STEPS, exclude=IMAGE_KEYS)[world]
    label = ro[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    out = {"error": ro[("next", *keys.GT_ERROR)].abs().mean(-1).mean(-1), "blind": ~label.any(-1)}
    if keys.MOTION_CUE in ro.keys(True):
        out["cued"] = (ro[keys.MOTION_CUE].squeeze(-1) > 0.5).any(-1) & out["blind"]
    return out


def main(generator: str, seed: str, worlds: str, world: str, out: str) -> None:
    torch.set_num_threads(1)
    runs = {name: run(generator, int(seed), int(worlds), int(world), px) for name, px in
            (("release 0.12", 0), ("motion cue (0.13)", 3))}
    fig, axes = plt.subplots(2, 1, figsize=(9, 4.6), sharex=True)
    for ax, (name, r) in zip(axes, runs.items()):
        t = torch.arange(STEPS)
        ax.fill_between(t, 0, 60, where=r["blind"].numpy(), color="0.85", step="mid", label="no camera called seeing")
        ax.plot(t, r["error"].numpy(), color="tab:red" if "0.12" in name else "tab:blue", lw=1.0, label="mean error")
        if "cued" in r:
            cued = t[r["cued"]]
            ax.plot(cued, torch.full_like(cued, 57, dtype=torch.float32), "|", color="k", ms=6, label="cue taken")
        ax.set_ylim(0, 60)
        ax.set_ylabel("deg")
        ax.set_title(f"{name}: {float(r['error'].mean()):.2f} deg", fontsize=10, loc="left")
        ax.legend(loc="upper right", fontsize=7, ncol=3)
    axes[-1].set_xlabel("step")
    fig.suptitle(f"{generator}, seed {seed}, world {world} (batch of {worlds})", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=80)


if __name__ == "__main__":
    main(*sys.argv[1:])

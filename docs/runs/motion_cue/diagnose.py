"""Would a still camera's frame difference find a lost person? Counted on one validation batch, nothing changed.

    .venv/bin/python docs/runs/motion_cue/diagnose.py GENERATOR SEED WORLDS OUT.pt [SYSTEM]

Runs ``SYSTEM`` (default: the shipped ``checkpoints/system.yaml``) on the failure finder's batch ``GENERATOR`` /
``SEED`` of ``WORLDS`` worlds (a world's walk depends on its batch: use the batch size its records hold), 500
steps, keeping the images, and saves per camera-step: still (its pose equals the step before's), the pixels changed
since the step before (a channel moved by more than 8 of 255), the changed pixels on the person's mask (the truth,
``target_mask``), the person's visible pixels, in view, labelled seeing, and the world's steps without a seeing
label. ``summarize`` prints the counts.
"""

from __future__ import annotations

import sys

import torch

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.rollouts import deterministic_rollout, make_base_env
from pamc_torchrl.training.system import compose_system, load_system_parts, load_system_spec

STEPS = 500
DELTA = 8


def run(generator: str, seed: int, worlds: int, out: str, system: str = "checkpoints/system.yaml") -> None:
    torch.set_num_threads(1)
    spec = load_system_spec(system)
    parts = load_system_parts(spec)
    base = make_base_env("sapien", generator, num_envs=worlds, num_cameras=4, max_steps=STEPS, seed=seed,
                         early_termination=False, target_mask=True, **parts.env_kwargs)
    exclude = [keys.CROP, ("next", *keys.CROP), ("next", *keys.PIXELS), keys.VIEW_HISTORY,
               ("next", *keys.VIEW_HISTORY), ("next", *keys.GT_MASK)]
    ro = deterministic_rollout(base, compose_system(spec, base, parts), STEPS, exclude=exclude)
    pix = ro[keys.PIXELS]  # (B, T, N, H, W, 3)
    pose = ro[keys.POSE]
    mask = ro[keys.GT_MASK]  # (B, T, N, H, W)
    diff = (pix[:, 1:].to(torch.int16) - pix[:, :-1].to(torch.int16)).abs().amax(-1) > DELTA
    still = (pose[:, 1:] == pose[:, :-1]).all(-1)
    label = ro[keys.SWITCH_LABEL].squeeze(-1)[:, 1:] > 0.5
    unseen = torch.zeros(label.shape[:2])
    run_ = torch.zeros(label.shape[0])
    for t in range(label.shape[1]):
        run_ = torch.where(label[:, t].any(-1), torch.zeros_like(run_), run_ + 1)
        unseen[:, t] = run_
    record = {
        "still": still, "changed": diff.sum((-2, -1)), "changed_on_person": (diff & mask[:, 1:]).sum((-2, -1)),
        "changed_near_person": (diff & dilate(mask[:, 1:])).sum((-2, -1)),
        "visible_px": mask[:, 1:].sum((-2, -1)), "in_view": ro[keys.GT_IN_VIEW].squeeze(-1)[:, 1:] > 0.5,
        "label": label, "unseen": unseen, "error": ro[("next", *keys.GT_ERROR)].abs().mean(-1)[:, 1:],
    }
    torch.save(record, out)
    summarize(record)


def dilate(mask: torch.Tensor, r: int = 2) -> torch.Tensor:
    m = mask.float().flatten(0, -3).unsqueeze(1)
    return (torch.nn.functional.max_pool2d(m, 2 * r + 1, 1, r) > 0).reshape(mask.shape)


def summarize(r: dict) -> None:
    lost = (r["unseen"] >= 3)[..., None].expand_as(r["still"])
    still, changed = r["still"], r["changed"]
    visible = r["visible_px"] > 0
    print(f"camera-steps {still.numel()}, in lost worlds {int(lost.sum())}, of them still {int((lost & still).sum())}")
    for k in (1, 3, 6, 12):
        cue = lost & still & (changed >= k)
        near = cue & (r["changed_near_person"] >= 0.5 * changed)
        print(f"  still, >= {k:2d} px changed: {int(cue.sum()):6d} camera-steps; person visible {int((cue & visible).sum())}, "
              f"changes mostly near the person {int(near.sum())}; lost steps with the person visible in a still "
              f"camera {int((lost & still & visible).sum())}")
    lost_w = r["unseen"] >= 3
    any_vis = (visible & still).any(-1) & lost_w
    any_cue = (still & (changed >= 3)).any(-1) & lost_w
    print(f"  lost world-steps {int(lost_w.sum())}; with a still camera showing the person {int(any_vis.sum())}; "
          f"with a still camera cue (>= 3 px) {int(any_cue.sum())}; both {int((any_vis & any_cue).sum())}")
    notlost_still = (~lost) & still
    print(f"  not lost, still camera-steps {int(notlost_still.sum())}; with >= 3 px changed "
          f"{int((notlost_still & (changed >= 3)).sum())}, of them person visible {int((notlost_still & (changed >= 3) & visible).sum())}")


if __name__ == "__main__":
    if sys.argv[1] == "--summarize":
        summarize(torch.load(sys.argv[2]))
    else:
        run(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], *sys.argv[5:])

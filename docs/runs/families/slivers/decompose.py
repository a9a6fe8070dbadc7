"""Rendered validation worlds (seed 1e6, 500 steps, 4 cameras, 80x80), the shipped system: the Mean Error split
by the switcher's label and by the truth, the hidden camera-steps split into *slivers* (some of the person's pixels
in view, no more than the label's 0.1 % of the image) and fully hidden ones; and the honestly blind cameras' error
by what their world's falsely seeing cameras look at (a sliver of the person, or no pixel of it).
python docs/runs/families/slivers/decompose.py N MAP [OUT.json]
"""
import json
import sys

import torch

from pamc_torchrl.envs import keys as K
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import MemorySpec, SwitcherSpec, SystemSpec

torch.set_num_threads(1)
n, scen = int(sys.argv[1]), sys.argv[2]
# the study's switcher file (no longer shipped; docs/runs/families/four_members/README.md rebuilds it),
# LastSeenMemory on the pose side, no gates
system = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                    switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"), memory=MemorySpec())
m, ro = evaluate_system("ours", system, scen, episodes=n, seed=1000000, max_steps=500, num_cameras=4,
                        early_termination=False, return_rollout=True)
lab = ro[K.SWITCH_LABEL][..., 0] > 0.5  # (worlds, steps, cameras); 500-step episodes, every step counts
gt = ro[K.GT_VISIBLE][..., 0]
sliver = ~gt & (ro[K.GT_VISIBLE_FRACTION][..., 0] > 0)
err = ro["next", *K.GT_ERROR].abs().mean(-1)
out = {"map": scen, "worlds": n, "mean_error_deg": m["mean_error_deg"], "success_rate": m["success_rate"],
       "cells": {}, "honestly_blind": {}}
print(f"{scen}: {m['mean_error_deg']:.2f} deg / {m['success_rate']:.3f}")
cells = [("visible, labelled seeing", lab & gt), ("visible, labelled blind", ~lab & gt),
         ("sliver, labelled seeing", lab & sliver), ("sliver, labelled blind", ~lab & sliver),
         ("fully hidden, labelled seeing", lab & ~gt & ~sliver), ("fully hidden, labelled blind", ~lab & ~gt & ~sliver)]
for name, s in cells:
    row = {"share": float(s.float().mean()), "error_deg": float(err[s].mean()) if s.any() else float("nan"),
           "part_of_mean_error": float(err[s].sum() / err.sum())}
    out["cells"][name] = row
    print(f"  {name:30s} share {row['share']:.3f}  error {row['error_deg']:5.1f}  part {row['part_of_mean_error']:.2f}")
# a blind, labelled-blind camera, by the falsely seeing cameras of its world at that step
false_sliver = (lab & sliver).any(-1, keepdim=True).expand_as(gt)
false_empty = (lab & ~gt & ~sliver).any(-1, keepdim=True).expand_as(gt)
honest = ~lab & ~gt
for name, s in [("no falsely seeing camera", honest & ~false_sliver & ~false_empty),
                ("a camera falsely seeing a sliver only", honest & false_sliver & ~false_empty),
                ("a camera falsely seeing no pixel of the person", honest & false_empty)]:
    row = {"camera_steps": int(s.sum()), "error_deg": float(err[s].mean()) if s.any() else float("nan")}
    out["honestly_blind"][name] = row
    print(f"  honestly blind, {name:46s} {row['camera_steps']:6d} camera-steps, error {row['error_deg']:5.1f}")
if len(sys.argv) > 3:
    with open(sys.argv[3], "w") as f:
        json.dump(out, f, indent=1)

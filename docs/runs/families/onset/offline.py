"""Offline: would a camera's "seeing" label be right more often if it had to hold for K steps first?

The shipped system (as ``make table`` runs Ours) on N validation worlds of each MAP; from the labels that drove
(after StillViewGate) it recomputes, without changing the run, the labels of an onset rule: a camera counts as
seeing only from the K-th consecutive step its label says so. Prints recall / specificity (all hidden, fully
hidden, slivers called seeing) of the labels that drove and of K = 2, 3, 4, and how long the runs of "seeing"
labels on hidden camera-steps last.

    python docs/runs/families/onset/offline.py N MAP [MAP ...] > offline.txt
"""
import json
import sys
from dataclasses import replace

import torch

from pamc_torchrl.envs import keys as K
from pamc_torchrl.evaluation.metrics import switcher_scores
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import SYSTEM_FILE, SwitcherSpec, load_system_spec


def onset(label: torch.Tensor, k: int) -> torch.Tensor:
    """``(B, T, N)`` bool labels -> seeing only from the ``k``-th consecutive seeing step on."""
    run = torch.zeros_like(label[:, 0], dtype=torch.long)
    out = torch.zeros_like(label)
    for t in range(label.shape[1]):
        run = torch.where(label[:, t], run + 1, torch.zeros_like(run))
        out[:, t] = run >= k
    return out


torch.set_num_threads(2)
n, maps = int(sys.argv[1]), sys.argv[2:]
result = {}
# the system file's gates (StillViewGate) and memory, with the study's switcher file (no longer shipped;
# docs/runs/families/four_members/README.md rebuilds it)
system = replace(load_system_spec(SYSTEM_FILE), switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"))
for scen in maps:
    m, ro = evaluate_system("ours", system, scen, episodes=n, seed=1000000, max_steps=500, num_cameras=4,
                            early_termination=False, return_rollout=True)
    label = ro[K.SWITCH_LABEL][..., 0] > 0.5
    gt, fraction = ro[K.GT_VISIBLE][..., 0], ro[K.GT_VISIBLE_FRACTION][..., 0]
    rows = {}
    for k in (1, 2, 3, 4):
        said = onset(label, k)
        s = {key.removeprefix("switcher_"): round(float(v), 4)
             for key, v in switcher_scores(said, gt, fraction=fraction).items()}
        rows[f"K={k}"] = s
    # runs of seeing labels on hidden steps: how many of the hidden seeing steps sit in runs of length 1, 2, 3+
    false = label & ~gt
    lengths = []
    for b in range(label.shape[0]):
        for c in range(label.shape[2]):
            r = 0
            for t in range(label.shape[1]):
                if false[b, t, c]:
                    r += 1
                elif r:
                    lengths.append(r)
                    r = 0
            if r:
                lengths.append(r)
    lengths = torch.tensor(lengths or [0])
    steps = lengths.sum().clamp_min(1)
    runs = {"1": float(lengths[lengths == 1].sum() / steps), "2-3": float(lengths[(lengths >= 2) & (lengths <= 3)].sum() / steps),
            "4+": float(lengths[lengths >= 4].sum() / steps)}
    result[scen] = {"mean_error_deg": m["mean_error_deg"], "success_rate": m["success_rate"], "onset": rows,
                    "false_seeing_steps_in_runs_of": runs}
    print(f"{scen} ({n} worlds): {m['mean_error_deg']:.2f} deg / {m['success_rate']:.3f}; false-seeing steps in runs "
          + ", ".join(f"{k}: {v:.2f}" for k, v in runs.items()))
    for k, s in rows.items():
        print(f"  {k}: recall {s['recall']:.3f} specificity {s['specificity']:.3f} fully hidden "
              f"{s['specificity_fully_hidden']:.3f} slivers seeing {s['sliver_seeing']:.3f}", flush=True)
print(json.dumps(result))

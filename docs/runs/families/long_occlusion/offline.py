"""How good is each guess of where the person is, in the stretches where no camera sees (validation worlds only).

The shipped system (Ours with the still-view gate) drives N validation worlds of MAP; on the world-steps where no
camera is labelled seeing and none truly sees, every guess below is scored as the error (mean of |pitch| and |yaw|
error, as the Mean Error) the cameras would have if they pointed exactly at it, against the person's position one
step later, bucketed by LastSeenMemory's count of unseen steps. ``actual`` is what the system's cameras had.
python docs/runs/families/long_occlusion/offline.py N MAP OUT.json [CACHE.pt]   (from the repository root)
The rollout's keys read here are cached (default ``runs/long_occlusion/MAPN.pt``; ``street10.pt`` and ``hall10.pt``
there were made with 0.4's system) and read back on the next run.
"""
import json
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "temporal"))
from _rollout import shipped_rollout  # noqa: E402

from pamc_torchrl.envs import keys as K  # noqa: E402
from pamc_torchrl.evaluation.metrics import valid_step_mask  # noqa: E402
from pamc_torchrl.modules.baselines import TYPICAL_AIM_HEIGHT_M  # noqa: E402
from pamc_torchrl.modules.memory import MEMORY_KEY  # noqa: E402
from pamc_torchrl.world.geometry import direction_angles_deg, wrap_deg  # noqa: E402

n, scen, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
cache = Path(sys.argv[4] if len(sys.argv) > 4 else f"runs/long_occlusion/{scen}{n}.pt")  # kept for reruns
if cache.exists():
    metrics, ro = torch.load(cache, weights_only=False)
else:
    metrics, ro = shipped_rollout(n, scen)
    ro = ro.select(("next", "done"), K.SWITCH_LABEL, K.GT_VISIBLE, MEMORY_KEY, ("next", K.GT_TARGET_POSITION),
                   ("next", *K.POSE), ("next", *K.GT_ERROR), K.CONTROLLER)
    cache.parent.mkdir(parents=True, exist_ok=True)
    torch.save((metrics, ro), cache)
valid = valid_step_mask(ro.get(("next", "done")))  # (B, T)
label = ro[K.SWITCH_LABEL][..., 0] > 0.5  # (B, T, N)
visible = ro[K.GT_VISIBLE][..., 0]
memory = ro[MEMORY_KEY]  # (B, T, 8): the state after this step's update
position, velocity, unseen = memory[..., 0:3], memory[..., 3:6], memory[..., 6]
seen_once = memory[..., 7] > 0.5
truth = ro[("next", K.GT_TARGET_POSITION)].clone()
truth[..., 2] = TYPICAL_AIM_HEIGHT_M
cams = ro[("next", *K.POSE)][..., :3]  # (B, T, N, 3)
mask = valid & ~label.any(-1) & ~visible.any(-1) & seen_once & (unseen >= 3)
# where the pose controller alone would aim: what the system did once the memory stopped (u > 25)
actual = ro[("next", *K.GT_ERROR)].abs().mean(-1).mean(-1)  # (B, T)


def error_of(point):  # (B, T, 3) -> (B, T): mean over cameras of the (|pitch| + |yaw|) / 2 error
    p_true, y_true = direction_angles_deg(cams, truth[..., None, :])
    p_guess, y_guess = direction_angles_deg(cams, point[..., None, :])
    return (((p_true - p_guess).abs() + wrap_deg(y_true - y_guess).abs()) / 2).mean(-1)


def at_height(p):
    p = p.clone()
    p[..., 2] = TYPICAL_AIM_HEIGHT_M
    return p


guesses = {"actual": actual, "hold (last seen)": error_of(at_height(position))}
for cap in (10, 25, 50, 100, 500):
    guesses[f"moved on, at most {cap} steps"] = error_of(at_height(position + velocity * unseen.clamp(max=cap)[..., None]))
for tau in (25, 50):
    steps = tau * (1 - torch.exp(-unseen / tau))
    guesses[f"moved on, slowing (tau {tau})"] = error_of(at_height(position + velocity * steps[..., None]))
buckets = {"3-25": (3, 25), "26-60": (26, 60), "61-150": (61, 150), ">150": (151, 10_000)}
result = {"map": scen, "worlds": n, "mean_error_deg": round(float(metrics["mean_error_deg"]), 3),
          "world_steps": int(valid.sum()), "buckets": {}}
for name, (lo, hi) in buckets.items():
    m = mask & (unseen >= lo) & (unseen <= hi)
    count = int(m.sum())
    result["buckets"][name] = {"world_steps": count, "share": round(count / int(valid.sum()), 4),
                               **{g: round(float(v[m].mean()), 2) if count else None for g, v in guesses.items()}}
print(json.dumps(result, indent=1))
Path(out).write_text(json.dumps(result, indent=1))

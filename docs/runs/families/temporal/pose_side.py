"""Where the pose side loses to the GT gate's: the pose-driven camera-steps of Ours (with the still-view gate) and of
the GT gate on the same N validation worlds of MAP, split by what the camera really saw and by whether another camera
of the world was labelled seeing without seeing (its ray then misleads the pose controller).
python docs/runs/families/temporal/pose_side.py N MAP OUT.json
"""
import json
import sys

import torch

from pamc_torchrl.envs import keys as K
from pamc_torchrl.evaluation.metrics import valid_step_mask
from pamc_torchrl.modules.policy import POSE_SIDE
from _rollout import shipped_rollout

n, scen, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
result = {"map": scen, "worlds": n}
for policy in ("ours", "gt_gate"):
    m, ro = shipped_rollout(n, scen, policy=policy)
    valid = valid_step_mask(ro.get(("next", "done")))[..., None]  # (B, T, 1)
    error = ro.get(("next", *K.GT_ERROR)).abs().mean(-1)  # (B, T, N): the Mean Error's per camera-step term
    pose_driven = (ro[K.CONTROLLER] == POSE_SIDE) & valid
    visible = ro[K.GT_VISIBLE][..., 0]
    label = ro[K.SWITCH_LABEL][..., 0] > 0.5
    false_in_world = ((label & ~visible).sum(-1, keepdim=True) - (label & ~visible).long()) > 0  # another camera
    truly_seeing_others = (visible.sum(-1, keepdim=True) - visible.long())
    total = float((error * valid).sum())
    parts = {}
    for name, mask in (("visible (called hidden)", pose_driven & visible),
                       ("hidden, another camera falsely seeing", pose_driven & ~visible & false_in_world),
                       ("hidden, no false label, 0 others truly seeing", pose_driven & ~visible & ~false_in_world
                        & (truly_seeing_others == 0)),
                       ("hidden, no false label, >= 1 other truly seeing", pose_driven & ~visible & ~false_in_world
                        & (truly_seeing_others > 0))):
        count = int(mask.sum())
        parts[name] = {"share_of_camera_steps": round(count / int(valid.expand_as(mask).sum()), 4),
                       "mean_error_deg": round(float(error[mask].mean()), 2) if count else None,
                       "share_of_the_maps_error": round(float(error[mask].sum()) / total, 4)}
    result[policy] = {"mean_error_deg": round(float(m["mean_error_deg"]), 2), "pose_driven": parts}
print(json.dumps(result, indent=1))
open(out, "w").write(json.dumps(result, indent=1))

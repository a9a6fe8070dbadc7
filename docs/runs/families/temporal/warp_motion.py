"""After the still-view gate: is there motion in a view that the camera's own turn does not explain?

A camera turns about its optical centre, so its previous image maps onto the current one by a homography
K_t R_t^T R_{t-1} K_{t-1}^-1 that does not depend on the scene's depth. Warped so, a static scene lines up (up to
resampling); the walking person does not. Per camera-step labelled seeing by the shipped system (with the gate),
the share of pixels whose warped-previous and current colours differ by more than DELTA, for the truly seeing
camera-steps against the fully hidden ones: its AUC and what a threshold keeping 95 % / 99 % of the true ones
would catch.
python docs/runs/families/temporal/warp_motion.py N MAP OUT.json
"""
import json
import math
import sys

import torch
import torch.nn.functional as F

from pamc_torchrl.envs import keys as K
from pamc_torchrl.evaluation.metrics import valid_step_mask
from _rollout import shipped_rollout
from pamc_torchrl.world.rig import RigConfig

n, scen, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
m, ro = shipped_rollout(n, scen)  # with the gate
rig = RigConfig()
lab = ro[K.SWITCH_LABEL][..., 0] > 0.5  # (B, T, N), after the gate
gt = ro[K.GT_VISIBLE][..., 0]
empty = ~gt & (ro[K.GT_VISIBLE_FRACTION][..., 0] == 0)
done = ro.get(("next", "done"))[..., 0]  # (B, T)
same_episode = torch.zeros_like(done)
same_episode[:, 1:] = ~done[:, :-1]  # step t continues step t-1's episode
valid = (valid_step_mask(ro.get(("next", "done"))) & same_episode)[..., None].expand_as(lab)
view = ro[K.PIXELS].movedim(-1, -3).float()  # (B, T, N, 3, H, W): the env's (H, W, 3) moved channels-first
pose = ro[K.POSE].double()  # (B, T, N, 6)
H, W = view.shape[-2:]


def rotation(pitch_deg: torch.Tensor, yaw_deg: torch.Tensor) -> torch.Tensor:
    """R_z(yaw) R_y(-pitch): camera (forward, left, up) -> world, as camera_quaternion."""
    p, y = torch.deg2rad(pitch_deg), torch.deg2rad(yaw_deg)
    cp, sp, cy, sy = torch.cos(p), torch.sin(p), torch.cos(y), torch.sin(y)
    rz = torch.stack([torch.stack([cy, -sy, 0 * cy], -1), torch.stack([sy, cy, 0 * cy], -1),
                      torch.stack([0 * cy, 0 * cy, 1 + 0 * cy], -1)], -2)
    ry = torch.stack([torch.stack([cp, 0 * cp, -sp], -1), torch.stack([0 * cp, 1 + 0 * cp, 0 * cp], -1),
                      torch.stack([sp, 0 * cp, cp], -1)], -2)  # R_y(-pitch)
    return rz @ ry


def focal(zoom: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    return W / 2 * zoom / math.tan(math.radians(rig.fov_h_deg)), H / 2 * zoom / math.tan(math.radians(rig.fov_v_deg))


def warped_previous(now: torch.Tensor, before: torch.Tensor, p_now: torch.Tensor, p_before: torch.Tensor):
    """``before`` (M, 3, H, W) resampled into ``now``'s camera; and the mask of pixels it covers."""
    v, u = torch.meshgrid(torch.arange(H, dtype=torch.float64) + 0.5, torch.arange(W, dtype=torch.float64) + 0.5,
                          indexing="ij")
    fx, fy = focal(p_now[:, 5])
    ray = torch.stack([torch.ones_like(u).expand(len(fx), H, W), -(u - W / 2) / fx[:, None, None],
                       -(v - H / 2) / fy[:, None, None]], -1)  # (M, H, W, 3) camera frame
    r_now, r_before = rotation(p_now[:, 3], p_now[:, 4]), rotation(p_before[:, 3], p_before[:, 4])
    rel = r_before.transpose(-1, -2) @ r_now  # now-camera -> before-camera
    d = torch.einsum("mij,mhwj->mhwi", rel, ray)
    fxb, fyb = focal(p_before[:, 5])
    ub = W / 2 - fxb[:, None, None] * d[..., 1] / d[..., 0]
    vb = H / 2 - fyb[:, None, None] * d[..., 2] / d[..., 0]
    grid = torch.stack([ub / W * 2 - 1, vb / H * 2 - 1], -1).float()
    inside = (d[..., 0] > 0) & (grid.abs() < 0.98).all(-1)
    return F.grid_sample(before, grid, mode="bilinear", align_corners=False), inside


true_seeing, false_seeing = lab & gt & valid, lab & empty & valid
idx = torch.nonzero(true_seeing | false_seeing)  # (M, 3): world, step, camera
feats = {**{f"moved_d{d}": [] for d in (24, 48, 96)}, "unwarped_d48": []}
kinds = []
for chunk in idx.split(2048):
    b, t, c = chunk.T
    warped, inside = warped_previous(view[b, t, c], view[b, t - 1, c], pose[b, t, c], pose[b, t - 1, c])
    diff = (view[b, t, c] - warped).abs().amax(-3)  # (M, H, W)
    for d in (24, 48, 96):
        feats[f"moved_d{d}"].append(((diff > d) & inside).float().sum((-2, -1)) / inside.float().sum((-2, -1)).clamp(min=1))
    # the check of the warp: without it (the previous image as it is), a turning camera's static scene differs
    plain = (view[b, t, c] - view[b, t - 1, c]).abs().amax(-3)
    feats["unwarped_d48"].append(((plain > 48) & inside).float().sum((-2, -1)) / inside.float().sum((-2, -1)).clamp(min=1))
    kinds.append(true_seeing[b, t, c])


def auc(neg: torch.Tensor, pos: torch.Tensor) -> float:
    """P(a false-seeing value < a true-seeing value)."""
    ranks = torch.cat([neg, pos]).argsort().argsort().double() + 1
    return float((ranks[len(neg):].sum() - len(pos) * (len(pos) + 1) / 2) / (len(neg) * len(pos)))


kind = torch.cat(kinds)
result = {"map": scen, "worlds": n, "true_seeing": int(kind.sum()), "false_seeing": int((~kind).sum()),
          "mean_error_deg": float(m["mean_error_deg"]), "features": {}}
for name, parts in feats.items():
    x = torch.cat(parts)
    pos, neg = x[kind], x[~kind]
    row = {"auc": round(auc(neg, pos), 3), "median_true": round(float(pos.median()), 4),
           "median_false": round(float(neg.median()), 4) if len(neg) else None}
    for keep in (0.95, 0.99):
        thr = torch.quantile(pos, 1 - keep)
        row[f"caught_keeping_{int(keep * 100)}pct_true"] = round(float((neg < thr).float().mean()), 3) if len(neg) else None
    result["features"][name] = row
print(json.dumps(result, indent=1))
open(out, "w").write(json.dumps(result, indent=1))

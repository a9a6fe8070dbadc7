"""Does the crop move when the person is in it? Per camera-step, how much the switcher's crop changed over the
last k steps, for the camera-steps the shipped system labels seeing: visible ones (the person is there) against
fully hidden ones (a camera left staring at the occluder). Prints each feature's AUC (false seeing below true
seeing) and, at the threshold that keeps 95 % of the true seeing ones, the share of false ones it would catch.
python docs/runs/families/temporal/crop_motion.py N MAP OUT.json
"""
import json
import sys

import torch

from pamc_torchrl.envs import keys as K
from pamc_torchrl.evaluation.metrics import valid_step_mask
from _rollout import shipped_rollout

n, scen, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
m, ro = shipped_rollout(n, scen, still_view=False)  # the system as it was before the gate
lab = ro[K.SWITCH_LABEL][..., 0] > 0.5  # (B, T, N)
gt = ro[K.GT_VISIBLE][..., 0]
empty = ~gt & (ro[K.GT_VISIBLE_FRACTION][..., 0] == 0)
valid = valid_step_mask(ro.get(("next", "done")))[..., None].expand_as(lab)
crop = ro[K.CROP].movedim(-1, -3).float()  # (B, T, N, 3, H, W): the env's (H, W, 3) moved channels-first
pose = ro[K.POSE][..., 3:5, None, None].float()  # (B, T, N, 2, 1, 1): the camera's pitch and yaw
h, w = crop.shape[-2:]
centre = crop[..., h // 4: 3 * h // 4, w // 4: 3 * w // 4]


def change(x: torch.Tensor, k: int) -> torch.Tensor:
    """mean |x_t - x_{t-k}| per camera-step; NaN for t < k."""
    d = torch.full(x.shape[:3], float("nan"))
    d[:, k:] = (x[:, k:] - x[:, :-k]).abs().mean((-3, -2, -1))
    return d


def changed(x: torch.Tensor, k: int, delta: float = 8.0) -> torch.Tensor:
    """share of pixels with some channel changed by more than ``delta`` (of 255) since t - k; NaN for t < k."""
    d = torch.full(x.shape[:3], float("nan"))
    d[:, k:] = ((x[:, k:] - x[:, :-k]).abs().amax(-3) > delta).float().mean((-2, -1))
    return d


def auc(neg: torch.Tensor, pos: torch.Tensor) -> float:
    """P(a false-seeing value < a true-seeing value): 1 separates perfectly, 0.5 not at all."""
    neg, pos = neg[~neg.isnan()], pos[~pos.isnan()]
    ranks = torch.cat([neg, pos]).argsort().argsort().double() + 1
    return float((ranks[len(neg):].sum() - len(pos) * (len(pos) + 1) / 2) / (len(neg) * len(pos)))


true_seeing, false_seeing = lab & gt & valid, lab & empty & valid
result = {"map": scen, "worlds": n, "true_seeing": int(true_seeing.sum()), "false_seeing": int(false_seeing.sum()),
          "mean_error_deg": float(m["mean_error_deg"]), "features": {}}
for name, x in (("crop", crop), ("centre", centre), ("camera_angles", pose)):
    for k in (1, 2, 4, 8):
        d = change(x, k)
        pos, neg = d[true_seeing], d[false_seeing]
        thr = torch.nanquantile(pos, 0.05)
        result["features"][f"{name}_k{k}"] = {
            "auc": round(auc(neg, pos), 3), "median_true": round(float(pos.nanmedian()), 2),
            "median_false": round(float(neg.nanmedian()), 2),
            "caught_at_95pct_true": round(float((neg[~neg.isnan()] < thr).float().mean()), 3)}
# the view did not change over one step or over two (a still camera, or one swinging back and forth): the crop
# (centre half at 2x) and the whole view (the controller's image, where the label counts the person's pixels)
pixels = ro[K.PIXELS].movedim(-1, -3).float()
still = torch.minimum(changed(crop, 1), changed(crop, 2))
still_view = torch.minimum(changed(pixels, 1), changed(pixels, 2))
for name, d in (("changed_k1", changed(crop, 1)), ("changed_k2", changed(crop, 2)), ("still_min_k12", still),
                ("view_changed_k1", changed(pixels, 1)), ("view_still_min_k12", still_view)):
    pos, neg = d[true_seeing], d[false_seeing]
    result["features"][name] = {
        "auc": round(auc(neg, pos), 3), "median_true": round(float(pos.nanmedian()), 4),
        "median_false": round(float(neg.nanmedian()), 4),
        "quantiles_true": [round(float(torch.nanquantile(pos, q)), 5) for q in (0.001, 0.01, 0.05)],
        "true_at_most": {str(t): round(float((pos[~pos.isnan()] <= t).float().mean()), 4) for t in (0.0, 0.001, 0.005)},
        "false_at_most": {str(t): round(float((neg[~neg.isnan()] <= t).float().mean()), 4) for t in (0.0, 0.001, 0.005)}}
# every hidden camera-step labelled seeing (slivers included), and the visible ones labelled blind
for name, mask in (("hidden_labelled_seeing", lab & ~gt & valid), ("visible_labelled_blind", ~lab & gt & valid)):
    result[name] = {"count": int(mask.sum())}
    for feature, x in (("still", still), ("view_still", still_view)):
        d = x[mask]
        result[name][f"{feature}_at_most"] = {str(t): round(float((d[~d.isnan()] <= t).float().mean()), 4)
                                              for t in (0.0, 0.001)}
print(json.dumps(result, indent=1))
open(out, "w").write(json.dumps(result, indent=1))

"""Offline: the change over K steps of a seeing camera's own direction against that of the other seeing cameras' estimate.

python docs/runs/families/false_seeing/motion_offline.py SAVE.pt [SAVE.pt ...]  (saved by rendered_poison.py)
"""
import sys, torch
from pamc_torchrl.modules.baselines import triangulate_poses
from pamc_torchrl.world.geometry import direction_angles_deg
for path in sys.argv[1:]:
    d = torch.load(path)
    pose, lab, gt, err = d["pose"], d["label"], d["gt"], d["err"]
    W, T, N, _ = pose.shape
    for K in (5, 10, 20):
        md = torch.full((W, T, N), float("nan"))
        for i in range(N):
            others = lab.clone(); others[..., i] = False
            ok = lab[..., i] & (others.sum(-1) >= 2)
            est = triangulate_poses(pose, others.float())
            tp_, ty_ = direction_angles_deg(pose[..., i, :3], est)  # (W, T)
            own_p, own_y = pose[..., i, 3], pose[..., i, 4]
            def delta(x):
                out = torch.full_like(x, float("nan")); out[:, K:] = x[:, K:] - x[:, :-K]; return out
            wrap = lambda a: (a + 180) % 360 - 180
            dy = wrap(delta(ty_)) - wrap(delta(own_y)); dp = delta(tp_) - delta(own_p)
            okK = ok.clone(); okK[:, K:] &= ok[:, :-K]; okK[:, :K] = False
            md[..., i] = torch.where(okK, (wrap(dy).abs() + dp.abs()) / 2, torch.tensor(float("nan")))
        v = ~md.isnan(); tp, fp = v & gt, v & ~gt
        print(path.split('/')[-1], "K", K, "checkable TP", int(tp.sum()), "FP", int(fp.sum()))
        for thr in (5, 10, 20):
            f = v & (md > thr)
            print(f"   thr {thr}: FP flagged {float((f & fp).sum() / fp.sum()):.2f} (err {float(err[f & fp].mean()):5.1f}, {float(err[f & fp].sum() / err.sum()):.2f} of all)"
                  f"  TP flagged {float((f & tp).sum() / tp.sum()):.3f} (err {float(err[f & tp].mean()):4.1f})")

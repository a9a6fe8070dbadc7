"""Offline: which labels ConsensusGate would take away on a saved rollout (rendered_poison.py ... SAVE.pt).

python docs/runs/families/false_seeing/consensus_offline.py SAVE.pt
"""
import sys
import torch
from pamc_torchrl.modules.switchers import relabel_outliers

d = torch.load(sys.argv[1])
pose, lab, gt, err = d["pose"], d["label"], d["gt"], d["err"]
tp, fp = lab & gt, lab & ~gt
print(f"true seeing {int(tp.sum())}, false {int(fp.sum())} (error {float(err[fp].mean()):.1f}), Mean Error {float(err.mean()):.2f}")
for thr in (10, 15, 20, 30):
    off = lab & ~relabel_outliers(pose, lab, thr)
    print(f"  {thr:2d} deg: false ones taken {float((off & fp).sum() / fp.sum()):.2f} (error {float(err[off & fp].mean()):5.1f}, "
          f"{float(err[off & fp].sum() / err.sum()):.2f} of all error), true ones {float((off & tp).sum() / tp.sum()):.3f} "
          f"(error {float(err[off & tp].mean()):4.1f})")

"""Ours' error split by the switcher's label against the ground truth (validation worlds, seed 1e6)."""
import sys, torch
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import OWN_SWITCHER, MemorySpec, SwitcherSpec, SystemSpec
from pamc_torchrl.evaluation.metrics import valid_step_mask
from pamc_torchrl.envs import keys as K
torch.set_num_threads(1)
n, scen = int(sys.argv[1]), sys.argv[2]
sw = sys.argv[3] if len(sys.argv) > 3 else None
# the switcher file sw (none: the vision file's own), LastSeenMemory on the pose side, no gates
system = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                    switcher=SwitcherSpec(file=sw or OWN_SWITCHER), memory=MemorySpec())
m, ro = evaluate_system("ours", system, scen, episodes=n, seed=1000000, max_steps=500, num_cameras=4,
                        early_termination=False, return_rollout=True)
valid = valid_step_mask(ro.get(("next", "done")))[..., None].expand(-1, -1, 4)
lab = ro[K.SWITCH_LABEL][..., 0] > 0.5
gt = ro[K.GT_VISIBLE][..., 0]
err = ro["next", *K.GT_ERROR].abs().mean(-1)
none = (~lab).all(-1, keepdim=True).expand_as(lab)
anyone = gt.any(-1, keepdim=True).expand_as(lab)
print(f"{scen} {sw}: {m['mean_error_deg']:.2f} / {m['success_rate']:.3f}")
tot = float(err[valid].sum())
for name, sel in [("TP", lab & gt), ("FP", lab & ~gt), ("FN", ~lab & gt), ("TN", ~lab & ~gt),
                  ("FN, nobody labelled", ~lab & gt & none), ("TN, nobody labelled", ~lab & ~gt & none),
                  ("FN, someone labelled", ~lab & gt & ~none), ("TN, someone labelled", ~lab & ~gt & ~none),
                  ("nobody labelled, nobody sees", none & ~anyone), ("nobody labelled, someone sees", none & anyone)]:
    s = sel & valid
    print(f"  {name:22s} share {float(s.float().sum() / valid.sum()):.3f}  mean err {float(err[s].mean()):6.2f}  "
          f"part of total {float(err[s].sum()) / tot:.2f}")

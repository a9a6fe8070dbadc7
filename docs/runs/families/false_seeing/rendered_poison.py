"""Rendered validation worlds (seed 1e6, 500 steps, 4 cameras, 80x80), the shipped system or another pose file:
Mean Error split by the switcher's label against the truth, and the honestly blind cameras' error by what
the other cameras of their world are labelled.
python docs/runs/families/false_seeing/rendered_poison.py N MAP [POSE [SAVE.pt]]  (SAVE: poses, labels, truth, errors)
"""
import sys
import torch
from pamc_torchrl.envs import keys as K
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import MemorySpec, SwitcherSpec, SystemSpec

torch.set_num_threads(1)
n, scen = int(sys.argv[1]), sys.argv[2]
pose = sys.argv[3] if len(sys.argv) > 3 else "checkpoints/pose_controller.pt"
# the study's switcher file (no longer shipped; docs/runs/families/four_members/README.md rebuilds it),
# LastSeenMemory on the pose side, no gates
system = SystemSpec(vision="checkpoints/vision_controller.pt", pose=pose,
                    switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"), memory=MemorySpec())
m, ro = evaluate_system("ours", system, scen, episodes=n, seed=1000000, max_steps=500, num_cameras=4,
                        early_termination=False, return_rollout=True)
lab = ro[K.SWITCH_LABEL][..., 0] > 0.5            # (worlds, steps, cameras); 500-step episodes, all steps valid
gt = ro[K.GT_VISIBLE][..., 0]
err = ro["next", *K.GT_ERROR].abs().mean(-1)
if len(sys.argv) > 4:
    torch.save({"pose": ro[K.POSE], "label": lab, "prob": ro[K.SWITCH_PROB][..., 0], "gt": gt, "err": err}, sys.argv[4])
print(f"{scen} ({pose}): {m['mean_error_deg']:.2f} deg / {m['success_rate']:.3f}")
for name, s in [("seeing, labelled seeing", lab & gt), ("hidden, labelled seeing (false)", lab & ~gt),
                ("seeing, labelled hidden", ~lab & gt), ("hidden, labelled hidden", ~lab & ~gt)]:
    print(f"  {name:32s} share {float(s.float().mean()):.3f}  error {float(err[s].mean()):5.1f}  "
          f"part of the Mean Error {float(err[s].sum() / err.sum()):.2f}")
true_seeing = (lab & gt).sum(-1, keepdim=True).expand_as(gt)
false_seeing = (lab & ~gt).sum(-1, keepdim=True).expand_as(gt)
for k in range(4):
    for f in (False, True):
        s = ~lab & ~gt & (true_seeing == k) & ((false_seeing > 0) == f)
        if s.sum() > 20:
            e = err[s]
            print(f"  hidden and labelled so, {k} truly seeing, {'a' if f else 'no'} false one in the world: "
                  f"{int(s.sum()):5d} camera-steps, error {float(e.mean()):5.1f} (median {float(e.median()):4.1f})")

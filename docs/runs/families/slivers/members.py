"""Which switcher calls a hidden person seen: on N validation worlds of MAP driven by the shipped system, the
share of each kind of camera-step that each switcher (the shipped ensemble's members and any given files)
labels seeing, judged on the same crops and psi.
python docs/runs/families/slivers/members.py N MAP [SWITCHER.pt ...]
"""
import sys

import torch

from pamc_torchrl.envs import keys as K
from pamc_torchrl.training.checkpoint import load_switcher
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import MemorySpec, SwitcherSpec, SystemSpec
from pamc_torchrl.training.switcher_training import _logits

torch.set_num_threads(1)
n, scen, extra = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
# the study's switcher file (no longer shipped; docs/runs/families/four_members/README.md rebuilds it),
# LastSeenMemory on the pose side, no gates
system = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                    switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"), memory=MemorySpec())
_, ro = evaluate_system("ours", system, scen, episodes=n, seed=1000000, max_steps=500, num_cameras=4,
                        early_termination=False, return_rollout=True)
gt = ro[K.GT_VISIBLE][..., 0].flatten()
fraction = ro[K.GT_VISIBLE_FRACTION][..., 0].flatten()
label = (ro[K.SWITCH_LABEL][..., 0] > 0.5).flatten()
crop, psi = ro[K.CROP].flatten(0, 2), ro[K.VISION_FEATURES].flatten(0, 2)
views = {"crop": crop, "psi": psi, "pixels": ro[K.PIXELS].flatten(0, 2)}  # what each switcher reads ((H, W, 3) images)
ensemble, _ = load_switcher("checkpoints/switcher_ensemble.pt")
switchers = {"ensemble (shipped)": ensemble, "own (psi only)": ensemble.members[0],
             "crop member (crop + psi)": ensemble.members[1]}
switchers.update({path: load_switcher(path)[0] for path in extra})
kinds = {"visible": gt, "sliver": ~gt & (fraction > 0), "fully hidden": ~gt & (fraction == 0),
         "fully hidden, the shipped label seeing": ~gt & (fraction == 0) & label}
print(f"{scen}, {n} worlds: camera-steps " + ", ".join(f"{k} {int(v.sum())}" for k, v in kinds.items()))
with torch.no_grad():
    for name, sw in switchers.items():
        psi_only = not hasattr(sw, "members") and getattr(sw, "crop_zoom", None) is None  # a LearnedSwitcher
        prob = torch.cat([torch.sigmoid(sw.logit(psi[i:i + 2048].float()))[..., 0] if psi_only else
                          torch.sigmoid(_logits(sw, views, slice(i, i + 2048)))
                          for i in range(0, len(gt), 2048)])
        seeing = prob > sw.threshold
        print(f"  {name:48s} " + "  ".join(f"{k}: {float(seeing[v].float().mean()):.3f}" for k, v in kinds.items()),
              flush=True)

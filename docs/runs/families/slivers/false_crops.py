"""What the switcher takes for the person: crops of fully hidden camera-steps labelled seeing (top rows) and, for
comparison, visible ones labelled seeing (bottom row), from the shipped system on N validation worlds of MAP.
python docs/runs/families/slivers/false_crops.py N MAP OUT.jpg
"""
import sys

import cv2
import numpy as np
import torch

from pamc_torchrl.envs import keys as K
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import MemorySpec, SwitcherSpec, SystemSpec

torch.set_num_threads(1)
n, scen, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
# the study's switcher file (no longer shipped; docs/runs/families/four_members/README.md rebuilds it),
# LastSeenMemory on the pose side, no gates
system = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                    switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"), memory=MemorySpec())
m, ro = evaluate_system("ours", system, scen, episodes=n, seed=1000000, max_steps=500, num_cameras=4,
                        early_termination=False, return_rollout=True)
lab = ro[K.SWITCH_LABEL][..., 0] > 0.5
gt = ro[K.GT_VISIBLE][..., 0]
empty = ~gt & (ro[K.GT_VISIBLE_FRACTION][..., 0] == 0)
crop = ro[K.CROP]  # (B, T, N, H, W, 3) uint8
g = torch.Generator().manual_seed(0)


def pick(mask: torch.Tensor, k: int) -> list[np.ndarray]:
    idx = torch.nonzero(mask)
    idx = idx[torch.randperm(len(idx), generator=g)[:k]]
    return [crop[b, t, c].numpy() for b, t, c in idx.tolist()]


false, true = pick(lab & empty, 16), pick(lab & gt, 8)
print(f"{scen}: {int((lab & empty).sum())} fully hidden camera-steps labelled seeing of {int(empty.sum())}")
rows = [np.concatenate(false[i:i + 8], 1) for i in range(0, len(false) - 7, 8)] + [np.concatenate(true, 1)]
img = cv2.resize(np.concatenate(rows, 0), None, fx=2, fy=2, interpolation=cv2.INTER_NEAREST)
cv2.imwrite(out, img[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, 88])

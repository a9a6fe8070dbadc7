"""Which earlier step a falsely "seeing" camera repeats: the lag at which its pose first equals an earlier one.

Reads the rollout cached by ``offline.py`` (``runs/long_occlusion/MAP10.pt``: the shipped system with the still-view
gate of lags (1, 2) on 10 validation worlds). The rig's actions are discrete, so a camera back at an earlier pose sees
the same still scene; the counts say which ``StillViewGate`` lags would catch the cycles left.
python docs/runs/families/long_occlusion/lag_repeats.py street10 hall10
"""
import sys

import torch

from pamc_torchrl.envs import keys as K
from pamc_torchrl.evaluation.metrics import valid_step_mask

for name in sys.argv[1:]:
    metrics, ro = torch.load(f"runs/long_occlusion/{name}.pt", weights_only=False)
    label = ro[K.SWITCH_LABEL][..., 0] > 0.5
    visible = ro[K.GT_VISIBLE][..., 0]
    after = ro[("next", *K.POSE)]
    pose = torch.cat([after[:, :1] * float("nan"), after[:, :-1]], 1)  # the pose each image was taken at
    valid = valid_step_mask(ro.get(("next", "done")))[..., None]
    false_seeing = label & ~visible & valid
    seen = torch.zeros_like(label)
    first = []
    for lag in range(1, 13):
        repeat = torch.zeros_like(label)
        repeat[:, lag:] = (pose[:, lag:] - pose[:, :-lag]).abs().amax(-1) < 1e-4
        first.append(int((false_seeing & repeat & ~seen).sum()))
        seen |= repeat
    print(f"{name}: {int(false_seeing.sum())} camera-steps labelled seeing without seeing; first pose repeat at lag "
          f"1..12: {first}")

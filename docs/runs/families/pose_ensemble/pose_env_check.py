"""Pose env check of the averaging in evaluate_ensemble.py (occlusion labels, 30 worlds, seed 1e6, 500 steps):
the ensemble of a controller with itself equals it; the ensemble of two lies between them.

python docs/runs/families/pose_ensemble/pose_env_check.py POSE_A POSE_B
"""
import sys

import torch

from pamc_torchrl.training.checkpoint import load_pose_controller
from pamc_torchrl.training.rollouts import evaluate_gated_system

torch.set_num_threads(1)


class MeanPoseNet(torch.nn.Module):  # as in evaluate_ensemble.py
    def __init__(self, nets):
        super().__init__()
        self.nets = torch.nn.ModuleList(nets)
        self.config = nets[0].config

    def forward(self, pose, label):
        outs = [net(pose, label) for net in self.nets]
        log_probs = torch.stack([torch.log_softmax(logits, -1) for logits, _ in outs])
        logits = torch.logsumexp(log_probs, 0) - torch.log(torch.tensor(float(len(outs))))
        return logits, torch.stack([value for _, value in outs]).mean(0)


def ensemble(*paths):
    members = [load_pose_controller(p)[0] for p in paths]
    members[0].module = MeanPoseNet([m.module for m in members])
    return members[0]


a, b = sys.argv[1], sys.argv[2]
for name, controller in [("A", ensemble(a)), ("B", ensemble(b)), ("A+A", ensemble(a, a)), ("A+B", ensemble(a, b))]:
    for scenario in ("corridor", "market"):
        m = evaluate_gated_system(lambda env: controller, scenario, episodes=30, num_cameras=4, seed=1000000,
                                  switcher_mode="occlusion", early_termination=False)
        print(f"{name:4s} {scenario:9s} blind cameras {m['per_controller']['pose']['mean_error_deg']:.3f} deg")

"""Pose env check of the averaging in evaluate_ensemble.py (occlusion labels, 30 worlds, seed 1e6, 500 steps):
the ensemble of a controller with itself equals it; the ensemble of two lies between them.

python docs/runs/families/pose_ensemble/pose_env_check.py POSE_A POSE_B
"""
import sys
from pathlib import Path

import torch

from pamc_torchrl.evaluation.runners import evaluate_gated_system

sys.path.insert(0, str(Path(__file__).parent))
from evaluate_ensemble import ensemble  # noqa: E402

torch.set_num_threads(1)
a, b = sys.argv[1], sys.argv[2]
for name, controller in [("A", ensemble(a)), ("B", ensemble(b)), ("A+A", ensemble(a, a)), ("A+B", ensemble(a, b))]:
    for scenario in ("corridor", "market"):
        m = evaluate_gated_system(lambda env: controller, scenario, episodes=30, num_cameras=4, seed=1000000,
                                  switcher_mode="occlusion", early_termination=False)
        print(f"{name:4s} {scenario:9s} blind cameras {m['per_controller']['pose']['mean_error_deg']:.3f} deg")

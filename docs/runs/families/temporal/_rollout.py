"""What the study scripts of this folder run: the shipped system (or the GT gate) on the first N validation worlds."""
import torch

from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import GatesSpec, MemorySpec, StillViewGateSpec, SwitcherSpec, SystemSpec


def shipped_rollout(worlds: int, scenario: str, *, policy: str = "ours", still_view: bool = True,
                    seed: int = 1_000_000):
    """``(metrics, rollout)`` of ``policy`` with the shipped files, 500 steps, 4 cameras, running on after a loss;
    ``still_view``: ours with StillViewGate (max_changed_share 0, its default lags; shipped since release 0.5)."""
    torch.set_num_threads(1)
    gates = GatesSpec(still_view=StillViewGateSpec(max_changed_share=0.0) if still_view and policy == "ours" else None)
    system = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                        switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"), gates=gates,
                        memory=MemorySpec())
    return evaluate_system(policy, system, scenario, episodes=worlds, seed=seed, max_steps=500, num_cameras=4,
                           early_termination=False, return_rollout=True)

"""What the study scripts of this folder run: the shipped system (or the GT gate) on the first N validation worlds."""
import torch

from pamc_torchrl.training.phase2 import evaluate_shipped_vision_system


def shipped_rollout(worlds: int, scenario: str, *, policy: str = "ours", still_view: bool = True,
                    seed: int = 1_000_000):
    """``(metrics, rollout)`` of ``policy`` with the shipped files, 500 steps, 4 cameras, running on after a loss;
    ``still_view``: ours with StillViewGate (as shipped since session 15)."""
    torch.set_num_threads(1)
    return evaluate_shipped_vision_system(
        policy, "checkpoints/vision_controller.pt", "checkpoints/pose_controller.pt", scenario, episodes=worlds,
        seed=seed, max_steps=500, num_cameras=4, early_termination=False, pose_memory=True, return_rollout=True,
        switcher_checkpoint="checkpoints/switcher_ensemble.pt",
        still_view_share=0.0 if still_view and policy == "ours" else None)

"""TorchRL's own multi-agent stack runs on our env with no adapters (examples/ippo_pose_env.py)."""

import sys
from pathlib import Path

import torch
from torchrl.envs import ParallelEnv
from torchrl.envs.utils import check_env_specs

from pamc_torchrl.envs import PoseTrackingEnv, keys

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import ippo_pose_env  # noqa: E402


def test_ippo_improves_mean_camera_reward():
    cfg = ippo_pose_env.IPPOConfig(num_workers=2, worlds_per_worker=32, frames_per_batch=3200, iterations=6,
                                   minibatch_size=800, seed=0)
    history = ippo_pose_env.train(cfg)
    assert len(history) == 6
    # measured: -0.07 -> +0.5 over these 6 iterations; a broken env/spec contract stays flat
    assert history[-1] > history[0] + 0.2, history


def test_parallel_env_of_batched_pose_envs():
    env = ParallelEnv(2, lambda: PoseTrackingEnv("garden", num_envs=3, num_cameras=3, seed=0))
    try:
        check_env_specs(env)
        td = env.rollout(4)
        assert td["next", keys.REWARD].shape == (2, 3, 4, 3, 1)  # (workers, worlds, time, cameras, 1)
        assert td[keys.POSE].dtype == torch.float32
    finally:
        env.close()

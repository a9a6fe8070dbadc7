"""`make demo`: run a controller on the held-out maps and print the paper's metrics.

For now the controller is the VirtualTracker (the ground-truth upper bound of every table)
on the numerical PoseTrackingEnv; later issues switch the demo to the trained system on the
rendered env.

    python recipes/demo.py num_envs=20 scenarios=[garden]
"""

from __future__ import annotations

import time

import hydra
import torch
from omegaconf import DictConfig

from pamc_torchrl.envs import PoseTrackingEnv
from pamc_torchrl.evaluation import tracking_metrics
from pamc_torchrl.modules import VirtualTracker


@hydra.main(config_path="conf", config_name="demo", version_base=None)
def main(cfg: DictConfig) -> None:
    torch.set_num_threads(2)
    print(f"{'map':12s} {'controller':16s} {'Mean Error (deg)':>17s} {'Success Rate':>13s} {'episodes':>9s}")
    for scenario in cfg.scenarios:
        env = PoseTrackingEnv(scenario, num_envs=cfg.num_envs, num_cameras=cfg.num_cameras,
                              max_steps=cfg.max_steps, seed=cfg.seed)
        start = time.perf_counter()
        with torch.no_grad():
            rollout = env.rollout(cfg.max_steps, VirtualTracker.from_env(env))
        m = tracking_metrics(rollout)
        print(f"{scenario:12s} {'virtual tracker':16s} {m['mean_error_deg']:17.2f} {m['success_rate']:13.3f} "
              f"{cfg.num_envs:9d}   ({time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()

"""Pose env, validation worlds (seed 1e6, 500 steps, 4 cameras): a pose controller's blind cameras with honest
occlusion labels and with FalseSeeingSwitcher's false "seeing" episodes (defaults), and under the latter by what
the other cameras are labelled.  python docs/runs/families/false_seeing/pose_poison.py POSE[,POSE...] MAP[,MAP...]
"""
import sys
import torch
from pamc_torchrl.envs import keys as K
from pamc_torchrl.modules import FalseSeeingSwitcher, RandomSwitcher
from pamc_torchrl.modules.policy import POSE_SIDE, make_phase1_policy
from pamc_torchrl.training.checkpoint import load_pose_controller
from pamc_torchrl.evaluation.rollouts import deterministic_rollout, make_base_env

torch.set_num_threads(1)
for scen in sys.argv[2].split(","):
    for path in sys.argv[1].split(","):
        pose, _ = load_pose_controller(path)
        row, ro = [], None
        for name in ("honest", "false seeing"):
            base = make_base_env("pose", scen, num_envs=30, num_cameras=4, max_steps=500, seed=1000000,
                                 early_termination=False)
            switcher = RandomSwitcher(4, mode="occlusion") if name == "honest" else FalseSeeingSwitcher(4, seed=1000001)
            ro = deterministic_rollout(base, make_phase1_policy(base, pose, switcher=switcher), 500)
            err = ro["next", *K.GT_ERROR].abs().mean(-1)
            row.append(f"{name}: blind {float(err[ro[K.CONTROLLER] == POSE_SIDE].mean()):5.2f}")
        print(f"{scen:12s} {path:40s} " + " | ".join(row))
        lab, gt = ro[K.SWITCH_LABEL][..., 0] > 0.5, ro[K.GT_VISIBLE][..., 0]
        true_seeing = (lab & gt).sum(-1, keepdim=True).expand_as(gt)
        false_seeing = (lab & ~gt).sum(-1, keepdim=True).expand_as(gt)
        for k in (1, 2):
            parts = []
            for f in (False, True):
                s = ~lab & ~gt & (true_seeing == k) & ((false_seeing > 0) == f)
                parts.append(f"{'a' if f else 'no'} false one {float(err[s].mean()):5.1f}")
            print(f"    blind, {k} truly seeing: " + ", ".join(parts))

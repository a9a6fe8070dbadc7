"""Probe: how much do switcher-like false "seeing" labels hurt the shipped pose controller (pose env)?

Labels = gt_visible, except cameras in a sticky "false seeing" episode: label 1 while hidden, and they act
uniformly at random (a vision controller that lost the person). Errors start per hidden camera-step with
probability p and last a geometric time of mean L steps.
"""
import sys
import torch
from tensordict.nn import TensorDictModuleBase
from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.modules.policy import SwitchGatedPolicy, make_pose_actor
from pamc_torchrl.training.checkpoint import load_pose_controller
from pamc_torchrl.evaluation.rollouts import deterministic_rollout
from pamc_torchrl.evaluation.metrics import tracking_metrics
from pamc_torchrl.modules.memory import LastSeenMemory

torch.set_num_threads(1)


class NoisySwitcher(TensorDictModuleBase):
    def __init__(self, p, mean_len, seed):
        super().__init__()
        self.in_keys, self.out_keys = [keys.GT_VISIBLE], [keys.SWITCH_LABEL]
        self.p, self.end = p, 1.0 / mean_len
        self.g = torch.Generator().manual_seed(seed)
        self.err = None

    def forward(self, td):
        vis = td.get(keys.GT_VISIBLE)
        if self.err is None:
            self.err = torch.zeros_like(vis)
        u = torch.rand(vis.shape, generator=self.g)
        start = (~vis) & (u < self.p)
        stop = torch.rand(vis.shape, generator=self.g) < self.end
        self.err = (self.err | start) & ~stop & ~vis
        td.set(("agents", "false_seeing"), self.err.clone())
        return td.set(keys.SWITCH_LABEL, (vis | self.err).float())


class LostTracker(TensorDictModuleBase):
    def __init__(self, env, seed):
        super().__init__()
        self.vt = VirtualTracker.from_env(env, out_keys=[keys.VISION_ACTION])
        self.in_keys = list(self.vt.in_keys) + [("agents", "false_seeing")]
        self.out_keys = [keys.VISION_ACTION]
        self.g = torch.Generator().manual_seed(seed)

    def forward(self, td):
        td = self.vt(td)
        a = td.get(keys.VISION_ACTION)
        rnd = torch.randint(0, 11, a.shape, generator=self.g)
        lost = td.get(("agents", "false_seeing"), torch.zeros(*a.shape, 1, dtype=torch.bool))[..., 0]
        return td.set(keys.VISION_ACTION, torch.where(lost, rnd, a))


ckpt = sys.argv[1] if len(sys.argv) > 1 else "checkpoints/pose_controller.pt"
pose, _ = load_pose_controller(ckpt)
for name in ["hall", "courtyard", "corridor", "market"]:
    row = []
    for p, L in [(0.0, 1), (0.02, 20), (0.05, 20)]:
        env = PoseTrackingEnv(name, num_envs=30, num_cameras=4, seed=1_000_000, early_termination=False, max_steps=500)
        policy = SwitchGatedPolicy(LostTracker(env, 1), NoisySwitcher(p, L, 2), make_pose_actor(pose))
        r = deterministic_rollout(env, policy, 500)
        vis = r[keys.GT_VISIBLE][..., 0]
        err = r["next", *keys.GT_ERROR].abs().mean(-1) if ("next", *keys.GT_ERROR) in r.keys(True) else None
        m = tracking_metrics(r)
        fs = float(r["agents", "false_seeing"].float().mean())
        # error of the honest cameras: visible ones (VirtualTracker) and hidden not-lost ones (pose controller)
        hidden_ok = (~vis) & ~r["agents", "false_seeing"][..., 0]
        e = r[keys.GT_ERROR].abs().mean(-1)
        row.append(f"p={p} L={L}: all {m['mean_error_deg']:.2f} fs {fs:.3f} pose-side {float(e[hidden_ok].mean()):.2f}")
    print(name, " | ".join(row), flush=True)

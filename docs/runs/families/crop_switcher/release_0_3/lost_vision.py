"""Probe: after LastSeenMemory's horizon, with nobody labelled seeing, the vision controller's own proposal
drives every camera (its search) instead of the pose controller (which turns toward the camera set's middle)."""
import sys, torch
from pamc_torchrl.envs import keys as K
from pamc_torchrl.modules.memory import LastSeenMemory
from pamc_torchrl.modules.policy import SwitchGatedPolicy, make_pose_actor
from pamc_torchrl.modules.systems import make_vision_actor, freeze
from pamc_torchrl.training.checkpoint import load_vision_system, load_pose_controller
from pamc_torchrl.evaluation.rollouts import make_base_env, deterministic_rollout, IMAGE_KEYS
from pamc_torchrl.evaluation.metrics import tracking_metrics
torch.set_num_threads(1)


class LostToVision(LastSeenMemory):
    def forward(self, td):
        td = super().forward(td)
        state = td.get(self.memory_key)
        seeing = td.get(self.label_key)[..., 0] > 0.5
        lost = (~seeing.any(-1, keepdim=True)) & (state[..., 7:8] > 0.5) & (state[..., 6:7] > self.horizon_steps)
        a = td.get(self.action_key)
        return td.set(self.action_key, torch.where(lost.expand_as(a), td.get(K.VISION_ACTION), a))


n, maps, mode = int(sys.argv[1]), sys.argv[2].split(","), sys.argv[3]
vision, switcher, data = load_vision_system("checkpoints/vision_controller.pt")
pose, _ = load_pose_controller("checkpoints/pose_controller.pt")
freeze(pose); freeze(vision)
for scen in maps:
    base = make_base_env("sapien", scen, num_envs=n, num_cameras=4, max_steps=500, seed=1_000_000,
                         resolution=(80, 80), shader="minimal", shadows=False, early_termination=False)
    cls = LostToVision if mode == "vision" else LastSeenMemory
    side = cls(make_pose_actor(pose), rig=base.config.rig, reward=base.config.reward)
    policy = SwitchGatedPolicy(make_vision_actor(vision), switcher, side)
    r = deterministic_rollout(base, policy, 500, exclude=IMAGE_KEYS)
    m = tracking_metrics(r)
    print(f"{scen} {mode}: {m['mean_error_deg']:.2f} / {m['success_rate']:.3f}", flush=True)

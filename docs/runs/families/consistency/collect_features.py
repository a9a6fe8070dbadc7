"""Collect the shipped system's switcher inputs on rendered worlds, for an offline look at the switcher.

Per camera-step: the CNN appearance features (VisionController.encode of the frame), the LSTM output
psi (what the switcher reads), the switcher's probability, gt_visible and the valid mask.

    python docs/runs/families/consistency/collect_features.py families 5000 16 /tmp/feat_train.pt
    python docs/runs/families/consistency/collect_features.py square 1000000 8 /tmp/feat_square.pt
"""
import sys, time, torch
from pamc_torchrl.training.phase2 import load_vision_system, make_base_env, make_tracking_env
from pamc_torchrl.training.checkpoint import load_pose_controller
from pamc_torchrl.modules.systems import make_vision_actor, make_pose_actor, freeze
from pamc_torchrl.modules import SwitchGatedPolicy, LastSeenMemory
from pamc_torchrl.evaluation.metrics import valid_step_mask
from pamc_torchrl.envs import keys as K
from tensordict.nn import set_interaction_type, InteractionType
torch.set_num_threads(1)
scen, seed, worlds, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
vision, switcher, data = load_vision_system("checkpoints/vision_controller.pt")
pose, _ = load_pose_controller("checkpoints/pose_controller.pt"); freeze(pose)
envcfg = data["config"]["env"]
parts = []
for chunk in range(0, worlds, 8):
    base = make_base_env("sapien", scen, num_envs=min(8, worlds - chunk), num_cameras=4, max_steps=500, seed=seed + chunk,
                         resolution=tuple(vision.config.image_size), shader=envcfg.get("shader", "minimal"),
                         shadows=bool(envcfg.get("shadows", False)), early_termination=False)
    policy = SwitchGatedPolicy(make_vision_actor(vision), switcher, LastSeenMemory.from_env(base, make_pose_actor(pose)))
    env = make_tracking_env(base, policy); t = time.time()
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        ro = env.rollout(500, policy, break_when_any_done=False)
    env.close()
    pix = ro[K.PIXELS]
    net = vision.module if hasattr(vision, "module") else vision
    with torch.no_grad():
        cnn = torch.cat([net.encode(pix[:, t].flatten(0, 1)).reshape(*pix.shape[:1], pix.shape[2], -1)[:, None]
                         for t in range(pix.shape[1])], 1)
    parts.append({"cnn": cnn.half(), "psi": ro[K.VISION_FEATURES].half(), "prob": ro[K.SWITCH_PROB][..., 0],
                  "gt": ro[K.GT_VISIBLE][..., 0], "valid": valid_step_mask(ro.get(("next", "done"))),
                  "err": ro[K.GT_ERROR]})
    print(scen, chunk, f"{time.time() - t:.0f} s", flush=True)
    del ro, pix
torch.save({k: torch.cat([p[k] for p in parts]) for k in parts[0]}, out)

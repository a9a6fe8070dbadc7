"""Collect the shipped system's switcher inputs on rendered worlds, for an offline look at the switcher.

Per camera-step: the CNN appearance features (VisionController.encode of the frame), the LSTM output
psi (what the switcher reads), the switcher's probability, gt_visible and the valid mask.

    python docs/runs/families/consistency/collect_features.py families 5000 16 /tmp/feat_train.pt
    python docs/runs/families/consistency/collect_features.py square 1000000 8 /tmp/feat_square.pt
"""
import sys, time, torch
from pamc_torchrl.training.phase2 import evaluate_system, load_vision_system
from pamc_torchrl.training.system import MemorySpec, SystemSpec
from pamc_torchrl.evaluation.metrics import valid_step_mask
from pamc_torchrl.envs import keys as K
torch.set_num_threads(1)
scen, seed, worlds, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
vision, _, _ = load_vision_system("checkpoints/vision_controller.pt")
# the vision file's own switcher, LastSeenMemory on the pose side, no gates
SYSTEM = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                    memory=MemorySpec())
parts = []
for chunk in range(0, worlds, 8):
    t = time.time()
    _, ro = evaluate_system("ours", SYSTEM, scen, episodes=min(8, worlds - chunk), seed=seed + chunk, max_steps=500,
                            num_cameras=4, early_termination=False, return_rollout=True)
    pix = ro[K.PIXELS].movedim(-1, -3)  # the CNN's channels-first (B, T, N, 3, H, W)
    net = vision.module
    with torch.no_grad():
        cnn = torch.cat([net.encode(pix[:, t].flatten(0, 1)).reshape(*pix.shape[:1], pix.shape[2], -1)[:, None]
                         for t in range(pix.shape[1])], 1)
    parts.append({"cnn": cnn.half(), "psi": ro[K.VISION_FEATURES].half(), "prob": ro[K.SWITCH_PROB][..., 0],
                  "gt": ro[K.GT_VISIBLE][..., 0], "valid": valid_step_mask(ro.get(("next", "done"))),
                  "err": ro[K.GT_ERROR]})
    print(scen, chunk, f"{time.time() - t:.0f} s", flush=True)
    del ro, pix
torch.save({k: torch.cat([p[k] for p in parts]) for k in parts[0]}, out)

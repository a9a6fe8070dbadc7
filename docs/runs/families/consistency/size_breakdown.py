"""Does the switcher's error depend on how large the person is in the image? (validation worlds only)

Recall over visible camera-steps binned by the visible target's share of the image; specificity over
hidden camera-steps binned by the share the target had at its last visible step (how large it was before
it went behind something), and by steps since then.

    python docs/runs/families/consistency/size_breakdown.py 8 square,courtyard
"""
import sys, torch
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import MemorySpec, SystemSpec
from pamc_torchrl.evaluation.metrics import valid_step_mask
from pamc_torchrl.envs import keys as K
torch.set_num_threads(1)
# the vision file's own switcher, LastSeenMemory on the pose side, no gates
SYSTEM = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                    memory=MemorySpec())
BINS = (0.0, 0.002, 0.005, 0.01, 0.02, 0.05, 1.0)  # share of the image (80x80: 13, 32, 64, 128, 320 pixels)
for scen in sys.argv[2].split(","):
    m, ro = evaluate_system("ours", SYSTEM, scen, episodes=int(sys.argv[1]), seed=1000000, max_steps=500, num_cameras=4,
                            early_termination=False, return_rollout=True)
    valid = valid_step_mask(ro.get(("next", "done")))[..., None]
    lab = ro[K.SWITCH_LABEL][..., 0] > 0.5
    gt = ro[K.GT_VISIBLE][..., 0] > 0.5
    frac = ro[K.GT_VISIBLE_FRACTION][..., 0]
    last = torch.zeros_like(frac[:, 0]); last_frac = torch.zeros_like(frac)
    for t in range(frac.shape[1]):
        last = torch.where(gt[:, t], frac[:, t], last); last_frac[:, t] = last
    print(f"{scen}: {m['mean_error_deg']:.2f} deg / {m['success_rate']:.3f}")
    for lo, hi in zip(BINS[:-1], BINS[1:]):
        vis = gt & valid & (frac > lo) & (frac <= hi)
        hid = ~gt & valid & (last_frac > lo) & (last_frac <= hi)
        rec = float((vis & lab).sum() / vis.sum().clamp(min=1))
        spec = float((hid & ~lab).sum() / hid.sum().clamp(min=1))
        print(f"  share ({lo:.3f}, {hi:.3f}]: visible steps {int(vis.sum()):6d} recall {rec:.3f} | "
              f"hidden steps (size when last seen) {int(hid.sum()):5d} specificity {spec:.3f}")

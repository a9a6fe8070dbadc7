"""Where do the switcher's false 'seeing' labels happen, and would the other cameras' rays expose them?

For every camera-step the learned switcher labels as seeing, the angle between that camera's optical
axis and the least-squares target of the *other* seeing cameras (triangulate_poses, poses + labels
only). Printed split by the ground truth (true positive / false positive), per number of other seeing
cameras. Validation worlds only (seed 1,000,000).

    python docs/runs/families/consistency/diagnose.py 8 square,courtyard
"""
import sys, time, torch
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import MemorySpec, SystemSpec
from pamc_torchrl.modules.baselines import triangulate_poses
from pamc_torchrl.world.geometry import camera_axes
from pamc_torchrl.world.reward import RewardConfig
from pamc_torchrl.world.rig import RigConfig
from pamc_torchrl.evaluation.metrics import valid_step_mask
from pamc_torchrl.envs import keys as K
torch.set_num_threads(1)
# the vision file's own switcher, LastSeenMemory on the pose side, no gates
SYSTEM = SystemSpec(vision="checkpoints/vision_controller.pt", pose="checkpoints/pose_controller.pt",
                    memory=MemorySpec())
for scen in sys.argv[2].split(","):
    t = time.time()
    m, ro = evaluate_system("ours", SYSTEM, scen, episodes=int(sys.argv[1]), seed=1000000, max_steps=500, num_cameras=4,
                            early_termination=False, return_rollout=True)
    valid = valid_step_mask(ro.get(("next", "done")))  # (B, T)
    lab = ro[K.SWITCH_LABEL][..., 0] > 0.5
    gt = ro[K.GT_VISIBLE][..., 0] > 0.5
    p = ro[K.POSE]
    B, T, N = lab.shape
    angles = torch.full((B, T, N), float("nan"))
    for i in range(N):
        others = lab.clone(); others[..., i] = False
        est = triangulate_poses(p, others.float(), reward=RewardConfig(), zoom_range=RigConfig().zoom_range)
        fwd, _, _ = camera_axes(p[..., i, 3], p[..., i, 4])
        to = est - p[..., i, :3]
        cos = (fwd * to).sum(-1) / to.norm(dim=-1).clamp(min=1e-6)
        angles[..., i] = torch.rad2deg(torch.arccos(cos.clamp(-1, 1)))
    n_others = lab.sum(-1, keepdim=True) - lab.long()
    sel = lab & valid[..., None]
    print(f"{scen}: ours+memory {m['mean_error_deg']:.2f} / {m['success_rate']:.3f}  ({time.time()-t:.0f} s)")
    print(f"  label-1 camera-steps {int(sel.sum())}, false {int((sel & ~gt).sum())}; label-0 steps that were visible {int((~lab & gt & valid[..., None]).sum())}")
    print(f"  negatives (gt 0) {int((~gt & valid[..., None]).sum())}, specificity {float(((~lab) & ~gt & valid[..., None]).sum() / (~gt & valid[..., None]).sum()):.3f}")
    for k in range(N):
        s = sel & (n_others == k)
        if k == 0:
            print(f"  others=0: TP {int((s & gt).sum())} FP {int((s & ~gt).sum())}")
            continue
        tp, fp = angles[s & gt], angles[s & ~gt]
        qs = torch.tensor([0.5, 0.9, 0.99])
        def q(x): return [round(v, 1) for v in (x.quantile(qs).tolist() if len(x) else [])]
        print(f"  others={k}: TP {len(tp)} angle q50/90/99 {q(tp)}  FP {len(fp)} angle q50/90/99 {q(fp)}")
        for thr in (5, 10, 15, 20, 30):
            print(f"     thr {thr:>2} deg: flags FP {float((fp > thr).float().mean()) if len(fp) else 0:.2f}  TP {float((tp > thr).float().mean()) if len(tp) else 0:.3f}")
    torch.save({"angles": angles, "lab": lab, "gt": gt, "valid": valid, "err": ro[K.GT_ERROR]}, f"/tmp/consistency_{scen}.pt")

"""Per-member "seeing" share by the person's mask fraction on MAP's 30 validation worlds (seed 1e6) driven by the shipped
system. python docs/runs/families/search/members_by_size.py MAP OUT.pt (from the repository root)."""
import sys, torch
sys.path.insert(0, "docs/runs/families/temporal")
from _rollout import shipped_rollout
from pamc_torchrl.envs import keys as K
from pamc_torchrl.evaluation.metrics import valid_step_mask
from pamc_torchrl.training.checkpoint import load_switcher
from pamc_torchrl.training.switcher_training import _logits
scen, out = sys.argv[1], sys.argv[2]
metrics, ro = shipped_rollout(30, scen)
valid = valid_step_mask(ro.get(("next", "done")))[..., None].expand(-1, -1, 4)
frac = ro[K.GT_VISIBLE_FRACTION][..., 0]; lab = ro[K.SWITCH_LABEL][..., 0] > 0.5
crop, psi = ro[K.CROP], ro[K.VISION_FEATURES]
ens, _ = load_switcher("checkpoints/switcher_ensemble.pt")
probs = {}
with torch.no_grad():
    for name, sw in {"own": ens.members[0], "crop": ens.members[1]}.items():
        ps = []
        for b in range(crop.shape[0]):
            c, p = crop[b].flatten(0, 1), psi[b].flatten(0, 1)
            if name == "own":
                ps.append(torch.sigmoid(sw.logit(p.float()))[..., 0].view(500, 4))
            else:
                ps.append(torch.sigmoid(_logits(sw, {"crop": c, "psi": p}, slice(None))).view(500, 4))
        probs[name] = torch.stack(ps)
torch.save({"frac": frac, "lab": lab, "valid": valid, "probs": probs, "gt": ro[K.GT_VISIBLE][..., 0],
            "pw": metrics["per_world"]}, out)
for lo, hi in [(0, 0), (0, 0.001), (0.001, 0.003), (0.003, 0.01), (0.01, 0.03), (0.03, 1.0)]:
    m = valid & ((frac == 0) if hi == 0 else ((frac > lo) & (frac <= hi)))
    print(f"{scen} frac ({lo},{hi}] n={int(m.sum())} label {lab[m].float().mean():.3f} own {(probs['own'][m] > 0.5).float().mean():.3f} "
          f"crop {(probs['crop'][m] > 0.5).float().mean():.3f}", flush=True)

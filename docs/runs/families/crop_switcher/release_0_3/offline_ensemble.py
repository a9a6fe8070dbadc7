"""Offline: the own switcher, the round-2 crop switcher and their mean / min / max on the selection camera-steps
(4 validation worlds per map, collected by recipes/train_switcher.py into runs/train_switcher/data). Run from the
repository root after that run."""
import glob, torch
from pamc_torchrl.training.phase2 import load_vision_system
from pamc_torchrl.training.checkpoint import load_switcher
from pamc_torchrl.training.switcher_training import load_switcher_data
from pamc_torchrl.evaluation.metrics import switcher_scores
torch.set_num_threads(1)
_, shipped, _ = load_vision_system("checkpoints/vision_controller.pt", map_location="cpu")
crop, _ = load_switcher("docs/runs/families/crop_switcher/round2/crop_switcher.pt", map_location="cpu",
                        vision_checkpoint="checkpoints/vision_controller.pt")
shipped.eval(); crop.eval()
for d in sorted(glob.glob("runs/train_switcher/data/val_*")):
    data = load_switcher_data(sorted(glob.glob(d + "/chunk_*.pt")))
    with torch.no_grad():
        ps = torch.sigmoid(shipped.logit(data["psi"].float())[..., 0])
        pc = torch.cat([torch.sigmoid(crop.logit(data["crop"][i:i+1024], data["psi"][i:i+1024].float())[..., 0]) for i in range(0, len(ps), 1024)])
    v = data["visible"]
    row = []
    for name, p in [("shipped", ps), ("crop", pc), ("mean", (ps + pc) / 2), ("and", torch.minimum(ps, pc)), ("or", torch.maximum(ps, pc))]:
        s = switcher_scores(p > 0.5, v)
        row.append(f"{name} {float(s['switcher_recall']):.3f}/{float(s['switcher_specificity']):.3f}")
    print(d.split("_", 1)[1].split("/")[-1], " | ".join(row), flush=True)

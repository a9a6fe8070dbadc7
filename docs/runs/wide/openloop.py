"""Open-loop recall / specificity of the release switcher, the wide switcher and their combinations on the selection
camera-steps of runs/switcher_wide/data (this study's command in mask_switcher.yaml collects them):

    .venv/bin/python docs/runs/wide/openloop.py > docs/runs/wide/openloop.txt
"""
import torch, glob
from pamc_torchrl.training.switcher_training import load_switcher_data, _logits
from pamc_torchrl.training.checkpoint import load_switcher
maps = ["random_room","hall","square","street","courtyard","low_room","open_lot","tall_rows"]
data = {m: load_switcher_data(sorted(glob.glob(f"runs/switcher_wide/data/val_{m}/*.pt")), views=True) for m in maps}
files = {"release": "checkpoints/switcher.pt", "wide": "runs/switcher_wide/mask_switcher.pt"}
@torch.no_grad()
def probabilities(switcher):
    """map -> the switcher's probability of "seeing" on each selection camera-step."""
    out = {}
    for m, d in data.items():
        n = len(d["visible"])
        out[m] = torch.cat([torch.sigmoid(_logits(switcher, d, torch.arange(i, min(n, i + 512))).squeeze(-1))
                            for i in range(0, n, 512)])
    return out


def load(path):
    switcher, _ = load_switcher(path, vision_checkpoint="checkpoints/vision_controller.pt")
    return switcher.eval()


probs = {name: probabilities(load(f)) for name, f in files.items()}
def show(label, p):
    cells = []
    rs, ss = [], []
    for m in maps:
        v = data[m]["visible"].bool(); said = p[m] > 0.5
        r = (said & v).sum() / v.sum(); s = (~said & ~v).sum() / (~v).sum()
        rs.append(float(r)); ss.append(float(s)); cells.append(f"{m[:6]}:{r:.3f}/{s:.3f}")
    print(f"{label:14s} meanR {sum(rs)/len(rs):.3f} meanS {sum(ss)/len(ss):.3f} minS {min(ss):.3f} minR {min(rs):.3f} |", " ".join(cells))
show("release", probs["release"]); show("wide", probs["wide"])
show("mean", {m: (probs["release"][m] + probs["wide"][m]) / 2 for m in maps})
show("min", {m: torch.minimum(probs["release"][m], probs["wide"][m]) for m in maps})
show("max", {m: torch.maximum(probs["release"][m], probs["wide"][m]) for m in maps})
for t in (0.6, 0.7, 0.8):
    show(f"wide@{t}", {m: probs["wide"][m] + (0.5 - t) for m in maps})
sw = load("checkpoints/switcher.pt")
print(type(sw).__name__, [type(m).__name__ for m in sw.members], getattr(sw, "reduce", None))
mp = {k: probabilities(member) for k, member in enumerate(sw.members)}
show("mean3", {m: (mp[0][m] + mp[1][m] + probs["wide"][m]) / 3 for m in maps})
show("min(m0,m1) chk", {m: torch.minimum(mp[0][m], mp[1][m]) for m in maps})
rel = {m: torch.minimum(mp[0][m], mp[1][m]) for m in maps}
for t in (0.3, 0.2, 0.1, 0.05):
    show(f"release@{t}", {m: rel[m] + (0.5 - t) for m in maps})

"""Offline: switchers on the selection worlds' camera-steps (train_switcher's val_* chunks), slivers apart.
usage: sliver.py FILE [FILE ...] (a switcher file; an ensemble file is also scored by its crop member alone)"""
import glob, json, sys, torch
from pamc_torchrl.training.checkpoint import load_switcher
from pamc_torchrl.training.switcher_training import load_switcher_data, score_switcher
from pamc_torchrl.modules.switchers import EnsembleSwitcher
torch.set_num_threads(2)
maps = ["random_room", "hall", "square", "street", "courtyard"]
data = {m: load_switcher_data(sorted(glob.glob(f"runs/train_switcher/data/val_{m}/*.pt"))) for m in maps}
keys = ["recall", "specificity", "specificity_fully_hidden", "sliver_seeing"]
print("file", *[f"{m}:" + "/".join(k[:6] for k in keys) for m in maps], sep=" | ")
for path in sys.argv[1:]:
    sw, _ = load_switcher(path)
    todo = [(path, sw)] + ([(path + "[crop]", sw.members[1])] if isinstance(sw, EnsembleSwitcher) else [])
    for name, s in todo:
        r = {m: score_switcher(s, data[m]) for m in maps}
        bal = sum((r[m]["recall"] + r[m]["specificity"]) / 2 for m in maps) / len(maps)
        print(name, f"bal={bal:.4f}", *[m + ":" + "/".join(f"{r[m][k]:.3f}" for k in keys) for m in maps], sep=" | ",
              flush=True)

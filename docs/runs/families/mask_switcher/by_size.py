"""Open loop, by how much of the person shows: the share of camera-steps each switcher calls seeing.

On the selection worlds' camera-steps of a train_switcher run collected with ``collect.views=true`` (its
``val_*`` chunks), per map and per bin of the person's visible mask fraction (0: fully hidden; (0, 0.1 %]:
slivers, below the label's line; above it, visible):

    python docs/runs/families/mask_switcher/by_size.py DATA_DIR NAME=FILE [NAME=FILE ...]

``FILE`` is a switcher file; ``FILE[k]`` scores member ``k`` of an ensemble file alone.
"""
from __future__ import annotations

import glob
import json
import sys
from pathlib import Path

import torch

from pamc_torchrl.training.switcher_training import load_switcher_data

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "aux_fraction"))
from open_loop import named_switcher, probs  # noqa: E402  (the open-loop study's readers)

MAPS = ("random_room", "hall", "square", "street", "courtyard")
BINS = ((0.0, 0.0, "0 (fully hidden)"), (0.0, 0.001, "(0, 0.1 %] slivers"), (0.001, 0.003, "(0.1, 0.3 %]"),
        (0.003, 0.01, "(0.3, 1 %]"), (0.01, 1.0, "above 1 %"))


def main(data_dir: str, named: list[str]) -> dict:
    torch.set_num_threads(2)
    data = {m: load_switcher_data(sorted(glob.glob(f"{data_dir}/val_{m}/*.pt")), views=True) for m in MAPS}
    out = {}
    for item in named:
        name, path = item.split("=", 1)
        switcher, threshold = named_switcher(path)
        rows = {}
        for m in MAPS:
            d = data[m]
            p, f = probs(switcher, d), d["fraction"].float()
            rows[m] = {}
            for lo, hi, label in BINS:
                inside = (f == 0) if hi == 0 else (f > lo) & (f <= hi)
                rows[m][label] = {"camera_steps": int(inside.sum()),
                                  "seeing": round(float((p[inside] > threshold).float().mean()), 4) if inside.any() else None}
        out[name] = {"file": path, "maps": rows}
    print(f"{'map':12s} {'bin':22s} {'steps':>6s} " + " ".join(f"{n:>10s}" for n in out))
    for m in MAPS:
        for _, _, label in BINS:
            cells = [out[n]["maps"][m][label] for n in out]
            print(f"{m:12s} {label:22s} {cells[0]['camera_steps']:6d} "
                  + " ".join(f"{c['seeing']:10.3f}" if c["seeing"] is not None else f"{'-':>10s}" for c in cells))
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], [a for a in sys.argv[2:] if "=" in a])))

"""Open loop: switchers on the selection worlds' camera-steps of a train_switcher run (its ``val_*`` chunks).

Per map: recall, specificity (all hidden), on the fully hidden, slivers called seeing, the ROC's area, and the
specificity at the recall the first file reaches at its own threshold (one threshold for all maps, so the
comparison is of the ROC, not of where a threshold sits on it).

    python docs/runs/families/aux_fraction/open_loop.py DATA_DIR NAME=FILE [NAME=FILE ...]

``FILE`` is a switcher file; ``FILE[k]`` scores member ``k`` of an ensemble file alone.
"""
from __future__ import annotations

import glob
import json
import re
import sys

import torch

from pamc_torchrl.evaluation.metrics import switcher_scores
from pamc_torchrl.training.checkpoint import load_switcher
from pamc_torchrl.training.switcher_training import _logits, load_switcher_data

MAPS = ("random_room", "hall", "square", "street", "courtyard")


def probs(switcher, data, batch: int = 1024) -> torch.Tensor:
    with torch.no_grad():
        return torch.cat([torch.sigmoid(_logits(switcher, data, slice(i, i + batch)))
                          for i in range(0, len(data["visible"]), batch)])


def named_switcher(path: str):
    """``(switcher, threshold)`` of a switcher file, or of member ``k`` of an ensemble file for ``FILE[k]`` (at
    the file's threshold)."""
    member = re.fullmatch(r"(.*)\[(\d+)\]", path)
    switcher, _ = load_switcher(member.group(1) if member else path)
    threshold = switcher.threshold
    return (switcher.members[int(member.group(2))] if member else switcher), threshold


def auc(p: torch.Tensor, visible: torch.Tensor) -> float:
    """The ROC's area: the chance that a visible camera-step scores above a hidden one (ties half)."""
    ranks = torch.empty(len(p))
    order = p.argsort()
    ranks[order] = torch.arange(1, len(p) + 1, dtype=torch.float)
    pos, neg = int(visible.sum()), int((~visible).sum())
    return float((ranks[visible].sum() - pos * (pos + 1) / 2) / (pos * neg))


def main(data_dir: str, named: list[str]) -> dict:
    torch.set_num_threads(2)
    chunks = {m: sorted(glob.glob(f"{data_dir}/val_{m}/*.pt")) for m in MAPS}
    views = all("pixels" in torch.load(c[0], mmap=True, weights_only=True) for c in chunks.values())
    data = {m: load_switcher_data(c, views=views) for m, c in chunks.items()}  # views: a MaskSwitcher can be scored
    out, reference_recall = {}, None
    for item in named:
        name, path = item.split("=", 1)
        switcher, threshold = named_switcher(path)
        p = {m: probs(switcher, data[m]) for m in MAPS}
        visible = torch.cat([data[m]["visible"] for m in MAPS])
        pooled = torch.cat([p[m] for m in MAPS])
        if reference_recall is None:
            reference_recall = float((pooled[visible] > threshold).float().mean())
        matched = float(torch.quantile(pooled[visible].double(), 1.0 - reference_recall))  # this recall, pooled
        rows = {}
        for m in MAPS:
            v, f = data[m]["visible"].bool(), data[m]["fraction"].float()
            s = {k.removeprefix("switcher_"): round(float(x), 4)
                 for k, x in switcher_scores(p[m] > threshold, v, fraction=f).items()}
            s["auc"] = round(auc(p[m], v), 4)
            s["specificity_at_matched_recall"] = round(float((p[m][~v] <= matched).float().mean()), 4)
            s["recall_at_matched"] = round(float((p[m][v] > matched).float().mean()), 4)
            rows[m] = s
        out[name] = {"file": path, "threshold": threshold, "matched_threshold": round(matched, 4), "maps": rows}
        print(f"{name} ({path}; matched threshold {matched:.3f})")
        for m, s in rows.items():
            print(f"  {m:12s} recall {s['recall']:.3f}  spec {s['specificity']:.3f}  fully hidden "
                  f"{s['specificity_fully_hidden']:.3f}  slivers seeing {s['sliver_seeing']:.3f}  auc {s['auc']:.4f}"
                  f"  | matched: recall {s['recall_at_matched']:.3f} spec {s['specificity_at_matched_recall']:.3f}",
                  flush=True)
    return out


if __name__ == "__main__":
    result = main(sys.argv[1], [a for a in sys.argv[2:] if "=" in a])
    print(json.dumps(result))

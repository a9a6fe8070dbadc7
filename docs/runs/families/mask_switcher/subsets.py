"""Open loop: every subset of an ensemble file's members, combined by ``mean`` and ``min``, on the selection worlds.

Each member is scored once per map (the selection worlds' ``val_*`` chunks of a ``collect.views=true`` run); a
subset's probability is the mean (or min) of its members', as ``EnsembleSwitcher(reduce=...)`` computes it. Per
subset: recall / specificity at 0.5 per map, their means over the maps, the ROC's area, and the mean specificity
at the recall the whole ensemble's mean reaches at 0.5 (one threshold pooled over the maps, as in
``../aux_fraction/open_loop.py``: is a subset a better ROC, or the same ROC at another point?), and ``cost``: the
error shares weighted by what each kind costs closed loop (``../error_cost``: 0.23 missed + 0.93 fully hidden called
seeing + 0.27 sliver called seeing, in percent of the camera-steps; lower is better).

    python docs/runs/families/mask_switcher/subsets.py DATA_DIR ENSEMBLE_FILE
"""
from __future__ import annotations

import glob
import itertools
import json
import sys
from pathlib import Path

import torch

from pamc_torchrl.training.checkpoint import load_switcher
from pamc_torchrl.training.switcher_training import load_switcher_data

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "aux_fraction"))
from open_loop import MAPS, auc, probs  # noqa: E402  (the open-loop study's readers)


COST = {"missed": 0.23, "hidden": 0.93, "sliver": 0.27}  # deg per 1 % of the camera-steps (../error_cost)


def reduced(stacked: torch.Tensor, reduce: str) -> torch.Tensor:
    """The members' probabilities combined as ``EnsembleSwitcher(reduce=reduce)`` does."""
    return stacked.mean(0) if reduce == "mean" else stacked.amin(0)


def main(data_dir: str, path: str) -> dict:
    torch.set_num_threads(2)
    ensemble, _ = load_switcher(path)
    member_probs, visible, fully_hidden = {}, {}, {}
    for m in MAPS:
        data = load_switcher_data(sorted(glob.glob(f"{data_dir}/val_{m}/*.pt")), views=True)
        visible[m] = data["visible"].bool()
        fully_hidden[m] = ~visible[m] & (data["fraction"] == 0)
        member_probs[m] = torch.stack([probs(member, data) for member in ensemble.members])
    pooled_visible = torch.cat([visible[m] for m in MAPS])
    whole = torch.cat([member_probs[m].mean(0) for m in MAPS])
    reference_recall = float((whole[pooled_visible] > 0.5).float().mean())
    out = []
    for size in range(1, len(ensemble.members) + 1):
        for subset in itertools.combinations(range(len(ensemble.members)), size):
            for reduce in ("mean", "min") if size > 1 else ("mean",):
                p = {m: reduced(member_probs[m][list(subset)], reduce) for m in MAPS}
                pooled = torch.cat([p[m] for m in MAPS])
                matched = float(torch.quantile(pooled[pooled_visible].double(), 1.0 - reference_recall))
                row = {"members": list(subset), "reduce": reduce, "maps": {}}
                for m in MAPS:
                    v, seeing = visible[m], p[m] > 0.5
                    share = {"missed": v & ~seeing, "hidden": fully_hidden[m] & seeing,
                             "sliver": ~v & ~fully_hidden[m] & seeing}
                    cost = sum(w * 100 * float(share[kind].float().mean()) for kind, w in COST.items())
                    row["maps"][m] = {"cost": round(cost, 4), "recall": round(float(seeing[v].float().mean()), 4),
                                      "specificity": round(float((~seeing[~v]).float().mean()), 4),
                                      "auc": round(auc(p[m], v), 4),
                                      "specificity_at_matched_recall": round(
                                          float((p[m][~v] <= matched).float().mean()), 4)}
                for key in ("recall", "specificity", "auc", "specificity_at_matched_recall", "cost"):
                    row[key] = round(sum(r[key] for r in row["maps"].values()) / len(MAPS), 4)
                row["min_specificity"] = min(r["specificity"] for r in row["maps"].values())
                out.append(row)
    out.sort(key=lambda r: -(r["recall"] + r["specificity"]))
    print(f"{'members':16s} {'reduce':6s} {'recall':>7s} {'spec':>7s} {'min spec':>8s} {'auc':>7s} {'matched':>7s} {'cost':>6s}  "
          + " ".join(f"{m[:9]:>13s}" for m in MAPS) + "   (per map: recall/spec)")
    for r in out:
        print(f"{str(r['members']):16s} {r['reduce']:6s} {r['recall']:7.4f} {r['specificity']:7.4f} "
              f"{r['min_specificity']:8.4f} {r['auc']:7.4f} {r['specificity_at_matched_recall']:7.4f} {r['cost']:6.3f}  "
              + " ".join(f"{r['maps'][m]['recall']:.3f}/{r['maps'][m]['specificity']:.3f}" for m in MAPS))
    return {"file": path, "reference_recall": round(reference_recall, 4), "members": [type(mb).__name__ for mb in ensemble.members], "subsets": out}


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], sys.argv[2])))

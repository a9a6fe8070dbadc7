"""A candidate's atlas records against release 0.12's, world by world (the same worlds: generator, world, seed).

    python docs/runs/vision_wide2/compare_atlas.py CANDIDATE_RECORDS.csv [MORE.csv ...] [--reference=A.csv,B.csv]

The reference is release 0.12's atlas at seed 4242 unless ``--reference`` names other records (the release at another
seed: ``docs/runs/zoom_governor``).

Prints per validation generator the mean error and Success of both, the 80-world means, how many worlds moved by
more than 0.05 deg (and 0.01 deg) either way, the gate's recall and specificity over the worlds, and every world that moved by
more than 1 deg.
"""

from __future__ import annotations

import csv
import statistics
import sys
from pathlib import Path

REFERENCE = Path(__file__).resolve().parents[1] / "exposure" / "records" / "atlas_gain120x8" / "records.csv"
GENERATORS = ("office", "car_park", "hall", "square", "street", "courtyard", "corridor", "market")


def load(*paths: str | Path) -> dict[tuple[str, str, str], dict[str, str]]:
    rows = {}
    for path in paths:
        with open(path, newline="") as f:
            rows.update({(r["generator"], r["world"], r["seed"]): r for r in csv.DictReader(f)})
    return rows


def main(args: list[str]) -> None:
    refs = [a.removeprefix("--reference=").split(",") for a in args if a.startswith("--reference=")]
    paths = [a for a in args if not a.startswith("--reference=")]
    ref, new = load(*(refs[-1] if refs else [REFERENCE])), load(*paths)
    worlds = [k for k in new if k[0] in GENERATORS and k in ref]

    def mean(rows, keys, name):
        return statistics.mean(float(rows[k][name]) for k in keys)

    label = "reference" if refs else "release 0.12"
    print(f"{len(worlds)} worlds in both; {label} -> candidate")
    for g in GENERATORS:
        ks = [k for k in worlds if k[0] == g]
        if ks:
            print(f"  {g:10s} {mean(ref, ks, 'mean_error_deg'):.3f} -> {mean(new, ks, 'mean_error_deg'):.3f} deg   "
                  f"success {mean(ref, ks, 'success_rate'):.3f} -> {mean(new, ks, 'success_rate'):.3f}")
    print(f"  all        {mean(ref, worlds, 'mean_error_deg'):.4f} -> {mean(new, worlds, 'mean_error_deg'):.4f} deg   "
          f"success {mean(ref, worlds, 'success_rate'):.4f} -> {mean(new, worlds, 'success_rate'):.4f}")
    moved = [float(new[k]["mean_error_deg"]) - float(ref[k]["mean_error_deg"]) for k in worlds]
    print(f"  better {sum(d < -0.05 for d in moved)}, worse {sum(d > 0.05 for d in moved)} (by > 0.05 deg); "
          f"median change {statistics.median(moved):+.3f} deg; by > 0.01 deg: better {sum(d < -0.01 for d in moved)}, "
          f"worse {sum(d > 0.01 for d in moved)}")
    for name, rows in ((label, ref), ("candidate", new)):
        total = {c: sum(float(rows[k][c]) for k in worlds) for c in ("gate_hits", "gate_seeing", "gate_rejects",
                                                                     "gate_hidden")}
        print(f"  gate {name}: recall {total['gate_hits'] / total['gate_seeing']:.3f}, "
              f"specificity {total['gate_rejects'] / total['gate_hidden']:.3f}")
    for k, d in zip(worlds, moved):
        if abs(d) > 1:
            print(f"  {k[0]} world {k[1]}: {float(ref[k]['mean_error_deg']):.2f} -> {float(new[k]['mean_error_deg']):.2f}"
                  f" deg, success {float(ref[k]['success_rate']):.3f} -> {float(new[k]['success_rate']):.3f}")


if __name__ == "__main__":
    main(sys.argv[1:])

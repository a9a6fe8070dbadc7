"""Per-generator comparison of failure-finder runs on the same worlds (records.csv of each):

    python docs/runs/vision_wide/compare.py NAME=DIR [NAME=DIR ...]

The first run is the reference. Prints Mean Error / Success / gate recall and specificity per generator and
over the validation rows, checks that the worlds are the same (seed and pose-env figures agree), and the
paired mean difference of each run against the reference with the count of worlds that got better / worse.
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict
from pathlib import Path

VALIDATION = ("office", "car_park", "hall", "square", "street", "courtyard", "corridor", "market")


def read(folder: str) -> dict[tuple[str, int], dict[str, float]]:
    rows = {}
    with open(Path(folder) / "records.csv") as f:
        for r in csv.DictReader(f):
            rows[(r["generator"], int(r["world"]))] = r
    return rows


def figures(rows: list[dict]) -> tuple[float, float, float, float]:
    n = len(rows)
    error = sum(float(r["mean_error_deg"]) for r in rows) / n
    success = sum(float(r["success_rate"]) for r in rows) / n
    hits, seeing = sum(float(r["gate_hits"]) for r in rows), sum(float(r["gate_seeing"]) for r in rows)
    rejects, hidden = sum(float(r["gate_rejects"]) for r in rows), sum(float(r["gate_hidden"]) for r in rows)
    return error, success, hits / max(seeing, 1), rejects / max(hidden, 1)


def main(args: list[str]) -> None:
    runs = [(a.split("=", 1)[0], read(a.split("=", 1)[1])) for a in args]
    ref_name, ref = runs[0]
    print("| generator | " + " | ".join(f"{n} error / success / recall / spec." for n, _ in runs) + " |")
    print("|---" * (len(runs) + 1) + "|")
    groups: dict[str, list] = defaultdict(list)
    for key in ref:
        groups[key[0]].append(key)
    order = [g for g in VALIDATION if g in groups] + [g for g in groups if g not in VALIDATION]
    for label, gens in [*((g, [g]) for g in order), ("validation rows", [g for g in VALIDATION if g in groups])]:
        cells = []
        for name, rows in runs:
            keys = [k for g in gens for k in groups[g] if k in rows]
            if len(keys) != sum(len(groups[g]) for g in gens):
                cells.append("-")
                continue
            e, s, rc, sp = figures([rows[k] for k in keys])
            cells.append(f"{e:.2f} / {s:.3f} / {rc:.3f} / {sp:.3f}")
        print(f"| {label} | " + " | ".join(cells) + " |")
    for name, rows in runs[1:]:
        common = [k for k in ref if k in rows and k[0] in VALIDATION]
        same = all(ref[k]["seed"] == rows[k]["seed"] and ref[k]["pose_env_mean_error_deg"] == rows[k]["pose_env_mean_error_deg"]
                   for k in common)
        diffs = [float(rows[k]["mean_error_deg"]) - float(ref[k]["mean_error_deg"]) for k in common]
        better, worse = sum(d < -0.05 for d in diffs), sum(d > 0.05 for d in diffs)
        print(f"{name} - {ref_name} on {len(common)} validation worlds (same worlds: {same}): "
              f"mean {sum(diffs) / len(diffs):+.3f} deg; better {better}, worse {worse} (by > 0.05 deg)")


if __name__ == "__main__":
    main(sys.argv[1:])

"""Failure-finder runs on the same worlds, summed over the worlds they share with the first (the reference):

    python docs/runs/search_sweep/summarize.py NAME=DIR [NAME=DIR ...]

Per run: Mean Error, Success Rate, the gate's recall and specificity (camera-step counts summed over the worlds)
on the shared worlds, per generator and in all, and the worlds that moved by more than 0.05 deg against the first.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path


def read(folder: str) -> dict[tuple[str, int, int], dict[str, str]]:
    """``records.csv`` by (generator, batch seed, world in the batch)."""
    with open(Path(folder) / "records.csv") as f:
        return {(r["generator"], int(r["seed"]), int(r["world"])): r for r in csv.DictReader(f)}


def figures(rows: list[dict[str, str]]) -> str:
    n = len(rows)
    error = sum(float(r["mean_error_deg"]) for r in rows) / n
    success = sum(float(r["success_rate"]) for r in rows) / n
    recall = sum(float(r["gate_hits"]) for r in rows) / max(sum(float(r["gate_seeing"]) for r in rows), 1.0)
    spec = sum(float(r["gate_rejects"]) for r in rows) / max(sum(float(r["gate_hidden"]) for r in rows), 1.0)
    return f"{error:.2f} / {100 * success:.1f} % / {recall:.3f} / {spec:.3f}"


def main(args: list[str]) -> None:
    runs = [(a.split("=", 1)[0], read(a.split("=", 1)[1])) for a in args]
    shared = [k for k in runs[0][1] if all(k in rows for _, rows in runs)]
    generators = list(dict.fromkeys(k[0] for k in shared))
    print("| generator | " + " | ".join(f"{name}: error / success / recall / spec." for name, _ in runs) + " |")
    print("|---" * (len(runs) + 1) + "|")
    for label, keys in [*((g, [k for k in shared if k[0] == g]) for g in generators), (f"all {len(shared)}", shared)]:
        print(f"| {label} | " + " | ".join(figures([rows[k] for k in keys]) for _, rows in runs) + " |")
    ref_name, ref = runs[0]
    for name, rows in runs[1:]:
        moved = [(k, float(ref[k]["mean_error_deg"]), float(rows[k]["mean_error_deg"])) for k in shared
                 if abs(float(rows[k]["mean_error_deg"]) - float(ref[k]["mean_error_deg"])) > 0.05]
        print(f"\n{name} against {ref_name}: {sum(b < a for _, a, b in moved)} worlds better, "
              f"{sum(b > a for _, a, b in moved)} worse by more than 0.05 deg")
        for (g, seed, w), a, b in moved:
            print(f"  {g} seed {seed} world {w}: {a:.2f} -> {b:.2f} deg")


if __name__ == "__main__":
    main(sys.argv[1:])

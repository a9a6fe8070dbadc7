"""The screen's table: Mean Error per generator and over all worlds, for failure-finder runs on the same worlds.

    python docs/runs/search_zoom/screen.py NAME=RECORDS.csv [NAME=RECORDS.csv ...]

Worlds are matched by generator, seed and index; each run's rows for worlds that another run lacks are left out,
so every column covers the same worlds. Also lists the worlds whose error moved by more than 1 deg.
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict


def main(argv: list[str]) -> None:
    runs = {}
    for arg in argv:
        name, path = arg.split("=", 1)
        runs[name] = {(r["generator"], r["seed"], r["world"]): r for r in csv.DictReader(open(path))}
    shared = set.intersection(*(set(v) for v in runs.values()))
    generators = sorted({k[0] for k in shared})
    print("| generator | worlds | " + " | ".join(runs) + " |")
    print("|---|---|" + "---|" * len(runs))
    for g in generators + ["all"]:
        keys = [k for k in shared if g in ("all", k[0])]
        cells = []
        for rows in runs.values():
            errors = [float(rows[k]["mean_error_deg"]) for k in keys]
            success = [float(rows[k]["success_rate"]) for k in keys]
            cells.append(f"{sum(errors) / len(errors):.3f} / {100 * sum(success) / len(success):.1f} %")
        print(f"| {g} | {len(keys)} | " + " | ".join(cells) + " |")
    moved = defaultdict(list)
    for k in sorted(shared):
        errors = [float(rows[k]["mean_error_deg"]) for rows in runs.values()]
        if max(errors) - min(errors) > 1.0:
            moved[k[0]].append(f"world {k[2]}: " + " / ".join(f"{e:.2f}" for e in errors))
    for g, lines in moved.items():
        print(f"- {g}: " + "; ".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])

"""The validation block (7 maps x 30 worlds, seed 1,000,000) of several systems side by side, from their
``recipes/evaluate.py`` outputs (``DIR/{map}/metrics.json``):

    python docs/runs/a2c_warmup/validation_table.py NAME=DIR [NAME=DIR ...]

Per map: Mean Error / Success / gate recall / specificity (the labels that drove the cameras); the mean row is the
mean of the maps' unrounded figures.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

MAPS = ("random_room", "hall", "square", "street", "courtyard", "corridor", "market")


def main(args: list[str]) -> None:
    runs = [(a.split("=", 1)[0], Path(a.split("=", 1)[1])) for a in args]
    print("| map | " + " | ".join(runs_name for runs_name, _ in runs) + " |")
    print("|---" * (len(runs) + 1) + "|")
    sums = {name: [0.0, 0.0, 0] for name, _ in runs}
    for m in MAPS:
        cells = []
        for name, folder in runs:
            path = folder / m / "metrics.json"
            if not path.is_file():
                cells.append("-")
                continue
            d = json.loads(path.read_text())
            gate = d.get("gate", {})
            sums[name][0] += d["mean_error_deg"]
            sums[name][1] += d["success_rate"]
            sums[name][2] += 1
            cells.append(f"{d['mean_error_deg']:.2f} / {100 * d['success_rate']:.1f} % / "
                         f"{gate.get('gate_recall', float('nan')):.3f} / {gate.get('gate_specificity', float('nan')):.3f}")
        print(f"| {m} | " + " | ".join(cells) + " |")
    print("| **mean** | " + " | ".join(
        f"**{s[0] / s[2]:.2f} / {100 * s[1] / s[2]:.1f} %** ({s[2]} maps)" if s[2] else "-" for s in sums.values()) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])

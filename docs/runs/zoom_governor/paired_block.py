"""Two validation blocks world by world (``DIR/{map}/metrics.json`` of ``recipes/evaluate.py``, the same worlds):

    python docs/runs/zoom_governor/paired_block.py REFERENCE_DIR CANDIDATE_DIR

Per map: the worlds better and worse by more than 0.05 deg, and every world that moved by more than 1 deg; then the
totals and both blocks' means.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

MAPS = ("random_room", "hall", "square", "street", "courtyard", "corridor", "market")


def main(args: list[str]) -> None:
    if len(args) != 2:
        raise SystemExit(__doc__)
    ref_dir, new_dir = (Path(a) for a in args)
    better = worse = 0
    means = {ref_dir: [], new_dir: []}
    for m in MAPS:
        ref, new = (json.loads((d / m / "metrics.json").read_text()) for d in (ref_dir, new_dir))
        for d, run in ((ref_dir, ref), (new_dir, new)):
            means[d].append((run["mean_error_deg"], run["success_rate"]))
        a, b = ref["per_world"]["mean_error_deg"], new["per_world"]["mean_error_deg"]
        up, down = sum(q > p + 0.05 for p, q in zip(a, b)), sum(q < p - 0.05 for p, q in zip(a, b))
        better, worse = better + down, worse + up
        moved = ", ".join(f"world {i} {p:.2f} -> {q:.2f}" for i, (p, q) in enumerate(zip(a, b)) if abs(p - q) > 1)
        print(f"{m:12s} better {down:2d}, worse {up:2d}" + (f"; moved > 1 deg: {moved}" if moved else ""))
    print(f"all          better {better}, worse {worse}")
    for d, rows in means.items():
        print(f"{d}: {sum(r[0] for r in rows) / len(rows):.3f} deg / {100 * sum(r[1] for r in rows) / len(rows):.2f} %")


if __name__ == "__main__":
    main(sys.argv[1:])

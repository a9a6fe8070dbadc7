"""The census in numbers: where the error of the worst worlds comes from, and who let go of the person.

    python docs/runs/lost_worlds/summarize.py CENSUS.csv [CENSUS.csv ...] [--above DEG]

Over the worlds whose Mean Error is above ``DEG`` (default 10) and over all of them: their number, the mean error,
the error-weighted shares of each source (``census.py``'s ``*_share`` columns, weighted by each world's error),
the worlds with a loss and who let go, and the lost camera-steps looking over the person's head.
"""

from __future__ import annotations

import csv
import sys
from collections import Counter

SOURCES = ("vision_in", "vision_out", "pose_in", "pose_out_seen", "pose_out_lost")
SPLIT = ("pose_out_told", "pose_out_untold")
"""``pose_out_seen``'s two parts, in the census files that have them."""
UNTOLD = ("pose_out_missed", "pose_out_hidden")
"""``pose_out_untold``'s two parts, in the census files that have them."""


def summary(rows: list[dict[str, str]], label: str, sources: tuple[str, ...] = SOURCES) -> str:
    n = len(rows)
    if not n:
        return f"| {label} | 0 |" + " |" * (len(sources) + 3)
    error = [float(r["mean_error_deg"]) for r in rows]
    total = sum(error)
    shares = [sum(float(r[f"{s}_share"]) * e for r, e in zip(rows, error)) / total for s in sources]
    lost = [r for r in rows if r["first_loss_step"]]
    who = Counter(r["let_go"] or "at the start" for r in lost)
    lost_share = sum(float(r["lost_share"]) for r in rows) / n
    one = sum(float(r["one_in_view_share"]) for r in rows) / n
    return (f"| {label} | {n} | {total / n:.2f} | " + " | ".join(f"{100 * s:.0f} %" for s in shares)
            + f" | {100 * lost_share:.1f} % | {100 * one:.1f} % | {len(lost)}: "
            + ", ".join(f"{k} {v}" for k, v in who.most_common()) + " |")


def main(args: list[str]) -> None:
    above = 10.0
    if "--above" in args:
        i = args.index("--above")
        above = float(args[i + 1])
        args = args[:i] + args[i + 2:]
    rows = [r for path in args for r in csv.DictReader(open(path))]
    sources = SOURCES
    for parts in (SPLIT, UNTOLD):
        if all(f"{s}_share" in rows[0] for s in parts):
            sources = sources + parts
    print("| worlds | n | Mean Error | " + " | ".join(sources) + " | no camera in view | one camera in view | "
          "lost (>= 10 steps), who let go |")
    print("|---" * (len(sources) + 6) + "|")
    print(summary([r for r in rows if float(r["mean_error_deg"]) > above], f"above {above:g} deg", sources))
    print(summary([r for r in rows if float(r["mean_error_deg"]) <= above], f"{above:g} deg or less", sources))
    print(summary(rows, "all", sources))


if __name__ == "__main__":
    main(sys.argv[1:])

"""How far the memory's estimate is from the person, by the number of cameras called seeing and, with one truly
seeing camera, by its distance to the person.

    python docs/runs/track_prior/estimate_error.py TRACE.pt [TRACE.pt ...]

Reads :mod:`trace` files. On a step where some camera is called seeing the memory's position is that step's estimate.
"""

from __future__ import annotations

import sys

import torch


def load(paths: list[str]) -> dict[str, torch.Tensor]:
    """The traces of ``paths``, their worlds stacked."""
    traces = [torch.load(p) for p in paths]
    return {k: torch.cat([t[k] for t in traces]) for k in traces[0]}


def main(paths: list[str]) -> None:
    t = load(paths)
    label, visible = t["label"].squeeze(-1) > 0.5, t["visible"].squeeze(-1) > 0.5
    off = (t["memory"][..., :2] - t["person"][..., :2]).norm(dim=-1)
    count = label.sum(-1)
    false_seeing = (label & ~visible).any(-1)
    print("| cameras called seeing | steps | estimate off, median | p90 | with a false seeing |")
    print("|---|---|---|---|---|")
    for k in range(1, label.shape[-1] + 1):
        m = count == k
        if m.any():
            q = off[m]
            print(f"| {k} | {int(m.sum())} | {q.median():.2f} m | {q.quantile(0.9):.2f} m | {int((m & false_seeing).sum())} |")
    one = (count == 1) & ~false_seeing
    camera = label.float().argmax(-1)
    position = torch.gather(t["pose"][..., :3], -2, camera[..., None, None].expand(*camera.shape, 1, 3)).squeeze(-2)
    distance = (position - t["person"]).norm(dim=-1)
    print("\n| one camera truly seeing, its distance | steps | estimate off, median | p90 |")
    print("|---|---|---|---|")
    for lo, hi in ((0, 10), (10, 20), (20, 30), (30, 1000)):
        m = one & (distance >= lo) & (distance < hi)
        if m.any():
            print(f"| {lo}-{hi if hi < 1000 else ''} m | {int(m.sum())} | {off[m].median():.2f} m | {off[m].quantile(0.9):.2f} m |")


if __name__ == "__main__":
    main(sys.argv[1:])

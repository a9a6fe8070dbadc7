"""Reads a ``trace.py`` file: where the rendered run and the pose env part, world by world.

    python docs/runs/search_zoom/compare.py TRACE.pt [WORLD ...] [--every=10]

Per world, both runs' Mean Error, the shares of steps with no camera in view and with no camera seeing (visible,
unhidden), the mean number of cameras in view, visible and labelled seeing, and the memory's estimate error (metres,
horizontal) where it is in use; over the batch, the blind cameras' error and the memory's estimate error by the
number of cameras labelled seeing, and the rendered switcher's share of views called seeing by the person's size
in pixels; with world indices, a step-by-step table every ``every`` steps.
"""

from __future__ import annotations

import sys

import torch


def world_summary(run: dict, b: int) -> dict[str, float]:
    in_view = run["in_view"][b].squeeze(-1) > 0.5
    visible = (run["visible"][b].squeeze(-1) > 0.5) & in_view
    label = run["label"][b].squeeze(-1) > 0.5
    out = {"error": run["error"][b].abs().mean().item(),
           "none_in_view": (~in_view.any(-1)).float().mean().item(),
           "none_visible": (~visible.any(-1)).float().mean().item(),
           "in_view": in_view.float().sum(-1).mean().item(), "visible": visible.float().sum(-1).mean().item(),
           "labelled": label.float().sum(-1).mean().item(),
           "recall": ((label & visible).sum() / visible.sum().clamp(min=1)).item()}
    if "memory" in run:
        est = run["memory"][b][:, :2]
        truth = run["target"][b][:, :2]
        unseen = run["memory"][b][:, 6] > 0
        gap = (est - truth).norm(dim=-1)
        out["memory_gap_m"] = gap[unseen].mean().item() if unseen.any() else 0.0
        out["unseen_share"] = unseen.float().mean().item()
    return out


PIXEL_BINS = (0.0, 6.4, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0, float("inf"))


def by_labelled(run: dict) -> list[str]:
    """Blind cameras' error and the memory's estimate error by the number of cameras labelled seeing."""
    label = run["label"].squeeze(-1) > 0.5
    count = label.sum(-1)
    error = run["error"].abs().mean(-1)
    gap = (run["memory"][..., :2] - run["target"][..., :2]).norm(dim=-1) if "memory" in run else None
    lines = []
    for k in range(label.shape[-1] + 1):
        steps = count == k
        blind = steps[..., None] & ~label
        blind_error = error[blind].mean().item() if blind.any() else float("nan")
        estimate = gap[steps].mean().item() if gap is not None and steps.any() else float("nan")
        lines.append(f"| {k} | {steps.float().mean().item():.3f} | {blind_error:.2f} | {estimate:.2f} |")
    return lines


def by_pixels(run: dict, pixels: int) -> list[str]:
    """Share of in-view camera-steps labelled seeing, by the person's visible pixels."""
    size = run["fraction"].squeeze(-1) * pixels
    in_view = run["in_view"].squeeze(-1) > 0.5
    label = run["label"].squeeze(-1) > 0.5
    zoom = run["pose"][..., 5]
    lines = []
    for low, high in zip(PIXEL_BINS[:-1], PIXEL_BINS[1:]):
        m = in_view & (size > low) & (size <= high)
        if m.any():
            lines.append(f"| {low:g}-{high:g} | {int(m.sum())} | {label[m].float().mean().item():.2f} | "
                         f"{zoom[m].mean().item():.2f} |")
    return lines


def main(argv: list[str]) -> None:
    options = dict(a[2:].split("=", 1) for a in argv if a.startswith("--"))
    path, *worlds = [a for a in argv if not a.startswith("--")]
    trace = torch.load(path)
    every = int(options.get("every", 10))
    runs = {"pose_env": trace["pose_env"], "rendered": trace["rendered"]}
    same = (runs["pose_env"]["target"] - runs["rendered"]["target"]).abs().max().item()
    print(f"{trace['generator']} {trace['seed']}: the two runs' person positions differ by at most {same:.3g} m")
    cols = ["error", "none_in_view", "none_visible", "in_view", "visible", "labelled", "recall", "memory_gap_m",
            "unseen_share"]
    print("world run " + " ".join(f"{c:>12}" for c in cols))
    for b in range(trace["worlds"]):
        for name, run in runs.items():
            s = world_summary(run, b)
            print(f"{b:5d} {name[:8]:8s} " + " ".join(f"{s.get(c, float('nan')):12.2f}" for c in cols))
    for name, run in runs.items():
        print(f"\n{name}: cameras labelled seeing | share of steps | blind cameras' error (deg) | estimate error (m)")
        print("\n".join(by_labelled(run)))
    pixels = int(options.get("pixels", 80 * 80))
    print("\nrendered: person's visible pixels | in-view camera-steps | called seeing | mean zoom")
    print("\n".join(by_pixels(runs["rendered"], pixels)))
    for b in map(int, worlds):
        print(f"\nworld {b}: step | per camera: in view / visible / labelled / controller / |error| (pose env ; rendered)"
              " | memory unseen steps, gap m")
        for t in range(0, runs["rendered"]["error"].shape[1], every):
            row = [f"{t:4d}"]
            for name, run in runs.items():
                cams = []
                for n in range(run["error"].shape[2]):
                    iv = int(run["in_view"][b, t, n].item() > 0.5)
                    vi = int(run["visible"][b, t, n].item() > 0.5)
                    la = int(run["label"][b, t, n].item() > 0.5)
                    co = "v" if run["controller"][b, t, n].item() == 1 else "p"
                    cams.append(f"{iv}{vi}{la}{co}{run['error'][b, t, n].abs().mean().item():5.1f}")
                mem = run.get("memory")
                tail = "" if mem is None else (f" u{int(mem[b, t, 6].item()):3d} "
                                               f"{(mem[b, t, :2] - run['target'][b, t, :2]).norm().item():5.1f}m")
                row.append(" ".join(cams) + tail)
            print(" ; ".join(row))


if __name__ == "__main__":
    main(sys.argv[1:])

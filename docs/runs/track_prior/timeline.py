"""One world of two :mod:`trace` files (the same batch under two systems), step by step, as a picture.

    python docs/runs/track_prior/timeline.py RELEASE.pt CANDIDATE.pt WORLD OUT.png [TITLE] [NAME_A,NAME_B]

Top: each system's mean camera error per step, shaded where no camera is called seeing. Bottom: how far the
memory's estimate is from the person.
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402

NAMES = ("release 0.13", "track prior (0.14)")
COLOURS = ("tab:red", "tab:blue")


def main(release: str, candidate: str, world: str, out: str, title: str = "", names: str = ",".join(NAMES)) -> None:
    traces = [torch.load(p) for p in (release, candidate)]
    labels = tuple(names.split(","))
    b = int(world)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6.0), sharex=True, gridspec_kw={"height_ratios": [1, 1, 1]})
    for ax, t, name, colour in zip(axes[:2], traces, labels, COLOURS):
        error = t["error"][b].abs().mean(-1).mean(-1)
        blind = ~(t["label"][b].squeeze(-1) > 0.5).any(-1)
        steps = torch.arange(len(error))
        ax.fill_between(steps, 0, 90, where=blind.numpy(), color="0.85", step="mid", label="no camera called seeing")
        ax.plot(steps, error.numpy(), color=colour, lw=1.0, label="mean error")
        ax.set_ylim(0, 90)
        ax.set_ylabel("deg")
        ax.set_title(f"{name}: {float(error.mean()):.2f} deg", fontsize=10, loc="left")
        ax.legend(loc="upper right", fontsize=7, ncol=2)
    for t, name, colour in zip(traces, labels, COLOURS):
        off = (t["memory"][b, :, :2] - t["person"][b, :, :2]).norm(dim=-1)
        axes[2].plot(off.numpy(), color=colour, lw=1.0, label=name)
    axes[2].set_yscale("log")
    axes[2].set_ylabel("estimate off (m)")
    axes[2].legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("step")
    fig.suptitle(title or f"world {b}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=80)


if __name__ == "__main__":
    main(*sys.argv[1:])

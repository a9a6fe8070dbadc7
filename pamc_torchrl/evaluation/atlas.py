"""The failure atlas: per-world figures of a closed-loop run, the factors they depend on, and their plots.

:func:`world_records` turns one rendered rollout (``B`` worlds of one generator) into one record per
world: the paper's Mean Error and Success Rate, the gate's recall and specificity (the labels that
drove the cameras against ``gt_visible``), the gate's recall by how much of the body a camera sees
(:data:`~pamc_torchrl.world.factors.BODY_SHARE_BINS`), the vision side's error on partly hidden
views, how long at most one camera saw the person, and the world's factors
(:func:`~pamc_torchrl.world.factors.world_factors`). :func:`summarize` pools records per generator;
:func:`plot_factor_curves`, :func:`plot_factor_histograms` and :func:`plot_gap` draw the atlas;
:func:`write_records_csv` writes the table. ``recipes/find_failures.py`` runs it all.

Examples:
    >>> records = [{"generator": "office", "world": 0, "mean_error_deg": 2.0, "success_rate": 1.0,
    ...             "gate_hits": 90, "gate_seeing": 100, "gate_rejects": 95, "gate_hidden": 100,
    ...             "pose_env_mean_error_deg": 1.5}]
    >>> summarize(records)["office"]["gate_recall"]
    0.9
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.metrics import tracking_metrics, valid_step_mask
from pamc_torchrl.world.factors import (BODY_SHARE_BINS, FACTORS, body_share_bin, body_visible_share,
                                        world_factors)
from pamc_torchrl.world.scenarios import Layout

__all__ = ["FrameSampler", "world_records", "summarize", "percentile", "write_records_csv", "plot_factor_curves",
           "plot_factor_histograms", "plot_gap", "BIN_NAMES"]

BIN_NAMES: tuple[str, ...] = tuple(name for name, _, _ in BODY_SHARE_BINS)
"""Names of the visible-share bins, in order."""


class FrameSampler:
    """A rollout observer (:data:`~pamc_torchrl.evaluation.rollouts.StepObserver`) that keeps every camera's
    image at every ``every``-th step, for pictures of the worst worlds (the stored rollout leaves images out).

    Attributes:
        frames: step -> uint8 ``(B, N, H, W, 3)`` (the env's pixel layout).
    """

    def __init__(self, every: int, key=keys.PIXELS) -> None:
        if not isinstance(every, int) or every < 1:
            raise ValueError(f"every={every!r} must be an integer >= 1")
        self.every = every
        self.key = key
        self.frames: dict[int, torch.Tensor] = {}

    def __call__(self, t: int, tensordict: TensorDictBase) -> None:
        if t % self.every == 0:
            self.frames[t] = tensordict.get(self.key).detach().cpu().clone()


def _longest_run(flags: torch.Tensor) -> torch.Tensor:
    """``(B,)`` longest run of ``True`` along the last dim of ``(B, T)`` bool."""
    run = torch.zeros(flags.shape[0], dtype=torch.long)
    best = torch.zeros_like(run)
    for t in range(flags.shape[1]):
        run = torch.where(flags[:, t], run + 1, torch.zeros_like(run))
        best = torch.maximum(best, run)
    return best


@torch.no_grad()
def world_records(rollout: TensorDictBase, layout: Layout, *, generator: str, fov_h_deg: float, fov_v_deg: float,
                  seed: int | None = None) -> list[dict[str, Any]]:
    """One record per world of a ``(B, T)`` rollout of a gated system (ours, GT gate) on one generator's worlds.

    Args:
        rollout: with ``("agents", "switch_label")``, ``("agents", "gt_visible")``, ``("agents", "pose")``,
            ``"gt_target_position"`` and ``("agents", "controller")`` at the root and the metric keys in ``"next"``.
        layout: the rollout's worlds (batch ``(B,)``; episodes that never reset keep theirs).
        generator: the generator's (scenario's) name, stored in each record.
        fov_h_deg, fov_v_deg: the rig's half fields of view at zoom 1 (``WorldConfig.rig``).
        seed: the run's seed, stored in each record.

    Returns:
        per world: ``generator``, ``world``, ``seed``; ``mean_error_deg``, ``success_rate``; the gate's counts
        ``gate_hits`` / ``gate_seeing`` (seeing camera-steps called seeing / all) and ``gate_rejects`` /
        ``gate_hidden``; per bin of :data:`BIN_NAMES` the seeing camera-steps ``seeing_<bin>`` and those called
        seeing ``hits_<bin>``, the vision side's camera-steps ``vision_<bin>`` and error sum
        ``vision_error_sum_<bin>``; ``few_seeing_share`` and ``few_seeing_longest`` (steps with at most one
        camera seeing); and every factor of :data:`~pamc_torchrl.world.factors.FACTORS`.
    """
    B, T = rollout.batch_size
    valid = valid_step_mask(rollout.get(("next", "done")))  # (B, T)
    per_world = tracking_metrics(rollout)["per_world"]
    label = rollout.get(keys.SWITCH_LABEL).squeeze(-1) > 0.5  # (B, T, N)
    truth = rollout.get(keys.GT_VISIBLE).squeeze(-1)
    counted = valid[..., None].expand_as(truth)
    pose, target = rollout.get(keys.POSE), rollout.get(keys.GT_TARGET_POSITION)
    share = torch.stack([body_visible_share(layout, pose[:, t], target[:, t], fov_h_deg=fov_h_deg,
                                            fov_v_deg=fov_v_deg) for t in range(T)], 1)  # (B, T, N)
    bins = body_share_bin(share)
    vision = rollout.get(keys.CONTROLLER) == 1
    error = rollout.get(("next", *keys.GT_ERROR)).abs().mean(-1)
    few = ((truth & counted).sum(-1) <= 1) & valid
    factors = world_factors(layout)

    def count(mask: torch.Tensor) -> list[int]:
        return (mask & counted).sum((1, 2)).tolist()

    columns: dict[str, list] = {
        "gate_hits": count(label & truth), "gate_seeing": count(truth),
        "gate_rejects": count(~label & ~truth), "gate_hidden": count(~truth),
        "few_seeing_share": (few.sum(-1) / valid.sum(-1).clamp_min(1)).tolist(),
        "few_seeing_longest": _longest_run(few).tolist(),
    }
    for i, name in enumerate(BIN_NAMES):
        in_bin = bins == i
        columns[f"seeing_{name}"] = count(truth & in_bin)
        columns[f"hits_{name}"] = count(truth & in_bin & label)
        columns[f"vision_{name}"] = count(vision & in_bin)
        columns[f"vision_error_sum_{name}"] = ((error * (vision & in_bin & counted)).sum((1, 2))).tolist()
    records = []
    for b in range(B):
        record: dict[str, Any] = {"generator": generator, "world": b, "seed": seed,
                                  "mean_error_deg": per_world["mean_error_deg"][b],
                                  "success_rate": per_world["success_rate"][b]}
        record.update({k: v[b] for k, v in columns.items()})
        record.update({k: float(v[b]) for k, v in factors.items()})
        records.append(record)
    return records


def _ratio(num: float, den: float) -> float:
    return float(num / den) if den > 0 else float("nan")


def percentile(values: Sequence[float], q: float) -> float:
    """The ``q``-th percentile (``0..100``, linear interpolation) of ``values``; NaN when empty."""
    return float(np.percentile(np.asarray(values, dtype=float), q)) if len(values) else float("nan")


def summarize(records: Sequence[Mapping[str, Any]], by: str = "generator") -> dict[str, dict[str, Any]]:
    """Figures per value of ``by`` (and ``"all"`` when there are several): world means of Mean Error and Success,
    its 90th-percentile world, the gate's pooled recall and specificity (also per visible-share bin), the vision
    side's error per bin and, where the records have them, the pose env's and the GT gate's Mean Error.
    """
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for r in records:
        groups.setdefault(str(r[by]), []).append(r)
    if len(groups) > 1:
        groups["all"] = list(records)
    out: dict[str, dict[str, Any]] = {}
    for name, rows in groups.items():
        total = lambda k: float(sum(r.get(k, 0) or 0 for r in rows))  # noqa: E731
        errors = [r["mean_error_deg"] for r in rows]
        s: dict[str, Any] = {
            "worlds": len(rows),
            "mean_error_deg": float(np.mean(errors)),
            "success_rate": float(np.mean([r["success_rate"] for r in rows])),
            "p90_world_error_deg": percentile(errors, 90),
            "worst_world_error_deg": float(max(errors)),
            "gate_recall": _ratio(total("gate_hits"), total("gate_seeing")),
            "gate_specificity": _ratio(total("gate_rejects"), total("gate_hidden")),
        }
        for bin_name in BIN_NAMES:
            if f"seeing_{bin_name}" in rows[0]:
                s[f"gate_recall_{bin_name}"] = _ratio(total(f"hits_{bin_name}"), total(f"seeing_{bin_name}"))
                s[f"seeing_share_{bin_name}"] = _ratio(total(f"seeing_{bin_name}"), total("gate_seeing"))
                s[f"vision_error_deg_{bin_name}"] = _ratio(total(f"vision_error_sum_{bin_name}"),
                                                           total(f"vision_{bin_name}"))
        for other in ("pose_env", "gt_gate", "sv"):
            key = f"{other}_mean_error_deg"
            if all(key in r for r in rows):
                s[key] = float(np.mean([r[key] for r in rows]))
                s[f"{other}_success_rate"] = float(np.mean([r.get(f"{other}_success_rate", float("nan"))
                                                            for r in rows]))
        if "pose_env_mean_error_deg" in s:
            s["rendered_over_pose_env"] = _ratio(s["mean_error_deg"], s["pose_env_mean_error_deg"])
        out[name] = s
    return out


def write_records_csv(records: Sequence[Mapping[str, Any]], path: str | os.PathLike) -> Path:
    """One row per world, every field of every record (missing ones empty)."""
    path = Path(path)
    names: list[str] = []
    for r in records:
        names.extend(k for k in r if k not in names)
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names)
        writer.writeheader()
        for r in records:
            writer.writerow({k: r.get(k, "") for k in names})
    os.replace(tmp, path)
    return path


def _quantile_bins(x: np.ndarray, count: int) -> list[np.ndarray]:
    """Masks of up to ``count`` bins of ``x`` with about equal numbers of worlds (ties kept together)."""
    edges = np.unique(np.quantile(x, np.linspace(0, 1, count + 1)))
    if len(edges) < 2:
        return [np.ones_like(x, dtype=bool)]
    index = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
    return [index == i for i in range(len(edges) - 1) if (index == i).any()]


def _grid(count: int, cols: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = math.ceil(count / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.9 * rows), squeeze=False)
    for ax in axes.flat[count:]:
        ax.axis("off")
    return plt, fig, axes.flat


def _save(plt, fig, path: str | os.PathLike) -> Path:
    path = Path(path)
    fig.tight_layout()
    tmp = path.with_name(path.stem + ".tmp" + path.suffix)
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    os.replace(tmp, path)
    return path


def plot_factor_curves(records: Sequence[Mapping[str, Any]], path: str | os.PathLike, *,
                       factors: Sequence[str] = tuple(FACTORS), bins: int = 6, title: str = "") -> Path:
    """Mean Error (left axis) and Success Rate, gate recall and specificity (right axis) against each factor,
    worlds pooled in quantile bins; one panel per factor."""
    plt, fig, axes = _grid(len(factors), 3)
    for ax, factor in zip(axes, factors):
        x = np.array([r[factor] for r in records], dtype=float)
        centres, err, succ, rec, spec, n = [], [], [], [], [], []
        for mask in _quantile_bins(x, bins):
            rows = [r for r, m in zip(records, mask) if m]
            s = summarize([dict(r, generator="_") for r in rows])["_"]
            centres.append(float(np.median(x[mask])))
            err.append(s["mean_error_deg"])
            succ.append(s["success_rate"])
            rec.append(s["gate_recall"])
            spec.append(s["gate_specificity"])
            n.append(len(rows))
        ax.plot(centres, err, "o-", color="tab:red", label="Mean Error (deg)")
        ax.set_ylabel("Mean Error (deg)", color="tab:red")
        ax.set_ylim(bottom=0)
        right = ax.twinx()
        right.plot(centres, succ, "s--", color="tab:blue", label="Success")
        right.plot(centres, rec, "^:", color="tab:green", label="gate recall")
        right.plot(centres, spec, "v:", color="tab:purple", label="gate specificity")
        right.set_ylim(0, 1.02)
        ax.set_title(f"{factor} ({sum(n)} worlds)", fontsize=9)
        ax.tick_params(labelsize=8)
        right.tick_params(labelsize=8)
    handles = [*axes[0].get_legend_handles_labels()[0]] if len(factors) else []
    fig.legend(handles + [plt.Line2D([], [], color=c, linestyle=s, marker=m) for c, s, m in
                          (("tab:blue", "--", "s"), ("tab:green", ":", "^"), ("tab:purple", ":", "v"))],
               ["Mean Error (deg)", "Success", "gate recall", "gate specificity"], loc="upper center", ncol=4,
               fontsize=9, bbox_to_anchor=(0.5, 1.0))
    if title:
        fig.suptitle(title, y=1.02, fontsize=10)
    return _save(plt, fig, path)


def plot_factor_histograms(records: Sequence[Mapping[str, Any]], path: str | os.PathLike, *,
                           factors: Sequence[str] = tuple(FACTORS), by: str = "generator") -> Path:
    """Each factor's histogram over the worlds, stacked by ``by`` (which generators cover which range)."""
    plt, fig, axes = _grid(len(factors), 3)
    names = sorted({str(r[by]) for r in records})
    for ax, factor in zip(axes, factors):
        values = [np.array([r[factor] for r in records if str(r[by]) == n], dtype=float) for n in names]
        ax.hist(values, bins=16, stacked=True, label=names)
        ax.set_title(factor, fontsize=9)
        ax.tick_params(labelsize=8)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="upper center", ncol=min(len(names), 6), fontsize=8,
               bbox_to_anchor=(0.5, 1.0))
    return _save(plt, fig, path)


def plot_gap(records: Sequence[Mapping[str, Any]], path: str | os.PathLike, *, by: str = "generator") -> Path:
    """Each world's rendered Mean Error against the pose env's (same world, ground-truth occlusion labels),
    with the lines y = x and y = 2x: the worlds far above them are where perception, not geometry, fails."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    rows = [r for r in records if "pose_env_mean_error_deg" in r]
    for name in sorted({str(r[by]) for r in rows}):
        pts = [(r["pose_env_mean_error_deg"], r["mean_error_deg"]) for r in rows if str(r[by]) == name]
        ax.scatter(*zip(*pts), s=14, label=name, alpha=0.8)
    top = max([1.0] + [max(r["pose_env_mean_error_deg"], r["mean_error_deg"]) for r in rows])
    ax.plot([0, top], [0, top], "k-", linewidth=0.8, label="y = x")
    ax.plot([0, top / 2], [0, top], "k--", linewidth=0.8, label="y = 2x")
    ax.set_xlabel("pose env, occlusion labels + memory: Mean Error (deg)")
    ax.set_ylabel("rendered system: Mean Error (deg)")
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.legend(fontsize=8)
    return _save(plt, fig, path)

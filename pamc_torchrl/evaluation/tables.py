"""The paper's Table 1 from ``metrics.json`` files: Markdown, CSV and a bar chart.

Layout (as Table 1 of the paper, the Mean Error and Success Rate halves one under the other):
for each metric a table with one column per method and the rows

* ``<Map>  Cam_1 .. Cam_N``: per-camera figures on each map,
* ``<Map>  Mean``: the mean over that map's cameras,
* ``Average``: the mean of the maps' means.

Mean Error is in degrees (lower is better), Success Rate in percent (higher is better); the
best available method of each row is bold (reference rows such as the oracle excepted). Methods without results are listed under the
tables as "not available: <why>", never dropped silently.

Each method's input is a :class:`TableRow`: a name, a label, and per map the ``metrics.json``
dict written by ``recipes/evaluate.py`` (``mean_error_deg``, ``success_rate`` and
``per_camera``: ``{"mean_error_deg": [...], "success_rate": [...]}``).

With ``validation_rows`` the document has a second part, the validation worlds (where choices
are made), in the compact layout (one line per map); then the full system's switcher against the
ground-truth visibility on every map and the release bars of
:mod:`pamc_torchrl.evaluation.protocol` per map, so that test and validation figures are never mixed.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pamc_torchrl.evaluation.protocol import ACCEPTANCE, acceptance_checks

__all__ = ["TableRow", "MAP_LABELS", "table_values", "results_markdown", "write_results_csv", "plot_results",
           "write_results", "RESULTS_MD_ONLY"]

MAP_LABELS: dict[str, str] = {"garden": "Garden", "urban_city": "Urban City", "parking_deck": "Parking Deck",
                              "atrium": "Atrium", "random_room": "Random Room", "hall": "Hall", "square": "Square",
                              "street": "Street", "courtyard": "Courtyard",
                              "corridor": "Corridor", "market": "Market"}
"""Display names of the maps."""

AVERAGE_LABEL = "Average"
MEAN_LABEL = "Mean"
PERCENT = 100.0
CSV_FIELDS = ("split", "method", "label", "map", "camera", "mean_error_deg", "success_rate")
TEST_HEADING = "Test maps (held out: evaluated once per release, never used for a choice)"
VALIDATION_HEADING = "Validation worlds (every choice is made on these)"
SWITCHER_HEADING = "The switcher against the ground-truth visibility (Ours)"
BARS_HEADING = "Release bars per map (pamc_torchrl/evaluation/protocol.py)"
HIDDEN_HEADING = ("The hidden camera-steps of Ours, split (slivers: some of the person's pixels in view, "
                  "no more than the label's 0.1 % of the image)")
RESULTS_MD_ONLY = (HIDDEN_HEADING,)
"""Titles of the tables that stay in ``results.md`` (the README's summary leaves them out)."""
FULL_SYSTEM, SINGLE_VIEW, GT_GATE = "ours", "sv", "gt_gate"
"""Row names the switcher and release-bar tables read."""
FIGURE_SIZE_IN = (11.0, 7.0)
FIGURE_DPI = 120
BAR_GROUP_WIDTH = 0.8
"""Fraction of a method's slot on the x axis filled by its bars (one bar per map + the average)."""


@dataclass
class TableRow:
    """One method (a column of the paper's Table 1).

    Attributes:
        name: the ``policy=`` name (``tld``, ``oracle``, ...).
        label: the column heading (``TLD``, ``Oracle``, ...).
        metrics: per map name, the ``metrics.json`` dict of that evaluation.
        unavailable: why there are no results (missing checkpoint, ...); ``None`` when available.
        note: a short description for the legend under the tables.
        reference: a ground-truth reference (the oracle upper bound): shown, never bold.
    """

    name: str
    label: str
    metrics: dict[str, dict[str, Any]] = field(default_factory=dict)
    unavailable: str | None = None
    note: str = ""
    reference: bool = False

    @property
    def available(self) -> bool:
        """Whether the row has results for at least one map."""
        return self.unavailable is None and bool(self.metrics)


def table_values(row: TableRow, maps: Sequence[str]) -> dict[tuple[str, str], tuple[float, float]]:
    """``{(map, camera label): (mean error deg, success rate %)}`` of one row, with means and the average.

    Camera labels are ``Cam_1 .. Cam_N`` and ``Mean``; the average has key ``("Average", "")``
    and is the mean over ``maps`` of each map's mean. Maps without metrics are left out (and so
    is the average, unless every map is there).

    Examples:
        >>> m = {"mean_error_deg": 2.0, "success_rate": 0.5,
        ...      "per_camera": {"mean_error_deg": [1.0, 3.0], "success_rate": [0.25, 0.75]}}
        >>> v = table_values(TableRow("x", "X", {"garden": m}), ["garden"])
        >>> v[("garden", "Cam_2")], v[("garden", "Mean")], v[("Average", "")]
        ((3.0, 75.0), (2.0, 50.0), (2.0, 50.0))
    """
    out: dict[tuple[str, str], tuple[float, float]] = {}
    means = []
    for name in maps:
        m = row.metrics.get(name)
        if m is None:
            continue
        per_cam = m["per_camera"]
        for i, (err, sr) in enumerate(zip(per_cam["mean_error_deg"], per_cam["success_rate"])):
            out[(name, f"Cam_{i + 1}")] = (float(err), PERCENT * float(sr))
        out[(name, MEAN_LABEL)] = (float(m["mean_error_deg"]), PERCENT * float(m["success_rate"]))
        means.append(out[(name, MEAN_LABEL)])
    if means and len(means) == len(maps):
        out[(AVERAGE_LABEL, "")] = (sum(e for e, _ in means) / len(means), sum(s for _, s in means) / len(means))
    return out


def _row_keys(rows: Sequence[TableRow], maps: Sequence[str]) -> list[tuple[str, str]]:
    cameras = max((len(r.metrics[m]["per_camera"]["mean_error_deg"]) for r in rows for m in maps
                   if r.available and m in r.metrics), default=0)
    row_keys = []
    for name in maps:
        row_keys += [(name, f"Cam_{i + 1}") for i in range(cameras)] + [(name, MEAN_LABEL)]
    return row_keys + [(AVERAGE_LABEL, "")]


def _metric_table(title: str, rows: Sequence[TableRow], maps: Sequence[str], metric: int, lower_is_better: bool,
                  decimals: int, per_camera: bool = True) -> list[str]:
    available = [r for r in rows if r.available]
    values = [table_values(r, maps) for r in available]
    if per_camera:
        lines = [f"**{title}**", "", "| Env | Cam id | " + " | ".join(r.label for r in available) + " |",
                 "|---|---|" + "---:|" * len(available)]
        keys = _row_keys(rows, maps)
    else:
        lines = [f"**{title}**", "", "| Map | " + " | ".join(r.label for r in available) + " |",
                 "|---|" + "---:|" * len(available)]
        keys = [(m, MEAN_LABEL) for m in maps] + [(AVERAGE_LABEL, "")]
    for map_name, camera in keys:
        cells = [v.get((map_name, camera)) for v in values]
        numbers = [c[metric] for c, r in zip(cells, available) if c is not None and not r.reference]
        best = (min(numbers) if lower_is_better else max(numbers)) if numbers else None
        texts = []
        for c, r in zip(cells, available):
            if c is None:
                texts.append("–")
                continue
            text = f"{c[metric]:.{decimals}f}"
            texts.append(f"**{text}**" if best is not None and not r.reference and round(c[metric], decimals) == round(best, decimals)
                         else text)
        env = MAP_LABELS.get(map_name, map_name)
        if per_camera:
            lines.append(f"| {env if camera in ('Cam_1', '') else ''} | {camera} | " + " | ".join(texts) + " |")
        else:
            lines.append(f"| {env} | " + " | ".join(texts) + " |")
    return lines


def _by_name(rows: Sequence[TableRow]) -> dict[str, TableRow]:
    return {r.name: r for r in rows if r.available}


def _ours_switcher(parts: Sequence[tuple[str, Sequence[TableRow], Sequence[str]]], needs: str | None = None
                   ) -> Iterator[tuple[str, str, dict[str, Any]]]:
    """``(split, map, Ours' switcher figures)`` of every map that has some (and ``needs`` among them); the
    figures of the labels that drove the cameras (``gate_*``, after the gates) are merged in."""
    for split, rows, maps in parts:
        ours = _by_name(rows).get(FULL_SYSTEM)
        for m in maps:
            metrics = (ours.metrics.get(m) or {}) if ours else {}
            sw = metrics.get("switcher") or {}
            if sw and (needs is None or needs in sw):
                yield split, m, {**sw, **(metrics.get("gate") or {})}


def _figure_row(split: str, map_name: str, sw: dict[str, Any], names: Sequence[str]) -> str:
    cells = [f"{sw[k]:.3f}" if isinstance(sw.get(k), (int, float)) and sw[k] == sw[k] else "–" for k in names]
    return f"| {MAP_LABELS.get(map_name, map_name)} | {split} | " + " | ".join(cells) + " |"


def _switcher_table(parts: Sequence[tuple[str, Sequence[TableRow], Sequence[str]]]) -> list[str]:
    lines = [f"**{SWITCHER_HEADING}**", "", "| Map | Split | Accuracy | Recall (visible) | Specificity (hidden) "
             "| Specificity after the gate | Visible share |", "|---|---|---:|---:|---:|---:|---:|"]
    names = ("switcher_accuracy", "switcher_recall", "switcher_specificity", "gate_specificity", "visible_fraction")
    lines += [_figure_row(split, m, sw, names) for split, m, sw in _ours_switcher(parts)]
    return lines if len(lines) > 4 else []


def _hidden_table(parts: Sequence[tuple[str, Sequence[TableRow], Sequence[str]]]) -> list[str]:
    """Ours' specificity on the fully hidden camera-steps and how it labels the slivers (maps whose
    ``metrics.json`` predates these figures are left out)."""
    lines = [f"**{HIDDEN_HEADING}**", "",
             "| Map | Split | Specificity (all hidden) | Specificity (fully hidden) | Slivers called seeing "
             "| Sliver share of hidden | After the gates: specificity (all hidden) | (fully hidden) |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    names = ("switcher_specificity", "switcher_specificity_fully_hidden", "switcher_sliver_seeing", "sliver_share",
             "gate_specificity", "gate_specificity_fully_hidden")
    lines += [_figure_row(split, m, sw, names) for split, m, sw in _ours_switcher(parts, "switcher_sliver_seeing")]
    return lines if len(lines) > 4 else []


def _bars_table(parts: Sequence[tuple[str, Sequence[TableRow], Sequence[str]]]) -> list[str]:
    bars = ACCEPTANCE
    heads = (("mean_error", f"Mean Error <= {bars['max_mean_error_deg']:g}"),
             ("success_rate", f"Success >= {100 * bars['min_success_rate']:g} %"),
             ("vs_gt_gate", f"<= {bars['max_error_vs_gt_gate']:g}x GT gate"), ("vs_sv", "not worse than SV"),
             ("specificity", f"specificity >= {bars['min_switcher_specificity']:.2f}"))
    lines = [f"**{BARS_HEADING}**", "", "| Map | Split | " + " | ".join(h for _, h in heads) + " | all |",
             "|---|---|" + ":---:|" * (len(heads) + 1)]
    mark = {True: "yes", False: "**no**", None: "–"}
    for split, rows, maps in parts:
        named = _by_name(rows)
        if FULL_SYSTEM not in named:
            continue
        for m in maps:
            ours = named[FULL_SYSTEM].metrics.get(m)
            if ours is None:
                continue
            others = {n: named[n].metrics.get(m) if n in named else None for n in (SINGLE_VIEW, GT_GATE)}
            checks = acceptance_checks(ours, sv=others[SINGLE_VIEW], gt_gate=others[GT_GATE])
            known = [v for v in checks.values() if v is not None]
            verdict = None if len(known) < len(checks) and all(known) else all(known)
            lines.append(f"| {MAP_LABELS.get(m, m)} | {split} | " + " | ".join(mark[checks[k]] for k, _ in heads)
                         + f" | {mark[verdict]} |")
    return lines if len(lines) > 4 else []


def results_markdown(rows: Sequence[TableRow], maps: Sequence[str] = ("garden", "urban_city"),
                     title: str = "Results", preamble: str = "", *, validation_rows: Sequence[TableRow] = (),
                     validation_maps: Sequence[str] = ()) -> str:
    """The Markdown document: Mean Error table, Success Rate table, the legend and unavailable rows.

    Args:
        rows: the methods, in column order.
        maps: map names, in row order.
        title: the document's heading.
        preamble: Markdown placed under the heading (settings, how it was made).
        validation_rows: the methods evaluated on the validation worlds; with them, the document
            has a test part and a validation part, the switcher table and the release bars.
        validation_maps: the validation scenarios, in row order.

    Examples:
        >>> m = {"mean_error_deg": 2.0, "success_rate": 0.5,
        ...      "per_camera": {"mean_error_deg": [1.0, 3.0], "success_rate": [0.25, 0.75]}}
        >>> md = results_markdown([TableRow("x", "X", {"garden": m}), TableRow("y", "Y", unavailable="no weights")],
        ...                       maps=["garden"])
        >>> "| Garden | Cam_1 | **1.00** |" in md, "**Y** (`y`): not available: no weights" in md
        (True, True)
    """
    lines = [f"# {title}", ""]
    if preamble:
        lines += [preamble.strip(), ""]
    split = bool(validation_rows and validation_maps)
    if split:
        lines += [f"## {TEST_HEADING}", ""]
    lines += _metric_table("Mean Error (degrees, lower is better)", rows, maps, 0, True, 2) + [""]
    lines += _metric_table("Success Rate (%, higher is better)", rows, maps, 1, False, 2) + [""]
    if split:
        lines += [f"## {VALIDATION_HEADING}", ""]
        lines += _metric_table("Mean Error (degrees, lower is better)", validation_rows, validation_maps, 0, True, 2,
                               per_camera=False) + [""]
        lines += _metric_table("Success Rate (%, higher is better)", validation_rows, validation_maps, 1, False, 2,
                               per_camera=False) + [""]
        parts = (("test", rows, maps), ("validation", validation_rows, validation_maps))
        lines += ["## Per map", ""]
        for table in (_switcher_table(parts), _hidden_table(parts), _bars_table(parts)):
            lines += table + ([""] if table else [])
    notes = [r for r in rows if r.available and r.note]
    if notes:
        lines += ["Methods:", ""] + [f"- **{r.label}** (`{r.name}`): {r.note}" for r in notes] + [""]
    missing = [r for r in rows if not r.available]
    if missing:
        lines += ["Rows without results:", ""]
        lines += [f"- **{r.label}** (`{r.name}`): not available: {r.unavailable or 'no metrics'}" for r in missing]
        lines.append("")
    return "\n".join(lines)


def write_results_csv(rows: Sequence[TableRow], path: str | os.PathLike,
                      maps: Sequence[str] = ("garden", "urban_city"), *, validation_rows: Sequence[TableRow] = (),
                      validation_maps: Sequence[str] = ()) -> Path:
    """Long-format CSV (:data:`CSV_FIELDS`, success rate as a fraction): one line per split, method, map and camera.

    ``split`` is ``test`` (``rows`` on ``maps``) or ``validation``. The per-map mean has camera
    ``mean``; the average over maps has map ``average``. Unavailable methods get one line with
    empty figures.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(CSV_FIELDS)
        for split, split_rows, split_maps in (("test", rows, maps), ("validation", validation_rows, validation_maps)):
            for row in split_rows if split_maps else ():
                if not row.available:
                    writer.writerow([split, row.name, row.label, "", "", "", ""])
                    continue
                for (map_name, camera), (err, sr) in table_values(row, split_maps).items():
                    writer.writerow([split, row.name, row.label, "average" if map_name == AVERAGE_LABEL else map_name,
                                     camera.lower() if camera else "mean", f"{err:.4f}", f"{sr / PERCENT:.4f}"])
    return path


def plot_results(rows: Sequence[TableRow], path: str | os.PathLike,
                 maps: Sequence[str] = ("garden", "urban_city")) -> Path:
    """Grouped bar chart: Mean Error (top) and Success Rate (bottom) per method, one bar per map and the average."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    available = [r for r in rows if r.available]
    groups = [(m, MEAN_LABEL, MAP_LABELS.get(m, m)) for m in maps] + [(AVERAGE_LABEL, "", AVERAGE_LABEL)]
    values = [table_values(r, maps) for r in available]
    fig, axes = plt.subplots(2, 1, figsize=FIGURE_SIZE_IN, sharex=True)
    width = BAR_GROUP_WIDTH / len(groups)
    for ax, metric, ylabel in ((axes[0], 0, "Mean Error (deg)"), (axes[1], 1, "Success Rate (%)")):
        for g, (map_name, camera, label) in enumerate(groups):
            xs = [i - BAR_GROUP_WIDTH / 2 + (g + 0.5) * width for i in range(len(available))]
            ys = [v.get((map_name, camera), (float("nan"),) * 2)[metric] for v in values]
            ax.bar(xs, ys, width=width, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(ncols=len(groups))
    axes[1].set_xticks(range(len(available)), [r.label for r in available], rotation=30, ha="right")
    axes[0].set_title(f"Mean Error and Success Rate per method ({', '.join(MAP_LABELS.get(m, m) for m in maps)}, average)")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)
    return path


def write_results(rows: Sequence[TableRow], out_stem: str | os.PathLike, maps: Sequence[str] = ("garden", "urban_city"),
                  title: str = "Results", preamble: str = "", *, validation_rows: Sequence[TableRow] = (),
                  validation_maps: Sequence[str] = ()) -> dict[str, Path]:
    """Writes ``<out_stem>.md``, ``<out_stem>.csv`` and ``<out_stem>.png`` (the test maps); returns their paths.

    Examples:
        >>> write_results(rows, "docs/results")  # doctest: +SKIP
        {'md': PosixPath('docs/results.md'), 'csv': ..., 'png': ...}
    """
    stem = Path(out_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    md = stem.with_suffix(".md")
    validation = {"validation_rows": validation_rows, "validation_maps": validation_maps}
    md.write_text(results_markdown(rows, maps, title=title, preamble=preamble, **validation))
    return {"md": md, "csv": write_results_csv(rows, stem.with_suffix(".csv"), maps, **validation),
            "png": plot_results(rows, stem.with_suffix(".png"), maps)}


def rows_from_metrics(specs: Sequence[Mapping[str, Any]]) -> list[TableRow]:
    """:class:`TableRow` objects from plain dicts (``name``, ``label``, ``metrics``, ``unavailable``, ``note``)."""
    return [TableRow(name=s["name"], label=s.get("label", s["name"]), metrics=dict(s.get("metrics") or {}),
                     unavailable=s.get("unavailable"), note=s.get("note", ""),
                     reference=bool(s.get("reference", False))) for s in specs]


__all__.append("rows_from_metrics")

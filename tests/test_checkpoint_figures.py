"""Every validation and test figure in a shipped weight's yaml (``checkpoints/*.yaml``, its ``release`` block) is
the figure of the run that measured it, to the digits the yaml prints.

A block of figures names its runs in ``record`` (the release's own figures) and ``previous_release_record`` (the
``previous_release_*`` figures): a metrics file per map, ``{map}`` standing for the map's name (a nested block
reads its parent's). A table of figures
maps each map to a number and may add ``mean``: the mean of the maps' unrounded figures. The phase-2 yamls'
validation figures were recorded together in one file, ``docs/runs/families/validation30.json``, whose systems
are named below."""

from __future__ import annotations

import json
from functools import cache
from numbers import Real
from pathlib import Path

import pytest
import yaml

from pamc_torchrl.training.checkpoint import file_sha256

REPO = Path(__file__).resolve().parents[1]
YAMLS = sorted(p for p in (REPO / "checkpoints").glob("*.yaml") if p.name != "system.yaml")
"""The weights' yamls (system.yaml names the parts of the shipped system: tests/training/test_system.py)."""
VALIDATION30 = "docs/runs/families/validation30.json"
VALIDATION30_SYSTEMS = {"ours": "C", "previous_release": "A", "with_pose_memory/ours": "C_memory"}
"""validation30.json's systems: C the shipped vision + pose controllers without the pose memory, A the release
before them, C_memory the shipped system with LastSeenMemory (its ``name`` says so)."""
GATE_FIGURES = ("gate_specificity", "gate_recall")


@cache
def _json(path: str) -> dict:
    return json.loads((REPO / path).read_text())


def _tables(node: dict, path: tuple[str, ...] = ()):
    """(path, table) for each dict under ``node`` whose values are all numbers: a table of figures."""
    for key, value in node.items():
        if isinstance(value, dict):
            if value and all(isinstance(v, Real) and not isinstance(v, bool) for v in value.values()):
                yield path + (key,), value
            else:
                yield from _tables(value, path + (key,))


def _block(release: dict, path: tuple[str, ...]) -> dict:
    """The nearest block on ``path`` (a table's parents, innermost first) that names a record."""
    nodes = [release]
    for key in path[:-1]:
        nodes.append(nodes[-1][key])
    for node in reversed(nodes):
        if "record" in node:
            return node
    raise AssertionError(f"release.{'.'.join(path)}: no record names its runs")


def _figure(record: str, map_name: str, metric: str, system: str | None) -> float:
    if record == VALIDATION30:
        return _json(record)["systems"][system]["results"][f"ours/{map_name}"][metric]
    assert "{map}" in record, record
    metrics = _json(record.format(map=map_name))
    return metrics["gate"][metric] if metric in GATE_FIGURES else metrics[metric]


def _cases():
    for path in YAMLS:
        release = yaml.safe_load(path.read_text()).get("release", {})
        for table_path, table in _tables(release):
            yield pytest.param(path.name, table_path, table, release, id=f"{path.stem}:{'.'.join(table_path)}")


CASES = list(_cases())


def test_the_shipped_yamls_hold_figures():
    assert {c.values[0] for c in CASES} == {p.name for p in YAMLS}


@pytest.mark.parametrize("name, table_path, table, release", CASES)
def test_each_figure_is_its_runs(name, table_path, table, release):
    block = _block(release, table_path)
    key = table_path[-1]
    previous = key.startswith("previous_release_")
    record = block["record"]
    if previous and record != VALIDATION30:  # validation30.json holds the previous release too, as a system
        record = block["previous_release_record"]
    metric = key.removeprefix("previous_release_").removeprefix("ours_")
    assert metric in ("mean_error_deg", "success_rate", *GATE_FIGURES), f"{key}: which figure of the run?"
    system = None
    if record == VALIDATION30:
        inner = "/".join(p for p in table_path[1:-1])
        who = "previous_release" if previous else "ours"
        system = VALIDATION30_SYSTEMS[f"{inner}/{who}" if inner else who]
    digits = 2 if metric.endswith("_deg") else 3
    tolerance = 0.5 * 10 ** -digits + 1e-9  # the file's figure, rounded to the digits the yaml prints
    measured = {m: _figure(record, m, metric, system) for m in table if m != "mean"}
    wrong = {m: (table[m], round(v, digits + 2)) for m, v in measured.items() if abs(table[m] - v) > tolerance}
    assert not wrong, f"{name} release.{'.'.join(table_path)} against {record}: (yaml, file) {wrong}"
    if "mean" in table:
        mean = sum(measured.values()) / len(measured)
        assert abs(table["mean"] - mean) <= tolerance, f"{name} release.{'.'.join(table_path)}.mean: {mean:.4f}"


def test_the_previous_release_test_runs_read_the_shipped_switchers_first_member():
    # the previous release's test-map runs (copied back from git when make table overwrote them) ran the file that
    # is now the shipped switcher's member 0
    release = yaml.safe_load((REPO / "checkpoints/switcher.yaml").read_text())["release"]
    record = release["test_maps"]["previous_release_record"]
    member = file_sha256(REPO / "checkpoints/members/mask_switcher.pt")
    for map_name in release["test_maps"]["previous_release_mean_error_deg"]:
        if map_name != "mean":
            inputs = _json(str(Path(record.format(map=map_name)).with_name("inputs.json")))
            assert inputs["checkpoints/switcher.pt"] == member, map_name

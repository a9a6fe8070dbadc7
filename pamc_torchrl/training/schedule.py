"""A training curriculum as data: stages of one recipe, run in order by one command, resumable.

A schedule is a list of stages; each names itself and the settings it changes on top of the
recipe's base config (``recipes/conf/train_vision/schedule/*.yaml``). :func:`run_schedule` runs
them one after the other in one output folder::

    <output_dir>/
        stages/00_<name>/   checkpoint.pt, metrics.csv, final.pt (+ .yaml), summary.json, train_curve.png
        stages/01_<name>/   ... warm-started from stage 00's final.pt
        metrics.csv         every stage's rows, frames and wall time counted from the start of stage 00
        train_curve.png     the combined curve
        <export file>       the last stage's final weights
        manifest.yaml       the command, commit, seed, budget and every stage's settings and summary

A stage whose ``final.pt`` and ``summary.json`` exist is done and skipped; a stage with a
``checkpoint.pt`` but no ``final.pt`` was interrupted and resumes from it. So the same command,
run again after a crash or a Ctrl-C, continues where the run stopped.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pamc_torchrl.validation import InvalidValueError

__all__ = ["Stage", "parse_stages", "stage_settings", "run_schedule", "combine_stage_logs", "git_commit", "provenance"]

_STAGE_KEYS = ("name", "settings", "note")


@dataclass
class Stage:
    """One stage of a schedule.

    Attributes:
        name: folder-friendly name (``[A-Za-z0-9_-]``).
        settings: nested settings that replace the base config's for this stage only.
        note: what the stage is for (copied to the manifest).
    """

    name: str
    settings: dict[str, Any] = field(default_factory=dict)
    note: str = ""

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "_-" for c in self.name):
            raise InvalidValueError(f"schedule stage name={self.name!r} is not allowed: use letters, digits, _ and -")
        if not isinstance(self.settings, Mapping):
            raise InvalidValueError(f"schedule stage {self.name!r}: settings must be a mapping, "
                                    f"got {type(self.settings).__name__}")


def parse_stages(stages: Sequence[Mapping[str, Any]]) -> list[Stage]:
    """:class:`Stage` objects from the schedule's ``stages`` list, names unique."""
    parsed = []
    for index, spec in enumerate(stages):
        if not isinstance(spec, Mapping):
            raise InvalidValueError(f"schedule.stages[{index}] must be a mapping with {_STAGE_KEYS}, got {spec!r}")
        unknown = sorted(set(spec) - set(_STAGE_KEYS))
        if unknown:
            raise InvalidValueError(f"schedule.stages[{index}] has unknown keys {unknown}; allowed: {_STAGE_KEYS}")
        if "name" not in spec:
            raise InvalidValueError(f"schedule.stages[{index}] has no name")
        parsed.append(Stage(name=str(spec["name"]), settings=dict(spec.get("settings") or {}),
                            note=str(spec.get("note", ""))))
    names = [s.name for s in parsed]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise InvalidValueError(f"schedule stage names must be unique; repeated: {duplicates}")
    return parsed


def _merge(base: dict[str, Any], update: Mapping[str, Any], path: str = "") -> dict[str, Any]:
    out = dict(base)
    for key, value in update.items():
        where = f"{path}{key}"
        if key not in base:
            raise InvalidValueError(f"schedule stage setting {where} is not a setting of this recipe")
        if isinstance(value, Mapping) and isinstance(base[key], Mapping):
            out[key] = _merge(dict(base[key]), value, where + ".")
        else:
            out[key] = value
    return out


def stage_settings(base: Mapping[str, Any], stage: Stage, *, stage_dir: Path, seed_offset: int,
                   init_checkpoint: str | None) -> dict[str, Any]:
    """The full settings of one stage: the base, the stage's changes, and its place in the run.

    The stage writes to ``stage_dir``, exports ``stage_dir/final.pt``, starts from
    ``init_checkpoint`` (the previous stage's ``final.pt``; the base's for the first stage) and
    draws its episodes with seed ``base seed + seed_offset`` unless it sets its own.
    """
    fixed = {"output_dir", "resume", "init_checkpoint", "schedule"} & set(stage.settings)
    if fixed:
        raise InvalidValueError(f"schedule stage {stage.name!r} sets {sorted(fixed)}; the schedule sets those itself")
    settings = _merge({k: v for k, v in base.items() if k != "schedule"}, stage.settings)
    if "seed" not in stage.settings:
        settings["seed"] = int(base["seed"]) + seed_offset
    settings["output_dir"] = str(stage_dir)
    settings["init_checkpoint"] = init_checkpoint
    settings["resume"] = (stage_dir / "checkpoint.pt").exists()
    settings["checkpoint"] = {**settings["checkpoint"], "export_path": str(stage_dir / "final.pt")}
    return settings


def git_commit(repo: str | os.PathLike | None = None) -> str:
    """The checked-out commit (``+dirty`` when tracked files changed), or ``"unknown"``."""
    cwd = str(repo or Path(__file__).resolve().parents[2])
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True,
                                check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=cwd,
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + ("+dirty" if dirty else "")


def combine_stage_logs(stage_csvs: Sequence[Path], out_csv: Path) -> Path:
    """One CSV of every stage's rows, ``frames`` / ``iteration`` / ``wall_time_s`` cumulative, with a ``stage`` column."""
    rows, columns = [], ["stage"]
    frames = iterations = wall = 0.0
    for index, path in enumerate(stage_csvs):
        with open(path, newline="") as f:
            stage_rows = list(csv.DictReader(f))
        for row in stage_rows:
            for key in row:
                if key not in columns:
                    columns.append(key)
            row = dict(row, stage=index)
            for key, offset in (("frames", frames), ("iteration", iterations), ("wall_time_s", wall)):
                if row.get(key) not in (None, ""):
                    row[key] = float(row[key]) + offset
            row["camera_frames"] = ""  # per stage only; frames x cameras changes between stages
            rows.append(row)
        if stage_rows:
            last = stage_rows[-1]
            frames, iterations, wall = (frames + float(last["frames"]), iterations + float(last["iteration"]),
                                        wall + float(last["wall_time_s"]))
    tmp = out_csv.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval="")
        writer.writeheader()
        writer.writerows(rows)
    tmp.replace(out_csv)
    return out_csv


def _command_line() -> list[str]:
    """This process's command line as the user typed it (without the job name the recipes add)."""
    return [Path(sys.executable).name, *(a for a in sys.argv if not a.startswith("hydra.job.name="))]


def provenance(command: Sequence[str] | None = None) -> dict[str, str]:
    """``{"command": ..., "commit": ...}``: what a weight file's yaml names to be rebuilt.

    ``command`` defaults to this process's command line (without the job name the recipes add).
    """
    return {"command": " ".join(command if command is not None else _command_line()), "commit": git_commit()}


def run_schedule(base: Mapping[str, Any], stages: Sequence[Stage], *, output_dir: str | os.PathLike,
                 train: Callable[[dict[str, Any]], Mapping[str, Any]], export_path: str | os.PathLike | None = None,
                 plot: Callable[[Path, Path], Any] | None = None,
                 command: Sequence[str] | None = None) -> dict[str, Any]:
    """Runs (or continues) every stage of a schedule; returns the manifest.

    Args:
        base: the recipe's settings (plain nested dict) that every stage starts from.
        stages: the schedule.
        output_dir: the run's folder (see the module docstring).
        train: runs one stage from its full settings, returns the stage's summary; it must write
            ``output_dir/metrics.csv`` and ``checkpoint.export_path`` (``recipes/train_vision.train``).
        export_path: where the last stage's weights are copied, with the manifest beside them as
            ``.yaml`` (default: ``output_dir/vision_system.pt``).
        plot: ``(combined csv, png)`` -> figure of the whole run (``None``: no figure).
        command: the command line recorded in the manifest (default: ``sys.argv``).
    """
    if not stages:
        raise InvalidValueError("the schedule has no stages")
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    manifest: dict[str, Any] = {
        **provenance(command), "seed": int(base["seed"]), "output_dir": str(out), "stages": []}
    init = base.get("init_checkpoint")
    csvs = []
    for index, stage in enumerate(stages):
        stage_dir = out / "stages" / f"{index:02d}_{stage.name}"
        final, summary_path = stage_dir / "final.pt", stage_dir / "summary.json"
        settings = stage_settings(base, stage, stage_dir=stage_dir, seed_offset=index, init_checkpoint=init)
        if final.exists() and summary_path.exists():
            print(f"stage {index} ({stage.name}) done: {final}")
            summary = json.loads(summary_path.read_text())
        else:
            how = "resuming" if settings["resume"] else "starting"
            print(f"stage {index} ({stage.name}) {how}: {stage.note}".rstrip(": "), flush=True)
            stage_dir.mkdir(parents=True, exist_ok=True)
            summary = dict(train(settings))
        manifest["stages"].append({"name": stage.name, "note": stage.note, "changes": stage.settings,
                                   "seed": settings["seed"], "init_checkpoint": init, "summary": summary})
        csvs.append(stage_dir / "metrics.csv")
        init = str(final)
    manifest["frames"] = int(sum(s["summary"].get("frames", 0) for s in manifest["stages"]))
    manifest["wall_time_s"] = round(sum(s["summary"].get("wall_time_s", 0.0) for s in manifest["stages"]), 1)
    export = Path(export_path) if export_path else out / "vision_system.pt"
    export.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(init, export.with_suffix(".tmp"))
    export.with_suffix(".tmp").replace(export)
    manifest["export"] = str(export)
    combined = combine_stage_logs([p for p in csvs if p.exists()], out / "metrics.csv")
    if plot is not None:
        plot(combined, out / "train_curve.png")
    text = yaml.safe_dump(manifest, sort_keys=False)
    for path in dict.fromkeys([out / "manifest.yaml", export.with_suffix(".yaml")]):
        path.with_suffix(".tmp").write_text(text)
        path.with_suffix(".tmp").replace(path)
    return manifest

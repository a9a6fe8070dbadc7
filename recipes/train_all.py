"""`make train`: every shipped weight from scratch, all stages in order, resumable, one manifest.

The stages of ``conf/train_all.yaml`` run one after the other, each a committed recipe command
(``recipes/train_pose.py``, ``recipes/train_vision.py``, ``recipes/train_switcher.py``) writing into
``output_dir/<stage>`` and exporting its weight file to ``output_dir``; a later stage reads an
earlier one's export (the vision controller is trained on this run's pose controller, the switcher
on this run's vision controller). ``output_dir/manifest.yaml`` records the commit, every stage's
command, status, wall time and the SHA-256 of what it made, rewritten (atomically) after each stage.

Resuming: run the same command again after a crash or Ctrl-C. A stage whose export exists and whose
recorded command is the same is skipped; an unfinished one is started again with the same command,
and each recipe continues from the checkpoint in its own folder. ``export=true`` copies the exports
(and the ``.yaml`` beside each) into ``checkpoints/`` once every stage is done.

    .venv/bin/python recipes/train_all.py                           # what `make train` runs (about 6.5 h here)
    .venv/bin/python recipes/train_all.py 'only=[pose,vision]' output_dir=runs/train_all
    .venv/bin/python recipes/train_all.py export=true               # and replace the shipped files
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pamc_torchrl.training.checkpoint import file_sha256
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.training.config import merge_settings
from pamc_torchrl.validation import InvalidValueError

REPO = Path(__file__).resolve().parents[1]
RECIPES = ("train_pose", "train_vision", "train_switcher")
"""The recipes a stage may run."""


@dataclass
class Stage:
    """One stage: a recipe run whose export is a shipped weight (or a part of one).

    Attributes:
        name: the stage's name (its folder ``output_dir/<name>``).
        recipe: one of :data:`RECIPES`.
        args: the recipe's overrides; ``{out}`` stands for ``output_dir``.
        export: the file the stage makes, relative to ``output_dir`` (the recipe's export path).
        ships_as: where ``export=true`` copies it (``None``: an intermediate file, not shipped).
        took_s: how long it took here last time (2-core CPU; for the plan printed at the start).
    """

    name: str
    recipe: str
    args: list[str]
    export: str
    ships_as: str | None = None
    took_s: float = 0.0

    def __post_init__(self) -> None:
        if self.recipe not in RECIPES:
            raise InvalidValueError(f"stages.{self.name}.recipe={self.recipe!r}; allowed: {', '.join(RECIPES)}")


@dataclass
class TrainAllConfig:
    """Settings of ``recipes/train_all.py`` (``conf/train_all.yaml``)."""

    output_dir: str = "runs/train_all"
    python: str = sys.executable
    stages: list[Stage] = field(default_factory=list)
    only: list[str] = field(default_factory=list)
    export: bool = False

    def __post_init__(self) -> None:
        names = [s.name for s in self.stages]
        if len(set(names)) != len(names):
            raise InvalidValueError(f"stages: names must be unique, got {names}")
        for name in self.only:
            if name not in names:
                raise InvalidValueError(f"only={self.only}: {name!r} is not a stage; stages: {', '.join(names)}")


def stage_command(cfg: TrainAllConfig, stage: Stage) -> list[str]:
    """The command line of one stage."""
    out = str(Path(cfg.output_dir))
    return [cfg.python, str(REPO / "recipes" / f"{stage.recipe}.py"), *(a.replace("{out}", out) for a in stage.args)]


def _commit() -> str:
    done = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO, capture_output=True,
                           text=True).stdout.strip()
    return (done.stdout.strip() or "unknown") + (" (with uncommitted changes)" if dirty else "")


def _write_manifest(path: Path, manifest: dict[str, Any]) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(yaml.safe_dump(manifest, sort_keys=False))
    os.replace(tmp, path)


def train_all(cfg: TrainAllConfig) -> dict[str, Any]:
    """Runs (or continues) the stages; returns the manifest."""
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "manifest.yaml"
    old = yaml.safe_load(path.read_text()) if path.exists() else {}
    done_before = {s["name"]: s for s in (old or {}).get("stages", [])}
    stages = [s for s in cfg.stages if not cfg.only or s.name in cfg.only]
    plan = sum(s.took_s for s in stages)
    print(f"train_all: {len(stages)} stages, about {plan / 3600:.1f} h here ({', '.join(s.name for s in stages)})",
          flush=True)
    manifest: dict[str, Any] = {"commit": _commit(), "output_dir": str(out), "stages": []}
    for stage in stages:
        command = stage_command(cfg, stage)
        text = shlex.join(command[1:])  # the interpreter's path is not part of the recipe
        export = out / stage.export
        record = {"name": stage.name, "command": text, "export": str(export), "ships_as": stage.ships_as}
        kept = done_before.get(stage.name)
        if kept and kept.get("status") == "done" and kept.get("command") == text and export.exists() \
                and kept.get("sha256") == file_sha256(export):
            print(f"[{stage.name}] done before ({kept['wall_s']:.0f} s): {export}", flush=True)
            manifest["stages"].append(kept)
            continue
        print(f"[{stage.name}] {text}", flush=True)
        (out / stage.name).mkdir(parents=True, exist_ok=True)
        start = time.time()
        manifest["stages"].append({**record, "status": "running", "started": time.strftime("%Y-%m-%d %H:%M:%S")})
        _write_manifest(path, manifest)
        with (out / stage.name / "train_all.log").open("a") as log:
            result = subprocess.run(command, cwd=REPO, stdout=log, stderr=subprocess.STDOUT)
        wall = time.time() - start
        if result.returncode != 0 or not export.exists():
            manifest["stages"][-1].update(status=f"failed (exit {result.returncode})", wall_s=round(wall, 1))
            _write_manifest(path, manifest)
            raise RuntimeError(f"stage {stage.name} failed (exit {result.returncode}"
                               f"{'' if export.exists() else f', no {export}'}); its log: "
                               f"{out / stage.name / 'train_all.log'}; run the same command again to go on")
        manifest["stages"][-1].update(status="done", wall_s=round(wall, 1), sha256=file_sha256(export))
        _write_manifest(path, manifest)
        print(f"[{stage.name}] done in {wall:.0f} s: {export}", flush=True)
    manifest["wall_s"] = round(sum(s.get("wall_s", 0.0) for s in manifest["stages"]), 1)
    _write_manifest(path, manifest)
    if cfg.export:
        for stage in stages:
            if stage.ships_as:
                source = out / stage.export
                shutil.copyfile(source, REPO / stage.ships_as)
                if source.with_suffix(".yaml").exists():
                    shutil.copyfile(source.with_suffix(".yaml"), (REPO / stage.ships_as).with_suffix(".yaml"))
                print(f"exported {source} -> {stage.ships_as}", flush=True)
    print(f"train_all: wrote {path}", flush=True)
    return manifest


def train_all_config(cfg: Any = None) -> TrainAllConfig:
    """Validated :class:`TrainAllConfig` from a Hydra config or a dict."""
    return merge_settings(TrainAllConfig, cfg)


@hydra_recipe("train_all", schema=train_all_config)
def main(cfg: TrainAllConfig) -> None:
    train_all(cfg)


if __name__ == "__main__":
    main()

"""`make table`: the paper's Table 1 (and the extra rows) from ``recipes/evaluate.py`` runs.

For every row of ``conf/make_table.yaml`` and every held-out test map it runs

    .venv/bin/python recipes/evaluate.py policy=<row> env=<row's env> scenario=<map> episodes=E seed=S ...

in a separate process (``workers`` at once), and the same for the rows of ``validation.rows`` on
the validation worlds (``validation.scenarios``, seed ``validation.seed``, episodes running on
after a loss). It shows progress, reads each ``metrics.json`` and writes ``<output>.md`` (the
Table-1 layout on the test maps, the validation worlds apart, the switcher and the release bars
per map; see :mod:`pamc_torchrl.evaluation.tables`), ``<output>.csv`` and ``<output>.png``. A
row is listed as "not available: <why>" instead of being run when a file it needs (a trained
checkpoint) does not exist, when ``recipes/evaluate.py`` does not know its ``policy=`` name, or
when its evaluation fails.

    .venv/bin/python recipes/make_table.py                       # what `make table` runs
    .venv/bin/python recipes/make_table.py episodes=20 max_steps=500 workers=2
    .venv/bin/python recipes/make_table.py 'only=[tld,oracle]' output=runs/table_try
    .venv/bin/python recipes/make_table.py resume=true   # re-run only what failed or changed settings
    .venv/bin/python recipes/make_table.py 'fresh_draw.generators=[]'   # without the fresh-draw block

The **fresh-draw block** (``fresh_draw``, when the ``ours`` row runs) draws ``fresh_draw.worlds`` new worlds from
the held-out generators with a seed derived from the release commit and evaluates ours, SV, the GT gate and the
pose env's ``pose + memory`` on them through ``recipes/find_failures.py`` (its batches are cached in
``<runs_dir>/fresh_draw``); ``<output>.md`` gets its section and bars
(:data:`~pamc_torchrl.evaluation.protocol.FRESH_DRAW`) and ``<output>_fresh_draw/`` its pictures.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pamc_torchrl.evaluation.protocol import (TEST_GENERATORS, VALIDATION_SCENARIOS, VALIDATION_SEED,
                                             check_selection_maps, fresh_draw_checks, fresh_draw_seed)
from pamc_torchrl.evaluation.atlas import BIN_NAMES
from pamc_torchrl.evaluation.tables import RESULTS_MD_ONLY, TableRow, write_results
from pamc_torchrl.training.checkpoint import file_sha256
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.training.config import map_label
from pamc_torchrl.validation import InvalidValueError, check_choice, check_int, check_positive, check_seed
from pamc_torchrl.world.maps import import_scenario_modules
from pamc_torchrl.world.maps import get_scenario

REPO = Path(__file__).resolve().parents[1]
EVALUATE = REPO / "recipes" / "evaluate.py"
ERROR_TAIL_CHARS = 300
"""How much of a failed evaluation's last output line goes into the table's "not available" note."""
THREAD_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""Each evaluation process runs single-threaded (the machine's cores are the workers)."""


@dataclass(eq=False)
class RowSpec:
    """One row (a method column of Table 1). Compared and hashed by identity: each is one row of the table.

    Attributes:
        name: the ``policy=`` name of ``recipes/evaluate.py``.
        label: the column heading.
        env: ``sapien`` (reads pixels) or ``pose`` (no pixels: the same world and metrics, unrendered).
        requires: files the row needs (trained checkpoints); missing ones make it "not available".
        note: a one-line description for the table's legend.
        evaluable: ``False`` for rows that cannot run here at all (``unavailable`` says why).
        unavailable: the reason shown for a row with ``evaluable: false``.
        reference: a row that reads ground truth (oracle; the phase-1 gate rows, whose seeing cameras
            follow the VirtualTracker): shown but never bold.
        episodes: this row's episodes per map instead of the table's (``None``: the table's); the
            OpenCV trackers use fewer, their CPU cost per step being several times the others'.
        args: further ``recipes/evaluate.py`` settings of the row (e.g. ``switcher_checkpoint``).
    """

    name: str
    label: str
    env: str = "sapien"
    requires: list[str] = field(default_factory=list)
    note: str = ""
    evaluable: bool = True
    unavailable: str = ""
    reference: bool = False
    episodes: int | None = None
    args: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.episodes is not None:
            check_int(f"rows.{self.name}.episodes", self.episodes, minimum=1)


@dataclass
class ValidationSettings:
    """The validation part of the table: where choices are made, reported apart from the test maps.

    Attributes:
        scenarios: validation scenarios (never a test map); empty: no validation part.
        seed: their seed (training never draws it).
        episodes: episodes per (row, scenario).
        early_termination: whether an episode ends once fewer than two cameras track (``False``:
            they run on after a loss, as on the test maps).
        rows: names of the rows evaluated there (the learned ones and the GT gate).
    """

    scenarios: list[str] = field(default_factory=lambda: list(VALIDATION_SCENARIOS))
    seed: int = VALIDATION_SEED
    episodes: int = 10
    early_termination: bool = False
    rows: list[str] = field(default_factory=lambda: ["ours", "sv", "gt_gate"])

    def __post_init__(self) -> None:
        for scenario in self.scenarios:
            get_scenario(scenario)
        check_selection_maps("validation.scenarios", self.scenarios)
        check_seed("validation.seed", self.seed, allow_none=False)
        check_int("validation.episodes", self.episodes, minimum=1)


@dataclass
class FreshDrawSettings:
    """The fresh-draw test block: worlds drawn anew for each release from held-out generators, evaluated once.

    Attributes:
        generators: held-out generators (:data:`~pamc_torchrl.evaluation.protocol.TEST_GENERATORS`); empty: no block.
        worlds: worlds in all, split evenly over the generators.
        seed: ``None``: derived from the release commit (:func:`~pamc_torchrl.evaluation.protocol.fresh_draw_seed` of
            the last commit that changed a shipped weight file or the system file), so each release meets new worlds; a number: those
            worlds (a rerun).
        batch_worlds: SAPIEN worlds rendered at a time.
    """

    generators: list[str] = field(default_factory=lambda: sorted(TEST_GENERATORS))
    worlds: int = 120
    seed: int | None = None
    batch_worlds: int = 10

    def __post_init__(self) -> None:
        outside = [g for g in self.generators if g not in TEST_GENERATORS]
        if outside:
            raise InvalidValueError(f"fresh_draw.generators={self.generators}: {', '.join(outside)} "
                                    f"{'is' if len(outside) == 1 else 'are'} not held out (held out: "
                                    f"{', '.join(sorted(TEST_GENERATORS))}); a generator something was chosen on "
                                    "cannot test generalisation")
        check_int("fresh_draw.worlds", self.worlds, minimum=1)
        check_int("fresh_draw.batch_worlds", self.batch_worlds, minimum=1)
        if self.seed is not None:
            check_seed("fresh_draw.seed", self.seed, allow_none=False)


@dataclass(frozen=True)
class Job:
    """One evaluation: a row on one map of one split (``test`` or ``validation``)."""

    row: RowSpec
    map_name: str
    split: str = "test"


@dataclass
class MakeTableConfig:
    """Settings of ``recipes/make_table.py``.

    Attributes:
        maps: the held-out test maps, in table order.
        episodes: episodes per row and map (parallel worlds of one evaluation).
        max_steps: episode length.
        seed: evaluation seed (the same for every row: same starts, same blind cameras).
        num_cameras: cameras per world.
        workers: evaluations running at once.
        output: output stem (``.md``, ``.csv``, ``.png`` are added).
        runs_dir: each evaluation writes ``<runs_dir>/<row>_<map>/metrics.json`` and ``log.txt``.
        heartbeat_s: seconds between progress lines.
        python: interpreter for the evaluations.
        rows: the rows, in column order.
        only: run only these row names (the others are left out of the table); empty: all.
        resume: reuse an existing ``metrics.json`` whose settings and input files (the row's
            ``requires``, by SHA-256) match instead of re-running it.
        skip: rows not run this time, name -> reason; they are listed as "not available: <reason>".
        scenario_modules: modules (or ``.py`` files) that register maps; imported here and passed to
            every evaluation, so ``maps=`` may name their maps (or map files).
        validation: the validation part (:class:`ValidationSettings`).
        fresh_draw: the fresh-draw test block (:class:`FreshDrawSettings`).
    """

    maps: list[str] = field(default_factory=lambda: ["garden", "urban_city"])
    episodes: int = 20
    max_steps: int = 150
    seed: int = 0
    num_cameras: int = 4
    workers: int = 2
    output: str = "docs/results"
    runs_dir: str = "runs/make_table"
    heartbeat_s: float = 30.0
    python: str = ".venv/bin/python"
    rows: list[RowSpec] = field(default_factory=list)
    only: list[str] = field(default_factory=list)
    resume: bool = False
    skip: dict[str, str] = field(default_factory=dict)
    scenario_modules: list[str] = field(default_factory=list)
    validation: ValidationSettings = field(default_factory=ValidationSettings)
    fresh_draw: FreshDrawSettings = field(default_factory=FreshDrawSettings)

    def __post_init__(self) -> None:
        for scenario in self.maps:
            get_scenario(scenario)
        check_int("episodes", self.episodes, minimum=1)
        check_int("max_steps", self.max_steps, minimum=1)
        check_seed("seed", self.seed, allow_none=False)
        check_int("num_cameras", self.num_cameras, minimum=2)
        check_int("workers", self.workers, minimum=1)
        check_positive("heartbeat_s", self.heartbeat_s)
        names = [r.name for r in self.rows]
        for name in self.only:
            check_choice("only", name, names)
        for name in self.validation.rows:
            check_choice("validation.rows", name, names)

    def job_settings(self, job: Job) -> dict[str, Any]:
        """The ``recipes/evaluate.py`` settings of one job that its ``metrics.json`` records."""
        validation = job.split == "validation"
        episodes = self.validation.episodes if validation else job.row.episodes or self.episodes
        return {"policy": job.row.name, "env": job.row.env, "scenario": job.map_name, "episodes": episodes,
                "seed": self.validation.seed if validation else self.seed, "max_steps": self.max_steps,
                "num_cameras": self.num_cameras, "early_termination": False if validation else None,
                **job.row.args}

    def job_dir(self, job: Job) -> Path:
        """Where one job writes ``metrics.json`` and ``log.txt``."""
        base = Path(self.runs_dir) / ("validation" if job.split == "validation" else "")
        return base / f"{job.row.name}_{map_label(job.map_name)}"


def known_policies() -> tuple[str, ...]:
    """The ``policy=`` names ``recipes/evaluate.py`` accepts (its ``ALL_POLICIES``)."""
    spec = importlib.util.spec_from_file_location("_evaluate_recipe", EVALUATE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return tuple(module.ALL_POLICIES)


def unavailable_reason(row: RowSpec, policies: Sequence[str], skip: dict[str, str] | None = None) -> str | None:
    """Why ``row`` cannot be evaluated, or ``None`` when it can."""
    if skip and row.name in skip:
        return f"not run this time: {skip[row.name]}"
    if not row.evaluable:
        return row.unavailable or "cannot be evaluated here"
    missing = [p for p in row.requires if not (REPO / p).exists()]
    if missing:
        return f"needs {', '.join(missing)} (trained weights, not in the repository yet)"
    if row.name not in policies:
        return f"recipes/evaluate.py has no policy={row.name} yet"
    return None


def evaluation_command(cfg: MakeTableConfig, job: Job, out_dir: Path) -> list[str]:
    """The ``recipes/evaluate.py`` command line of one job."""
    settings = cfg.job_settings(job)
    if settings["early_termination"] is None:
        del settings["early_termination"]  # each map's own rule (the test maps never end early)
    return [cfg.python, str(EVALUATE), *(f"{k}={str(v).lower() if isinstance(v, bool) else v}"
                                         for k, v in settings.items()), f"output_dir={out_dir}",
            *([f"scenario_modules=[{','.join(cfg.scenario_modules)}]"] if cfg.scenario_modules else [])]


HYDRA_HINT = "Set the environment variable HYDRA_FULL_ERROR"


INPUTS_FILE = "inputs.json"
"""Written into a job's folder when it starts: the SHA-256 of each file of the row's ``requires``."""


def input_digests(row: RowSpec) -> dict[str, str]:
    """``{path: sha256}`` of the files a row reads (its ``requires``), so that new weights are re-evaluated."""
    return {p: file_sha256(REPO / p) for p in row.requires if (REPO / p).exists()}


def _reusable(metrics_path: Path, cfg: "MakeTableConfig", job: Job) -> dict[str, Any] | None:
    """The metrics of an earlier evaluation with the same settings (:meth:`MakeTableConfig.job_settings`) and
    the same input files (:func:`input_digests`), or ``None``."""
    inputs_path = metrics_path.with_name(INPUTS_FILE)
    if not metrics_path.exists() or not inputs_path.exists():
        return None
    if json.loads(inputs_path.read_text()) != input_digests(job.row):
        return None
    m = json.loads(metrics_path.read_text())
    wanted = cfg.job_settings(job)
    return m if all(m.get("settings", {}).get(k) == v for k, v in wanted.items()) else None


def _last_line(path: Path) -> str:
    lines = [line for line in path.read_text(errors="replace").splitlines()
             if line.strip() and not line.startswith(HYDRA_HINT)]
    return lines[-1][-ERROR_TAIL_CHARS:] if lines else "no output"


def _job_name(job: Job) -> str:
    return f"{job.row.name} on {job.map_name}" + (" (validation)" if job.split == "validation" else "")


def run_evaluations(cfg: MakeTableConfig, jobs: list[Job]) -> tuple[dict[Job, Any], int]:
    """Runs the evaluations, ``cfg.workers`` at once, printing progress.

    Returns:
        ``{job: metrics dict}`` for the ones that succeeded and ``{job: "error text"}`` for the
        ones that failed, and how many were run (not reused).
    """
    results: dict[Job, Any] = {}
    made = 0
    pending = list(jobs)
    running: dict[Job, tuple[subprocess.Popen, float, Path]] = {}
    env = {**os.environ, **THREAD_ENV}
    start = last_beat = time.monotonic()
    total = len(jobs)
    while pending or running:
        while pending and len(running) < cfg.workers:
            job = pending.pop(0)
            out_dir = cfg.job_dir(job)
            out_dir.mkdir(parents=True, exist_ok=True)
            reused = _reusable(out_dir / "metrics.json", cfg, job) if cfg.resume else None
            if reused is not None:
                results[job] = reused
                print(f"[{len(results)}/{total}] reused {out_dir / 'metrics.json'}", flush=True)
                continue
            (out_dir / "metrics.json").unlink(missing_ok=True)
            made += 1
            (out_dir / INPUTS_FILE).write_text(json.dumps(input_digests(job.row), indent=1))
            log = (out_dir / "log.txt").open("w")
            proc = subprocess.Popen(evaluation_command(cfg, job, out_dir), cwd=REPO, stdout=log,
                                    stderr=subprocess.STDOUT, env=env)
            running[job] = (proc, time.monotonic(), out_dir)
            print(f"[{len(results)}/{total}] started {_job_name(job)}", flush=True)
        time.sleep(1.0)
        for key, (proc, t0, out_dir) in list(running.items()):
            if proc.poll() is None:
                continue
            del running[key]
            metrics_path = out_dir / "metrics.json"
            if proc.returncode == 0 and metrics_path.exists():
                results[key] = json.loads(metrics_path.read_text())
                m = results[key]
                status = f"Mean Error {m['mean_error_deg']:.2f} deg, Success Rate {100 * m['success_rate']:.1f} %"
            else:
                results[key] = f"evaluation failed (exit {proc.returncode}): {_last_line(out_dir / 'log.txt')}"
                status = results[key]
            print(f"[{len(results)}/{total}] {_job_name(key)} done in {time.monotonic() - t0:.0f} s: {status}",
                  flush=True)
        now = time.monotonic()
        if running and now - last_beat >= cfg.heartbeat_s:
            names = ", ".join(f"{_job_name(j)} ({now - t0:.0f} s)" for j, (_, t0, _) in running.items())
            print(f"[{len(results)}/{total}] {now - start:.0f} s elapsed; running: {names}", flush=True)
            last_beat = now
    return results, made


def build_rows(cfg: MakeTableConfig, policies: Sequence[str]
               ) -> tuple[list[TableRow], list[TableRow], float | None]:
    """Evaluates every available row on every test map, and the validation rows on the validation worlds.

    Returns:
        The test rows, the validation rows and the wall time in seconds (``None`` when every
        evaluation was reused).
    """
    specs = [r for r in cfg.rows if not cfg.only or r.name in cfg.only]
    validation_specs = [r for r in specs if r.name in cfg.validation.rows] if cfg.validation.scenarios else []
    reasons = {r.name: unavailable_reason(r, policies, cfg.skip) for r in specs}
    splits = (("test", specs, cfg.maps), ("validation", validation_specs, cfg.validation.scenarios))
    jobs = [Job(r, m, split) for split, split_specs, maps in splits for r in split_specs if reasons[r.name] is None
            for m in maps]
    for r in specs:
        if reasons[r.name]:
            print(f"not available: {r.name}: {reasons[r.name]}", flush=True)
    start = time.monotonic()
    results, made = run_evaluations(cfg, jobs)
    wall_s = time.monotonic() - start if made else None
    tables: list[list[TableRow]] = []
    for split, split_specs, maps in splits:
        rows = []
        for r in split_specs:
            if reasons[r.name]:
                rows.append(TableRow(r.name, r.label, unavailable=reasons[r.name], note=r.note, reference=r.reference))
                continue
            done = {m: results[Job(r, m, split)] for m in maps}
            errors = [v for v in done.values() if isinstance(v, str)]
            rows.append(TableRow(r.name, r.label, metrics={m: v for m, v in done.items() if not isinstance(v, str)},
                                 unavailable=errors[0] if errors else None, note=r.note, reference=r.reference))
        tables.append(rows)
    return tables[0], tables[1], wall_s


def preamble(cfg: MakeTableConfig, wall_s: float | None) -> str:
    """The settings paragraph under the heading of ``results.md``."""
    fewer = [r for r in cfg.rows if r.episodes is not None and (not cfg.only or r.name in cfg.only)]
    fewer_text = (f" ({', '.join(r.label for r in fewer)}: {', '.join(sorted({str(r.episodes) for r in fewer}))} "
                  f"episodes each, their CPU cost per step being several times the others')" if fewer else "")
    v = cfg.validation
    validation_text = (
        f" The validation worlds ({', '.join(v.scenarios)}; seed {v.seed}, which training never draws; "
        f"{v.episodes} episodes of {cfg.max_steps} steps, running on after a loss) are where every choice is made; "
        f"they are reported apart, for the rows {', '.join(v.rows)}." if v.scenarios else "")
    timing = (f"Wall time {wall_s / 60:.1f} min on a 2-core CPU machine for the evaluations this run made, "
              f"{cfg.workers} at once (rows reused with `resume=true` are not counted)." if wall_s is not None else
              "Every evaluation was reused from an earlier run (`resume=true`: same settings, same weights; each "
              "row's time is in its log).")
    return (
        f"Made by `make table` (`recipes/make_table.py`, settings in `recipes/conf/make_table.yaml`): every row runs "
        f"`recipes/evaluate.py` on each held-out test map ({', '.join(cfg.maps)}; none trained on, none used for a "
        f"choice) with **{cfg.episodes} episodes of {cfg.max_steps} steps**{fewer_text}, seed {cfg.seed}, "
        f"{cfg.num_cameras} cameras, 80x80 SAPIEN images (minimal shader, no shadows); every step counts."
        f"{validation_text} {timing}\n\n"
        f"Rows marked `env=pose` read no pixels (they run on the unrendered `PoseTrackingEnv`: the same world "
        f"code, seed and dynamics as the SAPIEN env, so the same figures at a fraction of the cost). Per-camera "
        f"columns are `camera_0..3` of the env as `Cam_1..4`. Mean Error: mean over steps of "
        f"(|pitch error| + |yaw error|) / 2 in degrees; Success Rate: share of steps with the target inside the "
        f"field of view.\n\n![Mean Error and Success Rate per method](results.png)"
    )


README_START, README_END = "<!-- results:start (written by make table) -->", "<!-- results:end -->"


def readme_block(results_md: str, image_dir: str = "docs/") -> str:
    """The README's summary of ``results.md``: each per-camera table's per-map Mean rows and the
    Average row; the compact tables (validation, switcher, release bars) as they are, but for
    ``RESULTS_MD_ONLY``'s.

    The per-camera rows, the settings and the legend stay in ``results.md`` (linked); section
    headings become ``###``; the picture's path is made relative to the README.
    """
    out: list[str] = []
    current, per_camera, skipping = "", False, False
    for line in results_md.splitlines():
        if line.startswith("**") and line.endswith("**"):  # a table's title
            skipping = line.strip("*") in RESULTS_MD_ONLY
        elif line.startswith("## "):
            skipping = False
        if skipping:
            continue
        if line.startswith("## "):
            out += ["", f"#{line}", ""]
        elif line.startswith("**") and line.endswith("**"):  # a table's title
            out += ["", line, ""]
        elif line.startswith("| Env | Cam id |"):
            per_camera = True
            out.append("| Map |" + line[len("| Env | Cam id |"):])
        elif line.startswith("| Map |"):
            per_camera = False
            out.append(line)
        elif per_camera and line.startswith("|---|---|"):
            out.append("|---|" + line[len("|---|---|"):])
        elif per_camera and line.startswith("| "):
            cells = line.split("|")
            current = cells[1].strip() or current
            if cells[2].strip() in ("Mean", ""):
                out.append(f"| {current} |" + "|".join(cells[3:]))
        elif line.startswith("|"):
            out.append(line)
        elif line.startswith("!["):
            out += ["", line.replace("](results.png)", f"]({image_dir}results.png)")]
    out += ["", f"Per camera, with the settings and what every row is: [`{image_dir}results.md`]({image_dir}results.md)."]
    text = "\n".join(out).strip("\n")
    while "\n\n\n" in text:
        text = text.replace("\n\n\n", "\n\n")
    return text


def update_readme(readme: Path, results_md: str) -> bool:
    """Replaces the text between the README's results markers; ``False`` when it has none."""
    text = readme.read_text()
    if README_START not in text or README_END not in text:
        return False
    head, rest = text.split(README_START, 1)
    _, tail = rest.split(README_END, 1)
    readme.write_text(f"{head}{README_START}\n{readme_block(results_md)}\n{README_END}{tail}")
    return True


def make_table_config(raw: DictConfig | dict) -> MakeTableConfig:
    """Validated :class:`MakeTableConfig` from the composed Hydra config (or a plain dict)."""
    cfg_dict = OmegaConf.to_container(raw, resolve=True) if isinstance(raw, DictConfig) else dict(raw)
    cfg_dict.pop("hydra", None)
    unknown = sorted(set(cfg_dict) - {f.name for f in fields(MakeTableConfig)})
    if unknown:
        raise InvalidValueError(f"{unknown[0]} is not a setting of make_table (settings: "
                                f"{', '.join(f.name for f in fields(MakeTableConfig))})")
    import_scenario_modules(cfg_dict.get("scenario_modules") or [])
    rows_spec = [RowSpec(**r) for r in cfg_dict.pop("rows", [])]
    validation = cfg_dict.pop("validation", None) or {}
    unknown = sorted(set(validation) - {f.name for f in fields(ValidationSettings)})
    if unknown:
        raise InvalidValueError(f"validation.{unknown[0]} is not a setting of make_table (validation settings: "
                                f"{', '.join(f.name for f in fields(ValidationSettings))})")
    fresh = cfg_dict.pop("fresh_draw", None) or {}
    unknown = sorted(set(fresh) - {f.name for f in fields(FreshDrawSettings)})
    if unknown:
        raise InvalidValueError(f"fresh_draw.{unknown[0]} is not a setting of make_table (fresh_draw settings: "
                                f"{', '.join(f.name for f in fields(FreshDrawSettings))})")
    return MakeTableConfig(**cfg_dict, rows=rows_spec, validation=ValidationSettings(**validation),
                           fresh_draw=FreshDrawSettings(**fresh))


FIND_FAILURES = REPO / "recipes" / "find_failures.py"
FRESH_DRAW_PICTURES = ("factor_histograms.png", "factor_curves.png", "gap.png", "worst_worlds.png")
"""The atlas pictures of the fresh-draw block copied beside ``results.md``."""


def release_commit() -> str:
    """The release the fresh draws are seeded from: the last commit that changed a shipped weight file
    (``checkpoints/**.pt``) or the system file (``checkpoints/system.yaml``: a release may change only how the
    parts are put together), so a release keeps its worlds through later commits and the next one meets new ones."""
    return subprocess.run(["git", "log", "-1", "--format=%H", "--", "checkpoints/*.pt", "checkpoints/**/*.pt",
                           "checkpoints/system.yaml"],
                          cwd=REPO, capture_output=True, text=True, check=True).stdout.strip()


def run_fresh_draw(cfg: MakeTableConfig) -> tuple[dict[str, Any] | str, int, str]:
    """The fresh-draw block through ``recipes/find_failures.py`` (ours, SV, GT gate and the pose env on the same
    worlds); returns its summary (or the error text), the seed and the commit it was derived from."""
    f = cfg.fresh_draw
    commit = release_commit()
    seed = f.seed if f.seed is not None else fresh_draw_seed(commit)
    out = Path(cfg.runs_dir) / "fresh_draw"
    out.mkdir(parents=True, exist_ok=True)
    command = [cfg.python, str(FIND_FAILURES), f"generators=[{','.join(f.generators)}]", f"worlds={f.worlds}",
               f"seed={seed}", f"max_steps={cfg.max_steps}", f"num_cameras={cfg.num_cameras}",
               f"batch_worlds={f.batch_worlds}", "gt_gate=true", "sv=true", "pose_env=true", "progress=false",
               f"output_dir={out}"]
    print(f"fresh draws: {f.worlds} worlds of {', '.join(f.generators)}, seed {seed} (commit {commit[:10]})",
          flush=True)
    with (out / "log.txt").open("w") as log:
        done = subprocess.run(command, cwd=REPO, stdout=log, stderr=subprocess.STDOUT, env={**os.environ})
    if done.returncode != 0 or not (out / "summary.json").exists():
        return f"fresh draws failed (exit {done.returncode}): {_last_line(out / 'log.txt')}", seed, commit
    return json.loads((out / "summary.json").read_text())["summary"], seed, commit


def fresh_draw_markdown(summary: dict[str, Any] | str, cfg: MakeTableConfig, seed: int, commit: str,
                        image_dir: str = "fresh_draw/") -> str:
    """The results page's fresh-draw section: figures per held-out generator and the block's bars."""
    f = cfg.fresh_draw
    head = [f"## Fresh draws: {f.worlds} worlds from {len(f.generators)} held-out generators", "",
            f"Drawn for this release from {', '.join(f.generators)} (`pamc_torchrl/world/generators.py`; no training "
            f"mix draws them and nothing is chosen on them) with seed {seed}, derived from commit `{commit[:10]}`, "
            f"{cfg.max_steps} steps, running on after a loss; evaluated once, after every choice, by "
            f"`recipes/find_failures.py` (ours, SV and the GT gate on SAPIEN, and the pose env's `pose + memory` on "
            "the same worlds). Recall by visible share: the gate's recall where that share of the person's body is in "
            "view and unhidden.", ""]
    if isinstance(summary, str):
        return "\n".join(head + [f"Not available: {summary}", ""])
    checks = fresh_draw_checks(summary)
    bins = BIN_NAMES
    lines = head + [
        "| Generator | Worlds | Ours | SV | GT gate | Pose env (pose + memory) | Gate recall / specificity | "
        "Recall " + " / ".join(bins) + " | p90 world | Bars failed |",
        "|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in summary.items():
        failed = [k for k, v in checks[name].items() if v is False]
        fig = lambda k, r=None: f"{s[k]:.2f}" + (f" / {100 * s[r]:.1f} %" if r else "") if k in s else "-"  # noqa
        lines.append(f"| {'**all**' if name == 'all' else name} | {s['worlds']} | "
                     f"{fig('mean_error_deg', 'success_rate')} | {fig('sv_mean_error_deg', 'sv_success_rate')} | "
                     f"{fig('gt_gate_mean_error_deg')} | {fig('pose_env_mean_error_deg')} | "
                     f"{s['gate_recall']:.3f} / {s['gate_specificity']:.3f} | "
                     + " / ".join(f"{s.get('gate_recall_' + b, float('nan')):.2f}" for b in bins)
                     + f" | {s['p90_world_error_deg']:.2f} | {', '.join(failed) if failed else 'none'} |")
    lines += ["", "Bars (`pamc_torchrl.evaluation.protocol.FRESH_DRAW`): all worlds <= 3 deg and a 90th-percentile "
              "world <= 6 deg; each generator <= 4 deg, >= 95 % Success, better than SV on both, <= 1.5x the GT gate "
              "and <= 2x the pose env, gate recall and specificity >= 0.90.", "",
              *[f"![{p[:-4]}]({image_dir}{p})" for p in FRESH_DRAW_PICTURES], ""]
    return "\n".join(lines)


@hydra_recipe("make_table", schema=make_table_config)
def main(cfg: MakeTableConfig) -> None:
    policies = known_policies()
    rows, validation_rows, wall_s = build_rows(cfg, policies)
    paths = write_results(rows, REPO / cfg.output if not Path(cfg.output).is_absolute() else cfg.output, cfg.maps,
                          title="Results: the paper's Table 1 on the held-out maps", preamble=preamble(cfg, wall_s),
                          validation_rows=validation_rows, validation_maps=cfg.validation.scenarios)
    if cfg.fresh_draw.generators and (not cfg.only or "ours" in cfg.only):  # the block tests the shipped system
        fresh, seed, commit = run_fresh_draw(cfg)
        if isinstance(fresh, str):  # the block failed: say so here too, not only in the table
            print(f"make table: {fresh}", file=sys.stderr, flush=True)
        md = Path(paths["md"])
        pictures = md.parent / (md.stem + "_fresh_draw")
        pictures.mkdir(exist_ok=True)
        for name in FRESH_DRAW_PICTURES:
            source = Path(cfg.runs_dir) / "fresh_draw" / name
            if source.exists():
                shutil.copyfile(source, pictures / name)
        md.write_text(md.read_text().rstrip("\n") + "\n\n" + fresh_draw_markdown(fresh, cfg, seed, commit,
                                                                                 f"{pictures.name}/") + "\n")
    if Path(paths["md"]).resolve().parent == (REPO / "docs").resolve() and update_readme(REPO / "README.md",
                                                                                         Path(paths["md"]).read_text()):
        print("make table: README.md results section updated", flush=True)
    summary = {"wall_s": wall_s, "settings": {k: v for k, v in asdict(cfg).items() if k != "rows"}}
    (Path(cfg.runs_dir) / "summary.json").write_text(json.dumps(summary, indent=2))
    took = "every evaluation reused" if wall_s is None else f"{wall_s:.0f} s"
    print(f"make table: {took}; wrote {', '.join(str(p) for p in paths.values())}", flush=True)


if __name__ == "__main__":
    sys.exit(main())

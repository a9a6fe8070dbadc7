"""`make table`: the paper's Table 1 (and the extra rows) from ``recipes/evaluate.py`` runs.

For every row of ``conf/make_table.yaml`` and every map it runs

    .venv/bin/python recipes/evaluate.py policy=<row> env=<row's env> scenario=<map> episodes=E seed=S ...

in a separate process (``workers`` at once), shows progress, reads each ``metrics.json`` and
writes ``<output>.md`` (the Table-1 layout, see :mod:`pamc_torchrl.evaluation.tables`),
``<output>.csv`` and ``<output>.png``. A row is listed as "not available: <why>" instead of
being run when a file it needs (a trained checkpoint) does not exist, when
``recipes/evaluate.py`` does not know its ``policy=`` name, or when its evaluation fails.

    .venv/bin/python recipes/make_table.py                       # what `make table` runs
    .venv/bin/python recipes/make_table.py episodes=20 max_steps=500 workers=2
    .venv/bin/python recipes/make_table.py 'only=[tld,oracle]' output=runs/table_try
    .venv/bin/python recipes/make_table.py resume=true   # re-run only what failed or changed settings
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pamc_torchrl.evaluation.tables import TableRow, write_results
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.training.config import map_label
from pamc_torchrl.validation import InvalidValueError, check_choice, check_int, check_positive, check_seed
from pamc_torchrl.world.maps import import_scenario_modules
from pamc_torchrl.world.scenarios import get_scenario

REPO = Path(__file__).resolve().parents[1]
EVALUATE = REPO / "recipes" / "evaluate.py"
ERROR_TAIL_CHARS = 300
"""How much of a failed evaluation's last output line goes into the table's "not available" note."""
THREAD_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""Each evaluation process runs single-threaded (the machine's cores are the workers)."""


@dataclass
class RowSpec:
    """One row (a method column of Table 1).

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
    """

    name: str
    label: str
    env: str = "sapien"
    requires: list[str] = field(default_factory=list)
    note: str = ""
    evaluable: bool = True
    unavailable: str = ""
    reference: bool = False


@dataclass
class MakeTableConfig:
    """Settings of ``recipes/make_table.py``.

    Attributes:
        maps: map names, in table order.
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
        resume: reuse an existing ``metrics.json`` whose settings match instead of re-running it.
        skip: rows not run this time, name -> reason; they are listed as "not available: <reason>".
        scenario_modules: modules (or ``.py`` files) that register maps; imported here and passed to
            every evaluation, so ``maps=`` may name their maps (or map files).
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


def evaluation_command(cfg: MakeTableConfig, row: RowSpec, map_name: str, out_dir: Path) -> list[str]:
    """The ``recipes/evaluate.py`` command line of one (row, map)."""
    return [cfg.python, str(EVALUATE), f"policy={row.name}", f"env={row.env}", f"scenario={map_name}",
            f"episodes={cfg.episodes}", f"seed={cfg.seed}", f"max_steps={cfg.max_steps}",
            f"num_cameras={cfg.num_cameras}", f"output_dir={out_dir}",
            *([f"scenario_modules=[{','.join(cfg.scenario_modules)}]"] if cfg.scenario_modules else [])]


HYDRA_HINT = "Set the environment variable HYDRA_FULL_ERROR"
RESUME_KEYS = ("policy", "env", "scenario", "episodes", "seed", "max_steps", "num_cameras")
"""Settings a reused ``metrics.json`` must match (``resume=true``)."""


def _reusable(metrics_path: Path, cfg: "MakeTableConfig", row: "RowSpec", map_name: str) -> dict[str, Any] | None:
    """The metrics of an earlier evaluation with the same settings, or ``None``."""
    if not metrics_path.exists():
        return None
    m = json.loads(metrics_path.read_text())
    wanted = {"policy": row.name, "env": row.env, "scenario": map_name, "episodes": cfg.episodes,
              "seed": cfg.seed, "max_steps": cfg.max_steps, "num_cameras": cfg.num_cameras}
    return m if all(m.get("settings", {}).get(k) == wanted[k] for k in RESUME_KEYS) else None


def _last_line(path: Path) -> str:
    lines = [line for line in path.read_text(errors="replace").splitlines()
             if line.strip() and not line.startswith(HYDRA_HINT)]
    return lines[-1][-ERROR_TAIL_CHARS:] if lines else "no output"


def run_evaluations(cfg: MakeTableConfig, jobs: list[tuple[RowSpec, str]]) -> dict[tuple[str, str], Any]:
    """Runs the evaluations, ``cfg.workers`` at once, printing progress.

    Returns:
        ``{(row, map): metrics dict}`` for the ones that succeeded and ``{(row, map): "error text"}``
        for the ones that failed.
    """
    results: dict[tuple[str, str], Any] = {}
    pending = list(jobs)
    running: dict[tuple[str, str], tuple[subprocess.Popen, float, Path]] = {}
    env = {**os.environ, **THREAD_ENV}
    start = last_beat = time.monotonic()
    total = len(jobs)
    while pending or running:
        while pending and len(running) < cfg.workers:
            row, map_name = pending.pop(0)
            out_dir = Path(cfg.runs_dir) / f"{row.name}_{map_label(map_name)}"
            out_dir.mkdir(parents=True, exist_ok=True)
            reused = _reusable(out_dir / "metrics.json", cfg, row, map_name) if cfg.resume else None
            if reused is not None:
                results[(row.name, map_name)] = reused
                print(f"[{len(results)}/{total}] reused {out_dir / 'metrics.json'}", flush=True)
                continue
            (out_dir / "metrics.json").unlink(missing_ok=True)
            log = (out_dir / "log.txt").open("w")
            proc = subprocess.Popen(evaluation_command(cfg, row, map_name, out_dir), cwd=REPO, stdout=log,
                                    stderr=subprocess.STDOUT, env=env)
            running[(row.name, map_name)] = (proc, time.monotonic(), out_dir)
            print(f"[{len(results)}/{total}] started {row.name} on {map_name}", flush=True)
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
            print(f"[{len(results)}/{total}] {key[0]} on {key[1]} done in {time.monotonic() - t0:.0f} s: {status}",
                  flush=True)
        now = time.monotonic()
        if running and now - last_beat >= cfg.heartbeat_s:
            names = ", ".join(f"{r} on {m} ({now - t0:.0f} s)" for (r, m), (_, t0, _) in running.items())
            print(f"[{len(results)}/{total}] {now - start:.0f} s elapsed; running: {names}", flush=True)
            last_beat = now
    return results


def build_rows(cfg: MakeTableConfig, policies: Sequence[str]) -> tuple[list[TableRow], float]:
    """Evaluates every available row on every map; returns the table rows and the wall time in seconds."""
    specs = [r for r in cfg.rows if not cfg.only or r.name in cfg.only]
    reasons = {r.name: unavailable_reason(r, policies, cfg.skip) for r in specs}
    jobs = [(r, m) for r in specs if reasons[r.name] is None for m in cfg.maps]
    for r in specs:
        if reasons[r.name]:
            print(f"not available: {r.name}: {reasons[r.name]}", flush=True)
    start = time.monotonic()
    results = run_evaluations(cfg, jobs)
    wall_s = time.monotonic() - start
    rows = []
    for r in specs:
        if reasons[r.name]:
            rows.append(TableRow(r.name, r.label, unavailable=reasons[r.name], note=r.note, reference=r.reference))
            continue
        errors = [results[(r.name, m)] for m in cfg.maps if isinstance(results[(r.name, m)], str)]
        metrics = {m: results[(r.name, m)] for m in cfg.maps if not isinstance(results[(r.name, m)], str)}
        rows.append(TableRow(r.name, r.label, metrics=metrics, unavailable=errors[0] if errors else None,
                             note=r.note, reference=r.reference))
    return rows, wall_s


def preamble(cfg: MakeTableConfig, wall_s: float) -> str:
    """The settings paragraph under the heading of ``results.md``."""
    return (
        f"Made by `make table` (`recipes/make_table.py`, settings in `recipes/conf/make_table.yaml`): every row runs "
        f"`recipes/evaluate.py` on each held-out map with **{cfg.episodes} episodes of {cfg.max_steps} steps**, "
        f"seed {cfg.seed}, {cfg.num_cameras} cameras, 80x80 SAPIEN images (minimal shader, no shadows); every "
        f"step counts. The paper evaluates 500-step episodes; these are shorter so that the whole table "
        f"runs on a 2-core CPU machine ({wall_s / 60:.1f} min wall time for the evaluations this run made, "
        f"{cfg.workers} at once; rows reused with `resume=true` are not counted), so differences of a few "
        f"degrees between rows are within the noise.\n\n"
        f"Rows marked `env=pose` read no pixels (they run on the unrendered `PoseTrackingEnv`: the same world "
        f"code, seed and dynamics as the SAPIEN env, so the same figures at a fraction of the cost). Per-camera "
        f"columns are `camera_0..3` of the env as `Cam_1..4`. Mean Error: mean over steps of "
        f"(|pitch error| + |yaw error|) / 2 in degrees; Success Rate: share of steps with the target inside the "
        f"field of view.\n\n![Mean Error and Success Rate per method](results.png)"
    )


README_START, README_END = "<!-- results:start (written by make table) -->", "<!-- results:end -->"


def readme_block(results_md: str, image_dir: str = "docs/") -> str:
    """The README's summary of ``results.md``: each table's per-map Mean rows and the Average row.

    The per-camera rows, the settings and the legend stay in ``results.md`` (linked); the
    picture's path is made relative to the README.
    """
    out: list[str] = []
    current = ""
    for line in results_md.splitlines():
        if line.startswith("**") and line.endswith("**"):  # a table's title
            out += ["", line, ""]
        elif line.startswith("| Env | Cam id |"):
            out.append("| Map |" + line[len("| Env | Cam id |"):])
        elif line.startswith("|---|---|"):
            out.append("|---|" + line[len("|---|---|"):])
        elif line.startswith("| "):
            cells = line.split("|")
            current = cells[1].strip() or current
            if cells[2].strip() in ("Mean", ""):
                out.append(f"| {current} |" + "|".join(cells[3:]))
        elif line.startswith("!["):
            out += ["", line.replace("](results.png)", f"]({image_dir}results.png)")]
    out += ["", f"Per camera, with the settings and what every row is: [`{image_dir}results.md`]({image_dir}results.md)."]
    return "\n".join(out).strip("\n")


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
    return MakeTableConfig(**cfg_dict, rows=rows_spec)


@hydra_recipe("make_table", schema=make_table_config)
def main(cfg: MakeTableConfig) -> None:
    policies = known_policies()
    rows, wall_s = build_rows(cfg, policies)
    paths = write_results(rows, REPO / cfg.output if not Path(cfg.output).is_absolute() else cfg.output, cfg.maps,
                          title="Results: the paper's Table 1 on the held-out maps", preamble=preamble(cfg, wall_s))
    if Path(paths["md"]).resolve().parent == (REPO / "docs").resolve() and update_readme(REPO / "README.md",
                                                                                         Path(paths["md"]).read_text()):
        print("make table: README.md results section updated", flush=True)
    summary = {"wall_s": wall_s, "settings": {k: v for k, v in asdict(cfg).items() if k != "rows"}}
    (Path(cfg.runs_dir) / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"make table: {wall_s:.0f} s; wrote {', '.join(str(p) for p in paths.values())}", flush=True)


if __name__ == "__main__":
    sys.exit(main())

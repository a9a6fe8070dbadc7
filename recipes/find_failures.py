"""Find where the shipped system fails: many worlds over wide factor ranges, ranked, with pictures.

For every generator of ``generators`` (default: the wide validation and training generators and the
validation families, :mod:`pamc_torchrl.world.generators`; not the held-out ones, see ``DEFAULT_GENERATORS``) it draws ``worlds / len(generators)``
worlds, runs the shipped system (``ours``: vision controller + switcher + pose controller with
LastSeenMemory + StillViewGate) closed loop on SAPIEN, and, on the same worlds, the pose env with
the ground-truth occlusion labels (``pose_env``: the VirtualTracker on the cameras that truly see, the
pose controller + LastSeenMemory on the others) and optionally ours with the ground-truth gate
(``gt_gate``) and the vision controller alone (``sv``). It writes, to ``output_dir``:

* ``records.csv``: one row per world: Mean Error, Success, the gate's counts, its recall by how much
  of the body a camera sees, the vision side's error on partly hidden views, the pose env's and GT
  gate's figures, and the world's factors (:func:`~pamc_torchrl.world.factors.world_factors`);
* ``summary.json`` and ``atlas.md``: figures per generator, worlds ranked by error;
* ``factor_curves.png`` (Mean Error, Success, gate recall and specificity against each factor),
  ``factor_histograms.png`` (which generators cover which range), ``gap.png`` (rendered against pose
  env, world by world), ``worst_worlds.png`` (the worst worlds' camera views and plan at their worst
  sampled step).

Point it at your own map (``scenario=``: a registered name or a map file) and it sweeps the
perturbations of ``perturb`` around it instead (camera heights, light, sun, clothes, person
height; :func:`~pamc_torchrl.world.factors.perturb_layout`), each variant a generator of its own.
Each batch of worlds is cached in ``output_dir/runs/`` as it finishes: run the same command again
after a crash and it goes on where it stopped.

    .venv/bin/python recipes/find_failures.py worlds=110 max_steps=500 output_dir=runs/atlas
    .venv/bin/python recipes/find_failures.py 'generators=[office,car_park]' worlds=20 gt_gate=true
    .venv/bin/python recipes/find_failures.py scenario=examples/maps/warehouse.yaml worlds=8 output_dir=runs/mine
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch
from tqdm import tqdm

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.atlas import (FrameSampler, plot_factor_curves, plot_factor_histograms, plot_gap,
                                           summarize, world_records, write_records_csv, BIN_NAMES)
from pamc_torchrl.evaluation.metrics import tracking_metrics
from pamc_torchrl.evaluation.protocol import VALIDATION_SCENARIOS
from pamc_torchrl.runtime import configure_cpu
from pamc_torchrl.training.checkpoint import file_sha256
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.training.config import merge_settings
from pamc_torchrl.training.system import (SYSTEM_FILE, compose_system, load_system_parts, load_system_spec,
                                         pose_env_side)
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, deterministic_rollout, make_base_env
from pamc_torchrl.evaluation.runners import evaluate_gated_system
from pamc_torchrl.validation import InvalidValueError, check_int
from pamc_torchrl.viz.frames import step_frame
from pamc_torchrl.viz.topdown import TopDownConfig, TopDownRenderer
from pamc_torchrl.viz.video import VideoConfig, render_mosaic
from pamc_torchrl.world.factors import PERTURBATIONS, perturb_layout
from pamc_torchrl.world.generators import VALIDATION_GENERATORS, WIDE_TRAINING
from pamc_torchrl.world.maps import resolve_scenario
from pamc_torchrl.world.scenarios import Scenario, register_scenario

DEFAULT_GENERATORS: tuple[str, ...] = (*VALIDATION_GENERATORS, *WIDE_TRAINING,
                                       *(s for s in VALIDATION_SCENARIOS if s != "random_room"))
"""The validation and training wide generators and the validation families: not the held-out generators, which a
look would turn into validation (``make table``'s fresh-draw block runs them, once a release)."""
TILE_PX = 150
"""Camera tile height of the worst-world pictures."""
SETTLE_STEPS = 20
"""A worst-world picture shows a step after this many (the cameras start with a random aiming error)."""


@dataclass
class FindFailuresConfig:
    """Settings of ``recipes/find_failures.py`` (``conf/find_failures.yaml`` documents each field)."""

    generators: list[str] = field(default_factory=lambda: list(DEFAULT_GENERATORS))
    worlds: int = 110
    max_steps: int = 500
    seed: int = 4242
    num_cameras: int = 4
    batch_worlds: int = 10
    output_dir: str = "runs/find_failures"
    scenario: str | None = None
    perturb: dict[str, list[float]] = field(default_factory=dict)
    pose_env: bool = True
    gt_gate: bool = False
    sv: bool = False
    worst: int = 6
    frame_every: int = 25
    system: str = SYSTEM_FILE
    num_threads: int = 2
    progress: bool = True
    scenario_modules: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        check_int("worlds", self.worlds, minimum=1)
        check_int("max_steps", self.max_steps, minimum=1)
        check_int("batch_worlds", self.batch_worlds, minimum=1)
        check_int("worst", self.worst, minimum=0)
        check_int("frame_every", self.frame_every, minimum=1)
        for name, values in self.perturb.items():
            if name not in PERTURBATIONS:
                raise InvalidValueError(f"perturb.{name} is not a perturbation; allowed: {', '.join(PERTURBATIONS)}")
            if not values:
                raise InvalidValueError(f"perturb.{name}=[] needs at least one value")
        if self.scenario is None:
            if not self.generators:
                raise InvalidValueError("generators=[] names no generator (or give scenario=YOUR_MAP to perturb it)")
            for name in self.generators:
                resolve_scenario(name)  # a clear error naming the registered scenarios
        elif self.perturb == {}:
            raise InvalidValueError(f"scenario={self.scenario} sweeps the perturbations of perturb=..., which is empty")


def variant_name(scenario: str, factor: str, value: float) -> str:
    """The registered name of ``scenario`` with one perturbation (``warehouse~light_scale=0.4``)."""
    return f"{Path(scenario).stem if scenario.endswith(('.yaml', '.yml', '.json')) else scenario}~{factor}={value:g}"


def register_variants(scenario: str, perturb: dict[str, list[float]]) -> list[str]:
    """Registers ``scenario`` and one perturbed copy per (factor, value); returns their names, the map's first."""
    base = resolve_scenario(scenario)
    names = [base.name]
    for factor, values in perturb.items():
        for value in values:
            perturb_layout(base.sample(1, base.num_cameras[0] if base.num_cameras else 4, torch.Generator(),
                                       torch.device("cpu")), factor, float(value))  # a bad value fails here, early

            def sample(num_envs, num_cameras, gen, device, _factor=factor, _value=float(value)):
                return perturb_layout(base.sample(num_envs, num_cameras, gen, device), _factor, _value)

            name = variant_name(base.name, factor, float(value))
            register_scenario(Scenario(name, base.training, sample, f"{base.name} with {factor}={value:g}",
                                       light_schedule=base.light_schedule, route_clearance_m=base.route_clearance_m,
                                       num_cameras=base.num_cameras), replace=True)
            names.append(name)
    return names


def _worst_pictures(rollout, layout, frames: dict[int, torch.Tensor], records: list[dict], rig, count: int,
                    label: str) -> dict[int, np.ndarray]:
    """BGR pictures of the ``count`` worst worlds of a batch, each at its worst sampled step."""
    error = rollout.get(("next", *keys.GT_ERROR)).abs().mean(-1).mean(-1)  # (B, T)
    steps = sorted(frames)
    pictures = {}
    for r in sorted(records, key=lambda r: -r["mean_error_deg"])[:count]:
        b = r["world"]
        settled = [s for s in steps if s >= SETTLE_STEPS] or steps  # not the start's aiming noise
        t = max(settled, key=lambda s: float(error[b, s]))
        video = VideoConfig(tile_height_px=TILE_PX, font_scale=0.33, border_px=3)
        cameras = rollout.get(keys.POSE).shape[-2]
        rows = math.ceil(cameras / math.ceil(math.sqrt(cameras)))  # render_mosaic's camera grid
        top = TopDownRenderer(layout, rig, world=b, config=TopDownConfig(height_px=rows * TILE_PX))
        for s in range(max(0, t - top.config.trail_steps), t):  # the person's trail up to that step
            top.draw(step_frame(rollout[:, s], world=b, step=s))
        td = rollout[:, t].clone()
        td.set(keys.PIXELS, frames[t])
        title = f"{label} world {b}: {r['mean_error_deg']:.1f} deg, success {r['success_rate']:.2f}"
        pictures[b] = render_mosaic(step_frame(td, world=b, step=t), video, top, title=title)
    return pictures


def batch_settings(cfg: FindFailuresConfig) -> dict[str, Any]:
    """What a cached batch must have been made with to be reused: the settings that change its records and the
    weight files' SHA-256."""
    spec = load_system_spec(cfg.system)
    files = {name: file_sha256(path) if path and Path(path).is_file() else path
             for name, path in (("vision", spec.vision), ("pose", spec.pose), ("switcher", spec.switcher.file),
                                *((f"switcher_member_{i}", m) for i, m in enumerate(spec.switcher.members)))}
    system = {k: v for k, v in spec.to_dict().items() if k in ("gates", "memory")}
    system["switcher_threshold"] = spec.switcher.threshold
    keep = ("max_steps", "num_cameras", "pose_env", "gt_gate", "sv", "worst", "frame_every")
    return {**{k: getattr(cfg, k) for k in keep}, "files": files, "system": system}


def run_batch(cfg: FindFailuresConfig, generator: str, seed: int, worlds: int, cache: Path) -> list[dict[str, Any]]:
    """One batch of ``worlds`` worlds of ``generator``: ours on SAPIEN, and the references; cached in ``cache``."""
    record_file = cache / f"{generator}_s{seed}_w{worlds}.json"
    settings = batch_settings(cfg)
    if record_file.is_file():
        kept = json.loads(record_file.read_text())
        if kept.get("settings") == settings:
            return kept["records"]
        print(f"{record_file} was made with other settings or weights: running it again")
    spec = load_system_spec(cfg.system)
    parts = load_system_parts(spec)
    env_kwargs = parts.env_kwargs
    common = dict(num_envs=worlds, num_cameras=cfg.num_cameras, max_steps=cfg.max_steps, seed=seed,
                  early_termination=False)
    base = make_base_env("sapien", generator, **common, **env_kwargs)
    frames = FrameSampler(cfg.frame_every)
    rollout = deterministic_rollout(base, compose_system(spec, base, parts), cfg.max_steps,
                                    exclude=IMAGE_KEYS, observe=frames)
    layout = base.world.state.layout
    rig = base.config.rig
    records = world_records(rollout, layout, generator=generator, fov_h_deg=rig.fov_h_deg, fov_v_deg=rig.fov_v_deg,
                            seed=seed)
    if cfg.pose_env:
        m = evaluate_gated_system(lambda env: pose_env_side(spec, parts, env.config), generator, episodes=worlds, num_cameras=cfg.num_cameras, seed=seed,
                                  max_steps=cfg.max_steps, env_kind="pose", switcher_mode="occlusion",
                                  early_termination=False)
        for r, e, s in zip(records, m["per_world"]["mean_error_deg"], m["per_world"]["success_rate"]):
            r["pose_env_mean_error_deg"], r["pose_env_success_rate"] = e, s
    references = {"gt_gate": cfg.gt_gate, "sv": cfg.sv}
    for name in (n for n, wanted in references.items() if wanted):  # the same worlds, rendered again
        ref_base = make_base_env("sapien", generator, **common, **env_kwargs)
        policy = compose_system(spec, ref_base, parts, variant=name)
        per_world = tracking_metrics(deterministic_rollout(ref_base, policy, cfg.max_steps,
                                                           exclude=IMAGE_KEYS))["per_world"]
        for r, e, s in zip(records, per_world["mean_error_deg"], per_world["success_rate"]):
            r[f"{name}_mean_error_deg"], r[f"{name}_success_rate"] = e, s
    for r in records:
        r["picture"] = None
    for b, picture in _worst_pictures(rollout, layout, frames.frames, records, rig, cfg.worst, generator).items():
        path = cache / f"{generator}_s{seed}_world{b}.png"
        cv2.imwrite(str(path), picture)
        records[b]["picture"] = path.name
    tmp = record_file.with_suffix(".tmp")
    tmp.write_text(json.dumps({"settings": settings, "records": records}, indent=1))
    os.replace(tmp, record_file)  # atomic: a crash leaves no half-written batch
    return records


def _worst_sheet(records: list[dict], cache: Path, count: int, path: Path) -> Path | None:
    """The ``count`` worst worlds' pictures, stacked."""
    rows = [r for r in sorted(records, key=lambda r: -r["mean_error_deg"]) if r.get("picture")][:count]
    images = [cv2.imread(str(cache / r["picture"])) for r in rows]
    images = [i for i in images if i is not None]
    if not images:
        return None
    width = max(i.shape[1] for i in images)
    sheet = np.vstack([np.pad(i, ((0, 4), (0, width - i.shape[1]), (0, 0))) for i in images])
    cv2.imwrite(str(path), sheet)
    return path


def atlas_markdown(cfg: FindFailuresConfig, summary: dict[str, dict[str, Any]], records: list[dict],
                   wall_s: float) -> str:
    """The atlas's page: figures per generator, the worst worlds, the pictures."""
    has = lambda k: any(k in s for s in summary.values())  # noqa: E731
    head = ["generator", "worlds", "Mean Error", "Success", "p90 world", "gate recall", "gate spec.",
            *[f"recall {b}" for b in BIN_NAMES], *[f"vision err {b}" for b in BIN_NAMES]]
    if has("pose_env_mean_error_deg"):
        head += ["pose env", "rendered / pose env"]
    if has("gt_gate_mean_error_deg"):
        head += ["GT gate"]
    if has("sv_mean_error_deg"):
        head += ["SV"]
    lines = [f"# Failure atlas: {len(records)} worlds, {cfg.max_steps} steps, seed {cfg.seed}", "",
             f"`recipes/find_failures.py` {' '.join(f'{k}={v}' for k, v in _command(cfg).items())}; "
             f"{wall_s / 60:.0f} min.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, s in summary.items():
        row = [name, str(s["worlds"]), f"{s['mean_error_deg']:.2f}", f"{s['success_rate']:.3f}",
               f"{s['p90_world_error_deg']:.2f}", f"{s['gate_recall']:.3f}", f"{s['gate_specificity']:.3f}",
               *[f"{s.get(f'gate_recall_{b}', float('nan')):.2f}" for b in BIN_NAMES],
               *[f"{s.get(f'vision_error_deg_{b}', float('nan')):.1f}" for b in BIN_NAMES]]
        if has("pose_env_mean_error_deg"):
            row += [f"{s.get('pose_env_mean_error_deg', float('nan')):.2f}",
                    f"{s.get('rendered_over_pose_env', float('nan')):.2f}x"]
        if has("gt_gate_mean_error_deg"):
            row += [f"{s.get('gt_gate_mean_error_deg', float('nan')):.2f}"]
        if has("sv_mean_error_deg"):
            row += [f"{s.get('sv_mean_error_deg', float('nan')):.2f} / {s.get('sv_success_rate', float('nan')):.3f}"]
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "Recall by visible share: the gate's recall on camera-steps where that share of the person's body "
              "is in view and not hidden (10 points up the body); vision err: the vision side's Mean Error on such "
              "camera-steps.", "", "## Worst worlds", "",
              "| generator | world | Mean Error | Success | gate recall | pose env | picture |", "|---|---|---|---|---|---|---|"]
    for r in sorted(records, key=lambda r: -r["mean_error_deg"])[:max(cfg.worst, 10)]:
        recall = r["gate_hits"] / r["gate_seeing"] if r["gate_seeing"] else float("nan")
        lines.append(f"| {r['generator']} | {r['world']} (seed {r['seed']}) | {r['mean_error_deg']:.2f} | "
                     f"{r['success_rate']:.3f} | {recall:.2f} | {r.get('pose_env_mean_error_deg', float('nan')):.2f} "
                     f"| {r.get('picture') or ''} |")
    lines += ["", "![factor curves](factor_curves.png)", "", "![factor histograms](factor_histograms.png)", "",
              "![rendered vs pose env](gap.png)", "", "![worst worlds](worst_worlds.png)", ""]
    return "\n".join(lines)


def _command(cfg: FindFailuresConfig) -> dict[str, Any]:
    keep = ("worlds", "max_steps", "seed", "num_cameras", "scenario", "gt_gate", "sv", "pose_env")
    return {k: v for k, v in asdict(cfg).items() if k in keep and v is not None}


def find_failures(cfg: FindFailuresConfig) -> dict[str, Any]:
    """Runs every batch (cached), then writes the atlas; returns the summary."""
    configure_cpu(cfg.num_threads)
    start = time.time()
    out = Path(cfg.output_dir)
    cache = out / "runs"
    cache.mkdir(parents=True, exist_ok=True)
    generators = register_variants(cfg.scenario, cfg.perturb) if cfg.scenario else list(cfg.generators)
    per_generator = max(1, cfg.worlds // len(generators))
    batches = [(g, cfg.seed + i, min(cfg.batch_worlds, per_generator - i * cfg.batch_worlds))
               for g in generators for i in range((per_generator + cfg.batch_worlds - 1) // cfg.batch_worlds)]
    records: list[dict[str, Any]] = []
    bar = tqdm(batches, unit="batch", disable=not cfg.progress, desc="find_failures")
    for g, seed, worlds in bar:
        bar.set_postfix_str(f"{g} seed {seed}")
        records.extend(run_batch(cfg, g, seed, worlds, cache))
    summary = summarize(records)
    (out / "summary.json").write_text(json.dumps({"settings": asdict(cfg), "summary": summary}, indent=2))
    write_records_csv(records, out / "records.csv")
    plot_factor_curves(records, out / "factor_curves.png", title=f"{len(records)} worlds")
    plot_factor_histograms(records, out / "factor_histograms.png")
    if cfg.pose_env:
        plot_gap(records, out / "gap.png")
    _worst_sheet(records, cache, cfg.worst, out / "worst_worlds.png")
    (out / "atlas.md").write_text(atlas_markdown(cfg, summary, records, time.time() - start))
    print(f"wrote {out / 'atlas.md'} ({len(records)} worlds in {time.time() - start:.0f} s)")
    for name, s in summary.items():
        print(f"  {name:<28} {s['mean_error_deg']:6.2f} deg  success {s['success_rate']:.3f}  "
              f"gate {s['gate_recall']:.2f}/{s['gate_specificity']:.2f}")
    return summary


def find_failures_config(cfg: Any = None) -> FindFailuresConfig:
    """Validated :class:`FindFailuresConfig` from a Hydra config or a dict (unknown keys are errors)."""
    return merge_settings(FindFailuresConfig, cfg)


@hydra_recipe("find_failures", schema=find_failures_config)
def main(cfg: FindFailuresConfig) -> None:
    find_failures(cfg)


if __name__ == "__main__":
    main()

"""Train a crop switcher for the shipped vision system, by BCE on the camera-steps the full system visits.

The switcher reads psi (the vision controller's features, as the paper's switcher) and a centred crop of
each camera's view at ``collect.crop_zoom`` times the pixels (``pamc_torchrl.modules.switchers.CropSwitcher``);
the vision controller and the pose controller are not changed. Steps (``pamc_torchrl.training.switcher_training``):

1. collect ``collect.worlds`` training episodes (``collect.scenario``, seeds from ``seed``) and
   ``collect.validation_worlds`` per validation map (seed 1000000), the shipped full system driving;
2. fit the switcher (balanced BCE), choosing the epoch on the validation camera-steps;
3. export ``export_path`` with a ``.yaml`` beside it (command, commit, budget, figures); with
   ``combine_with_own=mean`` the file is an ensemble of the vision file's own switcher and the crop switcher,
   and ``combine_with=[files]`` adds those files' crop switchers to it (between the two);
   ``own_member=false`` leaves the own switcher out (``combine_with``'s switchers and this run's alone);
   ``export_threshold=`` sets the exported file's threshold (the epoch is chosen at 0.5).

    .venv/bin/python recipes/train_switcher.py                          # defaults: recipes/conf/train_switcher.yaml
    .venv/bin/python recipes/train_switcher.py collect.worlds=16 fit.epochs=2 output_dir=runs/sw_small \
        export_path=runs/sw_small/crop_switcher.pt                       # a small run
    .venv/bin/python recipes/train_switcher.py ... combine_with_own=mean \
        combine_with=[runs/round2/crop_switcher.pt]   # an ensemble of three (another run's crop switcher)
    .venv/bin/python recipes/evaluate.py policy=ours env=sapien scenario=square seed=1000000 \
        early_termination=false switcher_checkpoint=checkpoints/crop_switcher.pt   # evaluate it

An interrupted run continues where it stopped when started again with the same settings: data chunks and
the epoch checkpoint in ``output_dir`` are kept (a kept chunk of other worlds, another ``seed`` or episode
length, is refused). ``data_dir=`` another run's ``data`` folder and
``init_checkpoint=`` a crop-switcher file refit on camera-steps already collected (nothing is rendered
again when every chunk is there), e.g. with ``fit.sliver_weight`` (hidden camera-steps on which a few of the
person's pixels show weigh more) or ``fit.false_seeing_weight`` (fully hidden camera-steps the driving
switcher called seeing weigh more) or ``fit.fraction_weight`` (the switcher also regresses how much of the
person shows, an auxiliary target). ``collect.rounds=R`` adds DAgger rounds: round ``r > 0`` is driven by
the crop switcher fitted so far, or with ``collect.dagger_driver=exported`` by what the run exports (with
``combine_with_own``, the ensemble), so that the switcher learns on the states the deployed one leads to.

``model=mask collect.views=true`` fits a :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` instead: the
chunks also keep each camera-step's full view and the person's mask, and the switcher learns the mask and
counts the person's pixels against the label's line. Exported alone it is the shipped switcher
(``checkpoints/switcher.yaml`` has its command); it also joins an exported ensemble like a crop switcher:

    .venv/bin/python recipes/train_switcher.py model=mask collect.views=true fit.subsample=0.5 \
        combine_with_own=mean combine_with=[checkpoints/members/mask_switcher.pt] output_dir=runs/mask
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, replace
from pathlib import Path

import torch
import yaml
from tqdm import tqdm

from pamc_torchrl.evaluation.metrics import switcher_scores
from pamc_torchrl.evaluation.protocol import VALIDATION_SEED
from pamc_torchrl.modules import VisionController
from pamc_torchrl.modules.switchers import CropSwitcher, EnsembleSwitcher, MaskSwitcher
from pamc_torchrl.modules.systems import freeze
from pamc_torchrl.runtime import configure_cpu
from pamc_torchrl.training.checkpoint import (
    file_sha256,
    load_pose_controller,
    load_switcher,
    load_vision_system,
    save_switcher,
)
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.training.plots import save_figure
from pamc_torchrl.evaluation.rollouts import make_base_env
from pamc_torchrl.training.schedule import provenance
from pamc_torchrl.training.system import SYSTEM_FILE, StillViewGateSpec, SystemParts, compose_system, load_system_spec
from pamc_torchrl.training.switcher_training import (
    TrainSwitcherConfig,
    collect_switcher_data,
    fit_switcher,
    load_switcher_data,
    score_switcher,
    train_switcher_config,
)


def plot_history(history: list[dict], png: Path) -> Path:
    """Loss and validation recall / specificity per epoch."""
    import matplotlib.pyplot as plt

    fig, (ax_loss, ax_val) = plt.subplots(1, 2, figsize=(10, 3.6))
    epochs = [h["epoch"] + 1 for h in history]
    ax_loss.plot(epochs, [h["loss"] for h in history], marker="o")
    ax_loss.set(xlabel="epoch", ylabel="balanced BCE (training)")
    for name in history[0]["validation"]:
        line, = ax_val.plot(epochs, [h["validation"][name]["specificity"] for h in history], marker="o",
                            label=f"{name} specificity")
        ax_val.plot(epochs, [h["validation"][name]["recall"] for h in history], ls="--", color=line.get_color())
    ax_val.set(xlabel="epoch", ylabel="validation (solid: specificity, dashed: recall)", ylim=(0.0, 1.02))
    ax_val.legend(fontsize=7, loc="lower right")
    return save_figure(fig, "crop switcher", png)


def initial_switcher(cfg: TrainSwitcherConfig, vision: VisionController) -> CropSwitcher | MaskSwitcher:
    """A fresh switcher of the configured model and architecture, or ``cfg.init_checkpoint``'s (trainable)."""
    if cfg.model == "mask":
        return MaskSwitcher(image_size=tuple(vision.config.image_size), channels=tuple(cfg.mask_channels))
    if cfg.init_checkpoint is None:
        return CropSwitcher(feature_size=vision.config.hidden_size if cfg.use_psi else 0,
                            crop_zoom=cfg.collect.crop_zoom, image_size=tuple(vision.config.image_size),
                            crop_feature_size=cfg.crop_feature_size, hidden_sizes=tuple(cfg.hidden_sizes),
                            fraction_head=cfg.fit.fraction_weight > 0)
    switcher, _ = load_switcher(cfg.init_checkpoint, vision_checkpoint=cfg.vision_checkpoint)
    if not isinstance(switcher, CropSwitcher):
        raise ValueError(f"init_checkpoint={cfg.init_checkpoint!r} holds a {type(switcher).__name__}; "
                         "a CropSwitcher file is needed (combine_with_own=null exports the crop switcher alone)")
    if cfg.fit.fraction_weight > 0 and not switcher.fraction_head:
        raise ValueError(f"fit.fraction_weight={cfg.fit.fraction_weight} needs a fraction head; "
                         f"init_checkpoint={cfg.init_checkpoint!r} has none (start from a fresh switcher)")
    if switcher.crop_zoom != cfg.collect.crop_zoom:
        raise ValueError(f"init_checkpoint={cfg.init_checkpoint!r} reads crops at zoom {switcher.crop_zoom}, "
                         f"collect.crop_zoom={cfg.collect.crop_zoom}")
    return switcher.train()


def learned_members(path: str, vision_checkpoint: str, crop_zoom: float | None = None) -> list[CropSwitcher | MaskSwitcher]:
    """The learned switchers of a switcher file that ``combine_with`` joins (the file itself, or an ensemble's
    crop and mask members), frozen; a vision file's own switcher in it is left out (it joins through
    ``combine_with_own``).

    Raises:
        ValueError: the file holds no crop or mask switcher, or a crop member reads crops at another zoom
            than ``crop_zoom`` (when given: the env renders one crop for every member).
        CheckpointError: the file is not a switcher of ``vision_checkpoint``'s psi, or reads views of another
            size than its images.
    """
    switcher, _ = load_switcher(path, vision_checkpoint=vision_checkpoint)
    members = list(switcher.members) if isinstance(switcher, EnsembleSwitcher) else [switcher]
    learned = [m for m in members if isinstance(m, (CropSwitcher, MaskSwitcher))]
    if not learned:
        raise ValueError(f"combine_with: {path!r} holds a {type(switcher).__name__} with no CropSwitcher or "
                         "MaskSwitcher (the vision file's own switcher joins through combine_with_own)")
    other = sorted({m.crop_zoom for m in learned if isinstance(m, CropSwitcher) and m.crop_zoom != crop_zoom}) \
        if crop_zoom is not None else []
    if other:
        raise ValueError(f"combine_with: {path!r} reads crops at zoom {other}, collect.crop_zoom={crop_zoom}")
    return [freeze(m) for m in learned]


def run(cfg: TrainSwitcherConfig) -> dict:
    """The whole recipe; returns the summary written beside the export."""
    configure_cpu(cfg.num_threads)
    torch.manual_seed(cfg.seed)
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    data_root = Path(cfg.data_dir) if cfg.data_dir is not None else out / "data"
    c = cfg.collect
    vision, own_switcher, vision_data = load_vision_system(cfg.vision_checkpoint, head="own")
    pose, _ = load_pose_controller(cfg.pose_checkpoint)
    freeze(pose)
    freeze(vision)
    env_settings = dict(vision_data.get("config", {}).get("env", {}))
    render = {"resolution": tuple(vision.config.image_size), "shader": env_settings.get("shader", "minimal"),
              "shadows": bool(env_settings.get("shadows", False)), "crop_zoom": c.crop_zoom,
              "target_mask": c.views, "early_termination": False}

    joined = [m for path in cfg.combine_with for m in learned_members(path, cfg.vision_checkpoint, c.crop_zoom)]

    def exported(switcher):
        """What the run exports: the crop switcher, or its ensemble with the vision file's own switcher
        (and ``combine_with``'s crop switchers)."""
        if cfg.combine_with_own is None:
            return switcher
        own = [own_switcher] if cfg.own_member else []
        return EnsembleSwitcher([*own, *joined, switcher], reduce=cfg.combine_with_own).eval()

    # the shipped system's memory and gates drive, with this run's switcher
    shipped = load_system_spec(Path(__file__).resolve().parents[1] / SYSTEM_FILE)
    driving = replace(shipped, gates=replace(shipped.gates, still_view=(shipped.gates.still_view or StillViewGateSpec())
                                             if c.still_view else None))

    def driver(switcher):
        def drive(env):
            return compose_system(driving, env, SystemParts(vision, switcher, pose, render))
        return drive

    def collect(name: str, scenario: str, worlds: int, seed: int, num_envs: int, drive) -> list[Path]:
        bar = tqdm(total=math.ceil(worlds / num_envs), desc=f"collect {name}", unit="chunk", disable=not cfg.progress)

        def make_env(s: int, n: int):
            return make_base_env("sapien", scenario, num_envs=n, num_cameras=c.num_cameras, max_steps=c.max_steps,
                                 seed=s, **render)

        def progress(done: int, total: int) -> None:
            bar.n = done
            bar.refresh()

        paths = collect_switcher_data(data_root / name, make_env=make_env, make_policy=drive, worlds=worlds,
                                      num_envs=num_envs, seed=seed, max_steps=c.max_steps, every=c.every,
                                      views=c.views, progress=progress)
        bar.close()
        return paths

    timings = {"collect_s": 0.0, "fit_s": 0.0}
    start = time.perf_counter()
    val_paths = {s: collect(f"val_{s}", s, c.validation_worlds, VALIDATION_SEED, c.validation_worlds,
                            driver(own_switcher)) for s in c.validation_scenarios}
    validation = {s: load_switcher_data(p, views=c.views) for s, p in val_paths.items()}
    timings["collect_s"] += time.perf_counter() - start

    switcher = initial_switcher(cfg, vision)
    train_paths: list[Path] = []
    for r in range(c.rounds):
        # round 0: the shipped system drives; later rounds: the switcher fitted so far (DAgger for the switcher)
        start = time.perf_counter()
        drives = own_switcher if r == 0 else freeze(switcher if c.dagger_driver == "fitted" else exported(switcher))
        train_paths += collect(f"train_round{r}" if r else "train", c.scenario, c.worlds, cfg.seed + r * c.worlds,
                               c.num_envs, driver(drives))
        train = load_switcher_data(train_paths, views=c.views)
        timings["collect_s"] += time.perf_counter() - start
        for p in switcher.parameters():
            p.requires_grad_(True)
        batches = math.ceil(math.ceil(cfg.fit.subsample * len(train["visible"])) / cfg.fit.batch_size)
        bar = tqdm(total=batches * cfg.fit.epochs, desc=f"fit round {r}", unit="batch", disable=not cfg.progress)

        def on_batch(b: int, loss: float) -> None:
            bar.update(1)
            bar.set_postfix(loss=f"{loss:.3f}", refresh=False)

        start = time.perf_counter()
        result = fit_switcher(switcher, train, validation, epochs=(r + 1) * cfg.fit.epochs,
                              batch_size=cfg.fit.batch_size, lr=cfg.fit.lr, seed=cfg.seed,
                              checkpoint=out / "epoch_checkpoint.pt", flip=cfg.fit.flip,
                              sliver_weight=cfg.fit.sliver_weight,
                              false_seeing_weight=cfg.fit.false_seeing_weight,
                              fraction_weight=cfg.fit.fraction_weight, mask_weight=cfg.fit.mask_weight,
                              count_weight=cfg.fit.count_weight, subsample=cfg.fit.subsample,
                              photometric=cfg.fit.photometric, on_batch=on_batch)
        bar.close()
        timings["fit_s"] += time.perf_counter() - start
        (out / "history.json").write_text(json.dumps(result["history"], indent=1))
        plot_history(result["history"], out / "curve.png")
    collect_s, fit_s = timings["collect_s"], timings["fit_s"]

    best = result["history"][result["best_epoch"]]
    summary = {
        "budget": {"training_world_steps": c.rounds * c.worlds * c.max_steps, "training_worlds": c.rounds * c.worlds,
                   "rounds": c.rounds,
                   "training_camera_steps_kept": int(len(train["visible"])),
                   "validation_worlds_per_map": c.validation_worlds, "collect_s": round(collect_s, 1),
                   "fit_s": round(fit_s, 1),  # this invocation's (a continued run skips what is kept)
                   "fit_s_all_epochs": round(sum(h["seconds"] for h in result["history"]), 1)},
        "best_epoch": result["best_epoch"] + 1,
        "validation_camera_steps": {s: _rounded(m) for s, m in best["validation"].items()},
        "own_switcher_validation": {s: _own_scores(d) for s, d in validation.items()},
    }
    final, what = exported(switcher), f"{cfg.model} switcher"
    if cfg.combine_with_own is not None:
        joins = f", the {len(joined)} learned switcher(s) of {', '.join(cfg.combine_with)}" if joined else ""
        if cfg.own_member:
            what = f"ensemble ({cfg.combine_with_own} of the vision file's own switcher{joins} and the {cfg.model} switcher)"
        else:
            what = f"ensemble ({cfg.combine_with_own} of{joins.removeprefix(',')} and the {cfg.model} switcher)"
        if joined:
            summary["combined_with"] = [{"file": p, "sha256": file_sha256(p)} for p in cfg.combine_with]
    if cfg.export_threshold is not None:  # the export's alone: the epoch was chosen at the default
        final.threshold = cfg.export_threshold
        what += f" with threshold {cfg.export_threshold}"
    if final is not switcher or cfg.export_threshold is not None:
        summary["exported_validation_camera_steps"] = {s: _rounded(score_switcher(final, d))
                                                       for s, d in validation.items()}
    vision_sha = file_sha256(cfg.vision_checkpoint)
    export = Path(cfg.export_path)
    save_switcher(export, final, vision_sha256=vision_sha, config=asdict(cfg), summary=summary)
    manifest = {"what": f"{what} (recipes/train_switcher.py) for the vision system with SHA-256 {vision_sha}",
                **provenance(), "seed": cfg.seed, "settings": asdict(cfg), "summary": summary}
    export.with_suffix(".yaml").write_text(yaml.safe_dump(manifest, sort_keys=False, width=110))
    print(json.dumps(summary, indent=1))
    print(f"wrote {export} (and {export.with_suffix('.yaml')})")
    return summary


def _rounded(scores: dict) -> dict:
    """Scores with their floats to 4 places, for the yaml."""
    return {k: round(v, 4) if isinstance(v, float) else v for k, v in scores.items()}


def _own_scores(data: dict) -> dict:
    """What the vision system's own switcher scored on the same camera-steps (recorded while it drove)."""
    scores = switcher_scores(data["own_label"], data["visible"])
    return {"recall": round(float(scores["switcher_recall"]), 4),
            "specificity": round(float(scores["switcher_specificity"]), 4)}


@hydra_recipe("train_switcher", schema=train_switcher_config)
def main(cfg: TrainSwitcherConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()

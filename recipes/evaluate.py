"""Evaluate a camera-network policy: the paper's Mean Error and Success Rate, per camera and controller.

Every policy here is the phase-1 gated system: at each reset a random switcher makes 1..N-1
cameras blind; the seeing cameras follow the VirtualTracker and the blind ones are driven by
``policy``:

* ``pose``: the trained pose controller (``checkpoint=``, default the shipped
  ``checkpoints/pose_controller.pt``), deterministic (argmax);
* ``oracle``: the VirtualTracker as well (ground truth; the upper bound);
* ``hold_still``: keep still; ``random``: uniformly random actions;
* ``triangulation``: the classical baseline (least-squares intersection of the seeing cameras'
  pointing rays, then the greedy action toward that point).

``policy=tld|csrt|kcf|mil`` (``env=sapien``) are the paper's two-stage baselines instead: an OpenCV
tracker per camera (started from the first frame's ground-truth box, never re-initialised) and a
heuristic controller drive every camera (``pamc_torchrl.modules.two_stage``; DaSiamRPN needs ONNX
weights that cannot be downloaded here).

``policy=ours|sv|gt_gate`` (``env=sapien``) are the phase-2 systems of a system file (``system=``, default
the shipped ``checkpoints/system.yaml``; ``pamc_torchrl.training.system``): ``ours`` is the system the file
describes (its switcher picks, per camera, the vision controller or the pose controller, with its gates and
memory), ``sv`` its vision controller alone on every camera, ``gt_gate`` ours with the ground-truth
visibility as the gate; ``vision_checkpoint=``, ``switcher_checkpoint=``, ``checkpoint=``, ``still_view=false``,
``pose_memory=false``... override a part of the file (``EvaluateConfig.system_spec``). ``mv`` / ``sv_p`` are
the ablations (default ``vision_checkpoint``: ``checkpoints/ablation_mv.pt`` / ``ablation_sv_p.pt``); all
report the learned switcher's accuracy against ``gt_visible``.

The blind cameras' figures (``per_controller.pose``) are the headline. Episodes run in
parallel worlds; the env and the switcher are seeded from ``seed``, so every policy sees the same
starts and the same blind cameras.

    .venv/bin/python recipes/evaluate.py policy=pose scenario=garden episodes=20 seed=0
    .venv/bin/python recipes/evaluate.py policy=triangulation scenario=urban_city num_cameras=6
    .venv/bin/python recipes/evaluate.py -m policy=pose,oracle,triangulation scenario=garden,urban_city
    .venv/bin/python recipes/evaluate.py policy=tld env=sapien scenario=urban_city episodes=4
    .venv/bin/python recipes/evaluate.py env=sapien episodes=2 record=runs/ep.rrd video=runs/ep.mp4
    .venv/bin/python recipes/evaluate.py -m policy=ours,sv env=sapien scenario=garden,urban_city episodes=20
    .venv/bin/python recipes/evaluate.py policy=ours env=sapien system=my_system.yaml still_view=false

Writes ``<output_dir>/metrics.json`` and prints a table; with ``record=PATH.rrd`` / ``video=PATH.mp4``
also the first episode (world 0) as a rerun recording / camera-mosaic MP4 (``pamc_torchrl.viz``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import (HoldStill, LastSeenMemory, PoseController, RandomActions, TriangulationController,
                                  VirtualTracker, make_pose_actor)
from pamc_torchrl.evaluation.runners import evaluate_gated_system
from pamc_torchrl.evaluation.runners import evaluate_two_stage as evaluate_two_stage_runner
from pamc_torchrl.modules.two_stage import TRACKER_NAMES
from pamc_torchrl.training import evaluate_config, load_pose_controller
from pamc_torchrl.training.config import MEMORY_SYSTEMS, EvaluateConfig, to_dict
from pamc_torchrl.viz import fixed_map_layout, write_episode
from pamc_torchrl.training.phase2 import POLICIES as VISION_POLICIES, evaluate_system
from pamc_torchrl.runtime import configure_cpu
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.validation import InvalidValueError, check_choice

POLICIES: tuple[str, ...] = ("pose", "oracle", "hold_still", "random", "triangulation")
TWO_STAGE_POLICIES: tuple[str, ...] = TRACKER_NAMES
"""Two-stage baselines (``env=sapien`` only): an OpenCV tracker per camera + the heuristic controller
of :mod:`pamc_torchrl.modules.two_stage` drive *every* camera (no gate, no pose controller)."""
ALL_POLICIES: tuple[str, ...] = (*POLICIES, *VISION_POLICIES, *TWO_STAGE_POLICIES)
"""Every ``policy=`` this recipe evaluates (``recipes/make_table.py`` reads it)."""
RANDOM_POLICY_SEED_OFFSET = 2
"""The random policy's generator is seeded with ``seed + 2`` (env: ``seed``, switcher: ``seed + 1``)."""


def pose_side_factory(cfg: EvaluateConfig):
    """What drives the blind cameras, as a function of the env (with ``pose_memory``, wrapped in LastSeenMemory)."""
    side = _pose_side_factory(cfg)
    if not cfg.pose_memory:
        return side

    def with_memory(env):
        inner = side(env)
        return LastSeenMemory.from_env(env, make_pose_actor(inner) if isinstance(inner, PoseController) else inner,
                                       start_at_aim=cfg.memory_start_at_aim,
                                       track_prior_weight=cfg.memory_track_prior_weight or 0.0,
                                       zoom_is_minimum_range=bool(cfg.memory_zoom_is_minimum_range))

    return with_memory


def _pose_side_factory(cfg: EvaluateConfig):
    if cfg.policy == "pose":
        controller, _ = load_pose_controller(cfg.pose_checkpoint(), map_location=cfg.device)
        controller.to(cfg.device)
        return lambda env: controller
    if cfg.policy == "oracle":
        return lambda env: VirtualTracker.from_env(env, out_keys=[keys.POSE_ACTION])
    if cfg.policy == "hold_still":
        return lambda env: HoldStill()
    if cfg.policy == "random":
        return lambda env: RandomActions(seed=cfg.seed + RANDOM_POLICY_SEED_OFFSET)
    if cfg.policy == "triangulation":
        return TriangulationController.from_env
    raise ValueError(f"policy={cfg.policy!r} is not an evaluable policy; valid policies: {POLICIES}")


def format_table(result: dict[str, Any]) -> str:
    """Plain-text table: all cameras, blind (pose side), seeing (vision side), then per camera."""
    s = result["settings"]
    lines = [f"policy={s['policy']}  env={s['env']}  scenario={s['scenario']}  cameras={s['num_cameras']}  "
             f"episodes={s['episodes']}  seed={s['seed']}",
             f"{'cameras':<28}{'Mean Error (deg)':>18}{'Success Rate':>14}{'share':>8}"]
    lines.append(f"{'all':<28}{result['mean_error_deg']:>18.2f}{result['success_rate']:>14.3f}{1.0:>8.2f}")
    labels = {"pose": f"blind ({s['policy']})", "vision": "seeing (VirtualTracker)"}
    if s["policy"] in VISION_POLICIES:
        labels = {"pose": "pose controller (switcher: 0)", "vision": "vision controller"}
    for name in ("pose", "vision"):
        m = result["per_controller"].get(name)
        if m:
            lines.append(f"{labels[name]:<28}{m['mean_error_deg']:>18.2f}{m['success_rate']:>14.3f}"
                         f"{m['fraction_of_steps']:>8.2f}")
    for k, m in result.get("blind_by_seeing", {}).items():
        lines.append(f"{'  blind, ' + k + ' seeing':<28}{m['mean_error_deg']:>18.2f}{m['success_rate']:>14.3f}")
    per_cam = result["per_camera"]
    for i, (e, r) in enumerate(zip(per_cam["mean_error_deg"], per_cam["success_rate"])):
        lines.append(f"{'  camera_' + str(i):<28}{e:>18.2f}{r:>14.3f}")
    if "switcher" in result:
        sw = result["switcher"]
        lines.append(f"switcher vs gt_visible: accuracy {sw['switcher_accuracy']:.3f}  recall {sw['switcher_recall']:.3f}"
                     f"  specificity {sw['switcher_specificity']:.3f}  (visible {sw['visible_fraction']:.3f})")
        if "switcher_sliver_seeing" in sw:
            lines.append(f"  hidden steps: fully hidden called hidden {sw['switcher_specificity_fully_hidden']:.3f}; "
                         f"slivers (a few pixels in view, {sw['sliver_share']:.3f} of the hidden) called seeing "
                         f"{sw['switcher_sliver_seeing']:.3f}")
    if "gate" in result:
        gate = result["gate"]
        lines.append(f"labels that drove the cameras: recall {gate['gate_recall']:.3f}  "
                     f"specificity {gate['gate_specificity']:.3f}"
                     + (f" (fully hidden {gate['gate_specificity_fully_hidden']:.3f})"
                        if "gate_specificity_fully_hidden" in gate else ""))
    return "\n".join(lines)


def write_first_episode(cfg: EvaluateConfig, rollout, result: dict[str, Any]) -> dict[str, Any]:
    """The ``record=`` / ``video=`` artefacts of world 0's episode (a fixed map's world is drawn too)."""
    layout = fixed_map_layout(cfg.scenario, cfg.num_cameras)
    if layout is None:
        print(f"note: {cfg.scenario} is re-drawn at every reset; the recording shows the cameras and the target "
              "but not the obstacles")
    description = (f"`recipes/evaluate.py` policy={cfg.policy} env={cfg.env} scenario={cfg.scenario} seed={cfg.seed}, "
                   + ("world 0: the learned switcher picks vision (red) or pose (blue) per camera.  \nAll worlds: "
                      if cfg.policy in VISION_POLICIES else
                      f"world 0: blind cameras follow `{cfg.policy}`, the others the VirtualTracker.  \nAll worlds: ")
                   + f"Mean Error {result['mean_error_deg']:.2f} deg, Success Rate {result['success_rate']:.3f}.")
    artefacts = write_episode(rollout, layout=layout, rrd_path=cfg.record, mp4_path=cfg.video, description=description,
                              title=f"{cfg.scenario} - {cfg.policy} ({cfg.env} env)")
    for name, info in artefacts.items():
        print(f"wrote {info['path']} ({info['mb']:.1f} MB, {info['frames']} steps)"
              + (f"; open it with: rerun {info['path']}" if name == "recording" else ""))
    return artefacts


def evaluate_two_stage(cfg: EvaluateConfig) -> dict[str, Any]:
    """``policy=tld|csrt|kcf|mil``: the two-stage baseline on every camera of ``episodes`` SAPIEN worlds.

    Each camera's tracker starts from the ground-truth box of the first frame (the person's
    segmentation box) and is never re-initialised; the worlds and starts are those of any other
    policy with the same ``seed``. ``metrics.json`` has the same fields (``per_controller`` is
    empty: there is no gate) plus ``two_stage``: the tracker's counters.
    """
    if cfg.env != "sapien":
        raise InvalidValueError(f"policy={cfg.policy} reads camera images: run it with env=sapien (got env={cfg.env})")
    configure_cpu(cfg.num_threads)
    metrics, rollout = evaluate_two_stage_runner(cfg.policy, cfg.scenario, episodes=cfg.episodes,
                                                 num_cameras=cfg.num_cameras, seed=cfg.seed, max_steps=cfg.max_steps,
                                                 device=cfg.device, return_rollout=True,
                                                 early_termination=cfg.early_termination)
    result = {
        "mean_error_deg": metrics["mean_error_deg"],
        "success_rate": metrics["success_rate"],
        "blind_cameras": None,
        "per_camera": metrics["per_camera"],
        "per_controller": {},
        "camera_steps": metrics["camera_steps"],
        "per_world": metrics["per_world"],
        "two_stage": metrics["two_stage"],
        "settings": to_dict(cfg),
    }
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    if cfg.record is not None or cfg.video is not None:
        result["artefacts"] = write_first_episode(cfg, rollout, result)
    (out / "metrics.json").write_text(json.dumps(result, indent=2))
    print(format_table(result))
    print(f"tracker: {result['two_stage']}")
    print(f"wrote {out / 'metrics.json'}")
    return result


def evaluate(cfg: EvaluateConfig) -> dict[str, Any]:
    """Runs the evaluation, writes ``metrics.json``, prints the table; returns the result."""
    check_choice("policy", cfg.policy, ALL_POLICIES)
    if cfg.pose_memory is True and cfg.policy not in (*POLICIES, *MEMORY_SYSTEMS):
        raise InvalidValueError(f"pose_memory=true wraps the pose side; policy={cfg.policy} has none (allowed with: "
                                f"{', '.join((*POLICIES, *MEMORY_SYSTEMS))})")
    if cfg.switcher_threshold is not None and cfg.policy not in VISION_POLICIES:
        raise InvalidValueError(f"switcher_threshold={cfg.switcher_threshold} sets the learned switcher's threshold; "
                                f"policy={cfg.policy} has none (allowed with: {', '.join(VISION_POLICIES)})")
    if cfg.policy in TWO_STAGE_POLICIES:
        return evaluate_two_stage(cfg)
    configure_cpu(cfg.num_threads)
    recording = cfg.record is not None or cfg.video is not None
    if cfg.policy in VISION_POLICIES and cfg.env != "sapien":
        raise InvalidValueError(f"policy={cfg.policy} reads camera images: run it with env=sapien (got env={cfg.env})")
    spec = None
    if cfg.policy in VISION_POLICIES:
        spec = cfg.system_spec()
        metrics = evaluate_system(cfg.policy, spec, cfg.scenario, episodes=cfg.episodes, seed=cfg.seed,
                                  max_steps=cfg.max_steps, num_cameras=cfg.num_cameras, device=cfg.device,
                                  return_rollout=recording, early_termination=cfg.early_termination)
    else:
        metrics = evaluate_gated_system(
            pose_side_factory(cfg), cfg.scenario, episodes=cfg.episodes, num_cameras=cfg.num_cameras, seed=cfg.seed,
            max_steps=cfg.max_steps, env_kind=cfg.env, switcher_mode=cfg.switcher.mode,
            min_blind=cfg.switcher.min_blind, max_blind=cfg.switcher.max_blind, device=cfg.device,
            return_rollout=recording, early_termination=cfg.early_termination,
        )
    rollout = None
    if recording:
        metrics, rollout = metrics
    result = {
        "mean_error_deg": metrics["mean_error_deg"],
        "success_rate": metrics["success_rate"],
        "blind_cameras": metrics["per_controller"].get("pose"),
        "per_camera": metrics["per_camera"],
        "per_controller": metrics["per_controller"],
        "camera_steps": metrics["camera_steps"],
        "per_world": metrics["per_world"],
        "settings": to_dict(cfg),
    }
    if "blind_by_seeing" in metrics:  # phase-1 runs: blind cameras by how many cameras see
        result["blind_by_seeing"] = {str(k): v for k, v in metrics["blind_by_seeing"].items()}
    if cfg.policy in VISION_POLICIES:
        result["switcher"] = {k: v for k, v in metrics.items()  # switcher_scores' figures (slivers too on SAPIEN)
                              if k.startswith("switcher_") or k in ("visible_fraction", "sliver_share")}
        result["switcher_file"] = spec.switcher_description()
        result["system"] = spec.to_dict()  # the parts and settings that ran (the system file with the overrides)
        if "gate_specificity" in metrics:  # ours: the labels that drove the cameras (after the gates)
            result["gate"] = {k: v for k, v in metrics.items() if k.startswith("gate_")}
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    if rollout is not None:
        result["artefacts"] = write_first_episode(cfg, rollout, result)
    (out / "metrics.json").write_text(json.dumps(result, indent=2))
    print(format_table(result))
    print(f"wrote {out / 'metrics.json'}")
    return result


@hydra_recipe("evaluate", schema=evaluate_config)
def main(cfg) -> None:
    evaluate(cfg)


if __name__ == "__main__":
    main()

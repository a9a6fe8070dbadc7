"""`make demo`: the shipped camera-network system on the held-out garden map, one episode, rendered by SAPIEN.

Which system runs (``system=auto`` picks the first whose files exist):

1. ``full``: the paper's system as its system file names it (``system_file``, default the shipped
   ``checkpoints/system.yaml``, built by :func:`pamc_torchrl.load_system`'s parts): the trained vision controller,
   the shipped switcher (two mask switchers that count the person's pixels in the camera's view, "visible" when
   both say so, then StillViewGate) and the shipped pose controller with LastSeenMemory: each camera follows
   its vision controller while the switcher says it sees the target, the pose controller otherwise.
2. ``phase1``: the phase-1 system: cameras that see the target (ground-truth visibility from
   SAPIEN's segmentation, standing in for the learned switcher) follow the VirtualTracker
   (ground truth, standing in for the vision controller), the others the shipped pose controller.
3. ``oracle``: the VirtualTracker drives every camera (the ground-truth upper bound).

It prints the paper's Mean Error / Success Rate table and writes, under ``output_dir``
(default ``outputs/demo/<date>_<time>/``): ``demo_<map>.rrd`` (rerun recording: 3D world,
frustums, camera images, acting controller, errors; open it with ``rerun PATH``),
``demo_<map>.mp4`` (camera mosaic with overlays and a top-down map) and ``metrics.json``.

    .venv/bin/python recipes/demo.py                                  # what `make demo` runs
    .venv/bin/python recipes/demo.py scenario=urban_city system=phase1
    .venv/bin/python recipes/demo.py max_steps=20 resolution=48       # a quick look
"""

from __future__ import annotations

import json
import time
import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig
from tensordict import TensorDictBase
from tensordict.nn import InteractionType, TensorDictModuleBase, set_interaction_type

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation import tracking_metrics
from pamc_torchrl.modules import GroundTruthSwitcher, SwitchGatedPolicy, VirtualTracker, make_pose_actor
from pamc_torchrl.evaluation import make_tracking_env
from pamc_torchrl.training import load_pose_controller
from pamc_torchrl.evaluation.rollouts import GATE_IMAGE_KEYS, rollout_without
from pamc_torchrl.viz import VideoConfig, write_episode
from pamc_torchrl.runtime import configure_cpu
from pamc_torchrl.training.checkpoint import CheckpointError, SwitcherMismatchError
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.training.config import merge_settings
from pamc_torchrl.training.system import (OWN_SWITCHER, SYSTEM_FILE, SwitcherSpec, SystemSpec, compose_system,
                                          load_system_parts, load_system_spec)
from pamc_torchrl.training.vision_config import SHADERS
from pamc_torchrl.validation import check_choice, check_int, check_positive, check_seed
from pamc_torchrl.world.maps import get_scenario

SYSTEMS: tuple[str, ...] = ("auto", "full", "phase1", "oracle")


@dataclass
class DemoConfig:
    """Settings of ``recipes/demo.py`` (values in ``recipes/conf/demo.yaml``).

    Attributes:
        system: ``auto`` (the best system whose checkpoints exist), ``full``, ``phase1`` or ``oracle``.
        scenario: map (``garden``, ``urban_city``; ``random_room`` works too).
        num_cameras: cameras in the network.
        resolution: square image size in pixels; the full system uses its vision controller's
            image size instead (it was trained on it).
        max_steps: episode length (the paper: 500).
        seed: env seed (the target's start on the route, the cameras' initial errors).
        shader: SAPIEN shader (``minimal`` is fast on a CPU; ``default`` looks nicer).
        system_file: the system file of ``full`` (its parts and settings; :mod:`pamc_torchrl.training.system`).
        vision_checkpoint: a vision-system file in place of the system file's (``None``: the file's); its own
            switcher then, unless the system file's switcher can run beside it.
        switcher_checkpoint: a switcher file in place of the system file's (``own``: the vision file's own;
            ``None``: the system file's).
        pose_checkpoint: the pose controller (``full``, ``phase1``; ``None``: the system file's).
        output_dir: where the recording, the video and ``metrics.json`` go.
        record: write the rerun recording.
        video: write the MP4.
        video_fps: frames per second of the MP4 (a step is 0.2 s: 10 fps = twice real time).
        num_threads: torch CPU threads.
        scenario_modules: modules (or ``.py`` files) that register maps and kinds, imported first.
    """

    system: str = "auto"
    scenario: str = "garden"
    num_cameras: int = 4
    resolution: int = 80
    max_steps: int = 500
    seed: int = 0
    shader: str = "minimal"
    system_file: str = SYSTEM_FILE
    vision_checkpoint: str | None = None
    switcher_checkpoint: str | None = None
    pose_checkpoint: str | None = None
    output_dir: str = "outputs/demo"
    record: bool = True
    video: bool = True
    video_fps: float = 10.0
    num_threads: int = 2
    scenario_modules: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        check_choice("system", self.system, SYSTEMS)
        get_scenario(self.scenario)
        check_int("num_cameras", self.num_cameras, minimum=2)
        check_int("resolution", self.resolution, minimum=8, hint="square images of this many pixels a side")
        check_int("max_steps", self.max_steps, minimum=1)
        check_seed("seed", self.seed, allow_none=False)
        check_choice("shader", self.shader, SHADERS)
        check_positive("video_fps", self.video_fps)
        check_int("num_threads", self.num_threads, minimum=1)


@dataclass
class DemoSystem:
    """What drives the cameras.

    Attributes:
        kind: one of :data:`SYSTEMS` except ``auto``.
        policy: the TensorDict module (writes ``("agents", "action")``).
        name: one line for the table and the recording.
        sides: table labels of the vision side and the pose side (``None``: no controller split).
    """

    kind: str
    policy: TensorDictModuleBase
    name: str
    sides: dict[str, str] | None


def system_spec(cfg: DemoConfig) -> SystemSpec | None:
    """The ``full`` system: the system file with ``vision_checkpoint`` / ``switcher_checkpoint`` / ``pose_checkpoint``
    in place of its parts (``None``: no system file and no vision file given)."""
    if Path(cfg.system_file).is_file():
        spec = load_system_spec(cfg.system_file)
    elif cfg.vision_checkpoint is not None:  # no system file: the vision file given, its own switcher, no gates
        spec = SystemSpec(vision=cfg.vision_checkpoint, pose=cfg.pose_checkpoint or "checkpoints/pose_controller.pt")
    else:
        return None
    switcher = spec.switcher
    if cfg.switcher_checkpoint is not None:
        switcher = SwitcherSpec(file=cfg.switcher_checkpoint, exposure=spec.switcher.exposure)
    return replace(spec, vision=cfg.vision_checkpoint or spec.vision, pose=cfg.pose_checkpoint or spec.pose,
                   switcher=switcher)


def _pose_file(cfg: DemoConfig, spec: SystemSpec | None) -> str:
    return cfg.pose_checkpoint or (spec.pose if spec is not None else "checkpoints/pose_controller.pt")


def resolve_system(cfg: DemoConfig) -> str:
    """The system to run: ``cfg.system``, or for ``auto`` the best one whose checkpoints exist.

    Raises:
        ValueError: unknown system.
        CheckpointError: an explicitly asked system lacks a checkpoint.
    """
    check_choice("system", cfg.system, SYSTEMS)
    spec = system_spec(cfg)
    pose_file = _pose_file(cfg, spec)
    has_vision, has_pose = spec is not None and Path(spec.vision).is_file(), Path(pose_file).is_file()
    if cfg.system == "auto":
        if has_vision and not has_pose:
            # A half-shipped state must not break `make demo`: say so and run the upper bound.
            warnings.warn(f"{spec.vision} exists but the full system also needs the pose controller "
                          f"{pose_file}, which is missing: running the VirtualTracker instead")
            return "oracle"
        return "full" if has_vision and has_pose else "phase1" if has_pose else "oracle"
    vision_file = spec.vision if spec is not None else cfg.system_file
    needed = {"full": [vision_file, pose_file], "phase1": [pose_file], "oracle": []}
    missing = [p for p in needed[cfg.system] if not Path(p).is_file()]
    if missing:
        raise CheckpointError(f"system={cfg.system} needs {missing}, which do not exist "
                                f"(train them, or run system=auto)")
    return cfg.system


def load_models(kind: str, cfg: DemoConfig) -> dict[str, Any]:
    """The trained modules a system needs (loaded before the env: the image size depends on them)."""
    models: dict[str, Any] = {}
    if kind == "phase1":
        models["pose"], _ = load_pose_controller(_pose_file(cfg, system_spec(cfg)))
    if kind == "full":
        spec = system_spec(cfg)
        try:
            parts = load_system_parts(spec)
        except SwitcherMismatchError as err:  # the system's switcher belongs to another vision file
            print(f"note: {err}; using {spec.vision}'s own switcher")
            spec = replace(spec, switcher=SwitcherSpec(file=OWN_SWITCHER))
            parts = load_system_parts(spec)
        models.update(spec=spec, parts=parts, vision=parts.vision, switcher=parts.switcher, pose=parts.pose)
    return models


def make_system(kind: str, env, models: dict[str, Any], cfg: DemoConfig) -> DemoSystem:
    """The policy of ``kind`` for ``env``."""
    if kind == "full":
        spec = models["spec"]
        policy = compose_system(spec, env, models["parts"])
        return DemoSystem(kind, policy, f"full system: {spec.describe()}",
                          {"vision": "vision controller", "pose": "pose controller"})
    if kind == "phase1":
        vision_side = VirtualTracker.from_env(env, out_keys=[keys.VISION_ACTION])
        policy = SwitchGatedPolicy(vision_side, GroundTruthSwitcher(), make_pose_actor(models["pose"]))
        return DemoSystem(kind, policy, "phase-1 system (no trained vision controller yet): VirtualTracker on the "
                          f"cameras that see the target (ground-truth visibility), pose controller "
                          f"({_pose_file(cfg, system_spec(cfg))}) on the others",
                          {"vision": "seeing: VirtualTracker", "pose": "blind: pose controller"})
    return DemoSystem(kind, VirtualTracker.from_env(env), "VirtualTracker on every camera (no trained controllers "
                      "found; ground-truth upper bound)", None)


def format_table(metrics: dict[str, Any], system: DemoSystem) -> str:
    """Mean Error / Success Rate of all cameras, per acting controller and per camera."""
    lines = [f"{'cameras':<28}{'Mean Error (deg)':>18}{'Success Rate':>14}{'share':>8}",
             f"{'all':<28}{metrics['mean_error_deg']:>18.2f}{metrics['success_rate']:>14.3f}{1.0:>8.2f}"]
    for side, label in (system.sides or {}).items():
        m = metrics.get("per_controller", {}).get(side)
        if m:
            lines.append(f"{label:<28}{m['mean_error_deg']:>18.2f}{m['success_rate']:>14.3f}"
                         f"{m['fraction_of_steps']:>8.2f}")
    per_cam = metrics["per_camera"]
    for i, (e, r) in enumerate(zip(per_cam["mean_error_deg"], per_cam["success_rate"])):
        lines.append(f"{'  camera_' + str(i):<28}{e:>18.2f}{r:>14.3f}")
    return "\n".join(lines)


def run_demo(cfg: DemoConfig) -> dict[str, Any]:
    """Runs one episode, prints the table, writes the artefacts; returns what ``metrics.json`` holds."""
    configure_cpu(cfg.num_threads)
    started = time.perf_counter()
    timings: dict[str, float] = {}
    kind = resolve_system(cfg)
    models = load_models(kind, cfg)
    resolution = (cfg.resolution, cfg.resolution)
    if "vision" in models and tuple(models["vision"].config.image_size) != resolution:
        resolution = tuple(models["vision"].config.image_size)
        print(f"note: the vision controller was trained on {resolution[0]}x{resolution[1]} images; using that size "
              f"instead of resolution={cfg.resolution}")

    start = time.perf_counter()
    from pamc_torchrl.envs import SapienTrackingEnv

    crop_zoom = models["parts"].env_kwargs.get("crop_zoom") if "parts" in models else None  # a crop switcher's
    base = SapienTrackingEnv(cfg.scenario, num_cameras=cfg.num_cameras, resolution=resolution, seed=cfg.seed,
                             shader=cfg.shader, max_steps=cfg.max_steps, crop_zoom=crop_zoom)
    system = make_system(kind, base, models, cfg)
    env = make_tracking_env(base, system.policy)
    first = env.reset()  # builds the SAPIEN scene and compiles the shaders (the slow part of start-up)
    timings["sapien_start_s"] = time.perf_counter() - start
    print(f"system: {system.name}")
    print(f"map: {cfg.scenario}  cameras: {cfg.num_cameras}  images: {resolution[0]}x{resolution[1]} "
          f"({cfg.shader} shader)  steps: {cfg.max_steps}  seed: {cfg.seed}")

    start = time.perf_counter()
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        rollout = rollout_without(env, system.policy, cfg.max_steps, GATE_IMAGE_KEYS, tensordict=first)
    timings["episode_s"] = time.perf_counter() - start
    metrics = tracking_metrics(rollout)
    if kind == "full":
        from pamc_torchrl.evaluation import switcher_accuracy

        metrics.update(switcher_accuracy(rollout, threshold=models["switcher"].threshold))
    print(format_table(metrics, system))
    if "switcher_accuracy" in metrics:
        print(f"switcher accuracy against gt_visible: {metrics['switcher_accuracy']:.3f}")

    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    description = (f"**pamc-torchrl demo** on `{cfg.scenario}`: {system.name}.  \nMean Error "
                   f"{metrics['mean_error_deg']:.2f} deg, Success Rate {metrics['success_rate']:.3f}.")
    artefacts = write_episode(
        rollout, world_config=base.config, layout=base.world.state.layout[0],
        rrd_path=out / f"demo_{cfg.scenario}.rrd" if cfg.record else None,
        mp4_path=out / f"demo_{cfg.scenario}.mp4" if cfg.video else None,
        description=description, title=f"{cfg.scenario} - {kind} system", video_config=VideoConfig(fps=cfg.video_fps))
    timings["artefacts_s"] = time.perf_counter() - start
    env.close()
    timings["total_s"] = time.perf_counter() - started

    result = {"system": kind, "system_description": system.name, **metrics, "artefacts": artefacts,
              "timings": timings, "settings": asdict(cfg)}
    (out / "metrics.json").write_text(json.dumps(result, indent=2))
    print(f"time: {timings['total_s']:.1f} s (SAPIEN start-up {timings['sapien_start_s']:.1f} s, episode "
          f"{timings['episode_s']:.1f} s, recording and video {timings['artefacts_s']:.1f} s)")
    if "recording" in artefacts:
        rec = artefacts["recording"]
        print(f"recording: {rec['path']} ({rec['mb']:.1f} MB); open it with:  rerun {rec['path']}"
              f"   (the viewer ships with rerun-sdk: .venv/bin/rerun)")
    if "video" in artefacts:
        vid = artefacts["video"]
        print(f"video: {vid['path']} ({vid['mb']:.1f} MB, {vid['frames']} frames, {vid['width']}x{vid['height']})")
    print(f"metrics: {out / 'metrics.json'}")
    return result


def demo_config(cfg: DictConfig | dict | None = None) -> DemoConfig:
    """Validated :class:`DemoConfig` from a Hydra config or a dict (unknown keys are errors)."""
    return merge_settings(DemoConfig, cfg)


@hydra_recipe("demo", schema=demo_config)
def main(cfg: DemoConfig) -> None:
    run_demo(cfg)


if __name__ == "__main__":
    main()

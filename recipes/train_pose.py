"""Phase 1 of the paper: train the pose controller on the pose env with gated A2C.

Every world has ``num_cameras`` cameras; at each reset a random switcher makes 1..N-1 of them
blind. Seeing cameras follow the VirtualTracker, blind ones the PoseController, and the A2C
loss counts only the blind cameras (``GatedA2CLoss``). Periodically the deterministic policy is
evaluated on the held-out maps (garden, urban_city) with fixed seeds.

    .venv/bin/python recipes/train_pose.py                       # defaults: recipes/conf/train_pose.yaml
    .venv/bin/python recipes/train_pose.py output_dir=runs/p1 collector.total_frames=4000000
    .venv/bin/python recipes/train_pose.py output_dir=runs/p1 resume=true   # continue a run

Writes ``<output_dir>/checkpoint.pt`` (atomically, with settings and counters),
``metrics.csv``, ``references.json`` (oracle and triangulation on the evaluation maps) and
``train_curve.png``; with ``checkpoint.export_path`` set, also the slim model file.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch
import yaml
from tqdm import tqdm

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation import evaluate_gated_system, make_base_env
from pamc_torchrl.modules import (FalseSeeingSwitcher, HoldStill, PoseController, RandomSwitcher, TriangulationController,
                                  VirtualTracker)
from pamc_torchrl.modules.policy import make_phase1_policy
from pamc_torchrl.objectives import ControllerMask, GatedA2CLoss, ImitationLoss, TargetEstimateLoss
from pamc_torchrl.training import (
    CsvLogger,
    TrainingState,
    batch_statistics,
    export_pose_controller,
    resume_training,
    save_training_checkpoint,
    train_pose_config,
)
from pamc_torchrl.training.collectors import TrackingEnvFactory, make_collector, worlds_by_time
from pamc_torchrl.training.config import TrainPoseConfig, to_dict
from pamc_torchrl.training.checkpoint import remove_stale_temp_files
from pamc_torchrl.training.interrupts import GracefulStop
from pamc_torchrl.training.schedule import provenance
from pamc_torchrl.training.plots import plot_training_curve
from pamc_torchrl.runtime import configure_cpu
from pamc_torchrl.training.cli import hydra_recipe

LOSS_FIELDS = ("loss_objective", "loss_critic", "loss_entropy", "loss_imitation", "loss_target", "target_error_rel",
               "entropy", "advantage_mean", "masked_fraction")
BATCH_FIELDS = ("reward_pose", "error_pose_deg", "in_view_pose", "reward_all", "episodes_done")
REFERENCE_SIDES = {
    "oracle": lambda env: VirtualTracker.from_env(env, out_keys=[keys.POSE_ACTION]),
    "triangulation": TriangulationController.from_env,
    "hold_still": lambda env: HoldStill(),
}


def log_fields(cfg: TrainPoseConfig) -> list[str]:
    """CSV columns: counters, losses, training-batch figures, evaluation figures per map."""
    evals = [f"eval_{m}_{k}" for m in cfg.eval.scenarios for k in ("error_pose_deg", "success_pose")]
    return ["iteration", "frames", "camera_frames", "wall_time_s", "fps", "lr", "imitation_coeff", "grad_norm",
            *LOSS_FIELDS, *BATCH_FIELDS, *evals]


def evaluate_maps(cfg: TrainPoseConfig, pose_side) -> dict[str, float]:
    """Deterministic blind-camera Mean Error / Success Rate on every evaluation map."""
    row = {}
    for scenario in cfg.eval.scenarios:
        m = evaluate_gated_system(pose_side, scenario, episodes=cfg.eval.episodes, num_cameras=cfg.eval.num_cameras,
                                  seed=cfg.eval.seed, max_steps=cfg.eval.max_steps, switcher_mode="episode",
                                  device=cfg.device, early_termination=False)  # run on after a loss, as the test maps
        row[f"eval_{scenario}_error_pose_deg"] = m["per_controller"]["pose"]["mean_error_deg"]
        row[f"eval_{scenario}_success_pose"] = m["per_controller"]["pose"]["success_rate"]
    return row


def make_phase1_switcher(cfg: TrainPoseConfig) -> RandomSwitcher | FalseSeeingSwitcher:
    """The labels of the training run: ``switcher.mode``, with false "seeing" episodes if enabled."""
    seed = cfg.seed + 1
    false_seeing = cfg.switcher.false_seeing
    if false_seeing.enabled:
        settings = {k: v for k, v in asdict(false_seeing).items() if k != "enabled"}
        return FalseSeeingSwitcher(cfg.env.num_cameras, seed=seed, **settings)
    return RandomSwitcher(cfg.env.num_cameras, mode=cfg.switcher.mode, min_blind=cfg.switcher.min_blind,
                          max_blind=cfg.switcher.max_blind, see_probability=cfg.switcher.see_probability, seed=seed)


def train(cfg: TrainPoseConfig) -> dict[str, Any]:
    """Runs (or continues) a phase-1 training; returns the final summary."""
    configure_cpu(cfg.num_threads)
    torch.manual_seed(cfg.seed)
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    checkpoint_path = out / "checkpoint.pt"
    for stale in remove_stale_temp_files(checkpoint_path):  # left by a save that was killed mid-write
        print(f"removed {stale}, the temporary file of an interrupted save")
    settings = to_dict(cfg)

    # ---- env, policy (VirtualTracker | PoseController, random switcher), loss, optimiser
    # One world, only to build the policy (rig, reward constants, cameras): the collector's
    # workers build the training envs (TrackingEnvFactory below).
    spec_env = make_base_env(cfg.env.kind, cfg.env.scenario, num_envs=1, num_cameras=cfg.env.num_cameras,
                             max_steps=cfg.env.max_steps, seed=cfg.seed, device=cfg.device)
    controller = PoseController(cfg.model).to(cfg.device)
    switcher = make_phase1_switcher(cfg)
    policy = make_phase1_policy(spec_env, controller, switcher=switcher)
    loss_fn = GatedA2CLoss(policy.pose, controller, **asdict(cfg.loss))
    # DAgger (not in the paper): the VirtualTracker's proposal is the label on the pose-driven camera-steps
    imitation = ImitationLoss(controller, only_visible=False, coeff=cfg.imitation.coeff,
                              mask=ControllerMask(loss_fn.trained_controller))
    imitation.set_keys(logits=keys.POSE_LOGITS, target=keys.VISION_ACTION)
    target_loss = TargetEstimateLoss(controller, cfg.auxiliary.target_coeff) if cfg.auxiliary.target_coeff else None
    optimizer = torch.optim.Adam(controller.parameters(), lr=cfg.optim.lr, eps=cfg.optim.eps)

    # ---- resume: weights, optimiser, counters; fresh episodes with a seed that moves on
    state = TrainingState()
    if cfg.resume:
        state, saved = resume_training(checkpoint_path, controller=controller, optimizer=optimizer)
        torch.set_rng_state(saved["generators"]["torch"])
        switcher.set_seed(cfg.seed + 1 + state.iteration)
        changed = sorted(k for k in settings if k != "resume" and settings[k] != saved["config"].get(k))
        if changed:
            warnings.warn(f"resuming {checkpoint_path} with changed settings: {changed}", stacklevel=2)
        print(f"resumed {checkpoint_path} at iteration {state.iteration}, {state.frames} frames")

    # Every worker (one with the single backend) steps env.num_envs worlds; a resumed run
    # continues with fresh episodes from a seed that moved on.
    frames_per_batch = cfg.env.num_envs * cfg.collector.rollout_steps * cfg.collector.batch_workers
    env_fn = TrackingEnvFactory(cfg.env.kind, cfg.env.scenario, policy=policy, seed=cfg.seed + state.iteration,
                                scenario_modules=cfg.scenario_modules,
                                num_threads=cfg.collector.worker_threads if cfg.collector.backend != "single" else None,
                                num_envs=cfg.env.num_envs, num_cameras=cfg.env.num_cameras,
                                max_steps=cfg.env.max_steps, device=cfg.device)
    remaining = cfg.collector.total_frames - state.frames
    total_iterations = math.ceil(cfg.collector.total_frames / frames_per_batch)
    log = CsvLogger(out / "metrics.csv", log_fields(cfg), resume_iteration=state.iteration if cfg.resume else None)
    references_path = out / "references.json"
    if not references_path.exists():
        references = {}
        for name, side in REFERENCE_SIDES.items():
            row = evaluate_maps(cfg, side)
            references[name] = {m: row[f"eval_{m}_error_pose_deg"] for m in cfg.eval.scenarios}
        references_path.write_text(json.dumps(references, indent=2))
    references = json.loads(references_path.read_text())

    def checkpoint() -> None:
        save_training_checkpoint(checkpoint_path, controller=controller, optimizer=optimizer, state=state,
                                 config=settings, generators={"torch": torch.get_rng_state()})

    last_eval = None
    if remaining > 0:
        collector = make_collector(env_fn, policy, frames_per_batch=frames_per_batch,
                                   total_frames=math.ceil(remaining / frames_per_batch) * frames_per_batch,
                                   backend=cfg.collector.backend_settings(), device=cfg.device)
        bar = tqdm(total=total_iterations, initial=state.iteration, unit="it", disable=not cfg.progress,
                   dynamic_ncols=True)
        session_start = time.perf_counter()
        session_start_wall = state.wall_time_s
        tick = time.perf_counter()
        with GracefulStop() as stop:  # Ctrl-C / kill: finish the iteration, save, exit
            for data in collector:
                data = worlds_by_time(data)
                # ---- one A2C update on the 20-step rollout of every world
                imitation.coeff.fill_(cfg.imitation.weight(state.frames))
                losses = loss_fn(data)
                if float(imitation.coeff) > 0:
                    losses.update(imitation(data))
                if target_loss is not None:
                    losses.update(target_loss(data))
                total = sum(v for k, v in losses.items() if k.startswith("loss_"))
                optimizer.zero_grad()
                total.backward()
                grad_norm = torch.nn.utils.clip_grad_norm_(controller.parameters(), cfg.optim.max_grad_norm)
                progress = state.iteration / max(total_iterations - 1, 1)
                lr = cfg.optim.lr * (1.0 - (1.0 - cfg.optim.lr_final_fraction) * min(progress, 1.0))
                for group in optimizer.param_groups:
                    group["lr"] = lr
                optimizer.step()
                if cfg.collector.backend != "single":
                    collector.update_policy_weights_()  # workers act with the new weights

                # ---- bookkeeping, log, periodic evaluation and checkpoint
                now = time.perf_counter()
                state.iteration += 1
                state.frames += data.numel()
                state.wall_time_s = session_start_wall + (now - session_start)
                row = {"iteration": state.iteration, "frames": state.frames,
                       "camera_frames": state.frames * cfg.env.num_cameras, "wall_time_s": round(state.wall_time_s, 2),
                       "fps": round(data.numel() / (now - tick), 1), "lr": lr,
                       "imitation_coeff": float(imitation.coeff), "grad_norm": float(grad_norm),
                       **{k: float(losses.get(k, torch.zeros(())).detach()) for k in LOSS_FIELDS},
                       **batch_statistics(data, policy)}
                last = state.iteration >= total_iterations
                over_time = (cfg.collector.max_wall_time_s is not None
                             and state.wall_time_s >= cfg.collector.max_wall_time_s)
                if last or over_time or (cfg.eval.every_iters and state.iteration % cfg.eval.every_iters == 0):
                    eval_start = time.perf_counter()
                    last_eval = evaluate_maps(cfg, lambda env: controller)
                    row.update(last_eval)
                    state.extra["eval_time_s"] = state.extra.get("eval_time_s", 0.0) + time.perf_counter() - eval_start
                    errors = [last_eval[f"eval_{m}_error_pose_deg"] for m in cfg.eval.scenarios]
                    state.best_eval_error_deg = min(state.best_eval_error_deg, sum(errors) / len(errors))
                log.write(row)
                bar.update(1)
                bar.set_postfix(reward=f"{row['reward_pose']:.3f}", err=f"{row['error_pose_deg']:.1f}",
                                fps=f"{row['fps']:.0f}")
                if last or over_time or state.iteration % cfg.checkpoint.every_iters == 0:
                    checkpoint()
                if over_time:
                    print(f"stopping: max_wall_time_s={cfg.collector.max_wall_time_s} reached")
                    break
                if stop.requested:
                    break
                tick = time.perf_counter()
        checkpoint()
        bar.close()
        collector.shutdown()
        stop.exit_if_requested(f"{checkpoint_path} at iteration {state.iteration} ({state.frames} frames)")

    # ---- final evaluation (reused when the last iteration just evaluated), export, curve
    final = last_eval if last_eval is not None else evaluate_maps(cfg, lambda env: controller)
    training_time_s = state.wall_time_s - state.extra.get("eval_time_s", 0.0)
    summary = {"iteration": state.iteration, "frames": state.frames,
               "camera_frames": state.frames * cfg.env.num_cameras, "wall_time_s": round(state.wall_time_s, 1),
               "eval_time_s": round(state.extra.get("eval_time_s", 0.0), 1),
               "frames_per_s": round(state.frames / max(training_time_s, 1e-9), 1),
               **{k: round(v, 4) for k, v in final.items()}, "references": references}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if cfg.checkpoint.export_path:
        export = Path(cfg.checkpoint.export_path)
        export_pose_controller(export, controller, config=settings, summary=summary)
        export.with_suffix(".yaml").write_text(yaml.safe_dump({**provenance(), "settings": settings,
                                                                "summary": summary},
                                                              sort_keys=False))
    if state.iteration > 0:
        method = ("gated A2C" + (f" + DAgger x{cfg.imitation.coeff:g}" if cfg.imitation.coeff else "")
                  + (f" + target loss x{cfg.auxiliary.target_coeff:g}" if cfg.auxiliary.target_coeff else ""))
        plot_training_curve(out / "metrics.csv", out / "train_curve.png",
                            references={k: v for k, v in references.items() if k != "hold_still"},
                            title=f"Phase 1: pose controller, {method}; {cfg.env.num_envs} worlds x "
                                  f"{cfg.env.num_cameras} cameras, {state.frames / 1e6:.2f} M frames in "
                                  f"{state.wall_time_s:.0f} s")
    print(json.dumps({k: v for k, v in summary.items() if k != "references"}, indent=2))
    return summary


@hydra_recipe("train_pose", schema=train_pose_config)
def main(cfg) -> None:
    train(cfg)


if __name__ == "__main__":
    main()

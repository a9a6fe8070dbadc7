"""Phase 2 of the paper: vision controller + learned switcher on SAPIEN, pose controller frozen.

The full system drives the cameras: the learned switcher reads the vision controller's features
psi and picks, per camera, the vision controller (target visible) or the frozen phase-1 pose
controller. Two stages:

1. optional DAgger warm start (``dagger.frames > 0``, not in the paper): the VirtualTracker's
   action is the label; the executed action is the oracle's with probability beta (decaying
   linearly to ``dagger.beta_end``), else the system's; cross-entropy of the vision logits on
   visible camera-steps + switcher BCE, replayed over the last ``dagger.replay_batches`` rollouts;
2. the paper's A2C (``GatedA2CLoss``, counted only where the switcher chose vision) + switcher BCE, on one
   CNN pass per update; optionally (``a2c``, not in the paper) after a critic warm-up
   (``a2c.critic_warmup_frames``: the value head alone learns, everything else frozen) and with a regulariser
   on the same pass whose weight decays to 0 (``a2c.regularizer=kl``: ``ReferencePolicyLoss`` toward the
   policy the joint updates start from; ``imitation``: DAgger's ``ImitationLoss``).

    .venv/bin/python recipes/train_vision.py                              # recipes/conf/train_vision.yaml
    .venv/bin/python recipes/train_vision.py dagger.frames=0              # the paper's A2C only
    .venv/bin/python recipes/train_vision.py output_dir=runs/p2 resume=true
    .venv/bin/python recipes/train_vision.py schedule=a2c_warmup init_checkpoint=checkpoints/vision_controller.pt

Writes ``<output_dir>/checkpoint.pt`` (atomic; model, switcher, optimiser, counters), ``best.pt``
(best periodic evaluation), ``metrics.csv``, ``summary.json`` and ``train_curve.png``; with
``checkpoint.export_path`` set, also the slim shippable file (+ ``.yaml`` with the settings).
The DAgger replay buffer is not checkpointed: a resumed run refills it.
"""

from __future__ import annotations

import copy
import json
import math
import time
import warnings
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch
import yaml
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.modules import set_recurrent_mode
from torchrl.data.replay_buffers import RandomSampler
from tqdm import tqdm

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import VISION_SIDE, LearnedSwitcher, VirtualTracker, VisionController, make_vision_actor
from pamc_torchrl.objectives import ControllerMask, ReferencePolicyLoss, SwitcherLoss
from pamc_torchrl.training import CsvLogger, TrainingState, load_pose_controller
from pamc_torchrl.training.augment import PhotometricAugment
from pamc_torchrl.training.collectors import TrackingEnvFactory, make_collector, worlds_by_time
from pamc_torchrl.training.config import to_dict
from pamc_torchrl.training.phase2 import (
    DAggerPolicy,
    ImitationLoss,
    VisionA2CLoss,
    evaluate_vision_system,
    export_vision_system,
    freeze,
    make_phase2_policy,
    make_sv_policy,
    phase2_batch_statistics,
    plot_vision_curve,
    resume_phase2,
    save_phase2_checkpoint,
    train_only,
    warm_start_vision_system,
)
from pamc_torchrl.training.vision_config import TrainVisionConfig, train_vision_config
from pamc_torchrl.runtime import configure_cpu
from pamc_torchrl.training.cli import hydra_recipe
from pamc_torchrl.training.checkpoint import remove_stale_temp_files, resume_reference
from pamc_torchrl.training.interrupts import GracefulStop
from pamc_torchrl.training.schedule import parse_stages, provenance, run_schedule
from pamc_torchrl.world import WorldConfig

DAGGER_FIELDS = ("loss_imitation", "imitation_accuracy")
A2C_FIELDS = ("loss_objective", "loss_critic", "loss_entropy", "entropy", "masked_fraction")
SWITCHER_FIELDS = ("loss_switcher", "switcher_accuracy")
REFERENCE_FIELDS = ("loss_reference", "reference_kl", "reference_agreement")
REGULARIZER_FIELDS = {"kl": REFERENCE_FIELDS, "imitation": DAGGER_FIELDS, "none": ()}
"""The CSV columns each ``a2c.regularizer`` fills in the joint updates."""
BATCH_FIELDS = ("reward_all", "error_all_deg", "in_view_all", "reward_vision", "error_vision_deg", "vision_fraction",
                "episodes_done", "batch_switcher_accuracy")
EVAL_FIELDS = ("error_deg", "success", "switcher_accuracy")


def log_fields(cfg: TrainVisionConfig) -> list[str]:
    """CSV columns: counters, losses, training-batch figures, evaluation figures per map."""
    evals = [f"eval_{m}_{k}" for m in cfg.eval.scenarios for k in EVAL_FIELDS]
    return ["iteration", "frames", "camera_frames", "wall_time_s", "fps", "dagger_stage", "critic_warmup", "beta", "lr",
            "grad_norm", *DAGGER_FIELDS, *A2C_FIELDS, *SWITCHER_FIELDS, "regularizer_coeff", *REFERENCE_FIELDS,
            *BATCH_FIELDS, *evals]


def env_kwargs(cfg: TrainVisionConfig) -> dict[str, Any]:
    """Rendering settings shared by training and evaluation envs."""
    return {"resolution": tuple(cfg.env.resolution), "shader": cfg.env.shader, "shadows": cfg.env.shadows}


def training_world_config(cfg: TrainVisionConfig) -> WorldConfig:
    """The training env's task settings: the defaults plus the optional aim disturbances."""
    return WorldConfig(aim_kick_probability=cfg.env.aim_kick_probability, aim_kick_deg=tuple(cfg.env.aim_kick_deg))


def evaluate_maps(cfg: TrainVisionConfig, vision, switcher, pose) -> dict[str, float]:
    """Deterministic full-system figures on every evaluation map (fixed seed).

    Episodes run on after the target is lost (``early_termination=False``, as on the test maps),
    so the figures include recovering it.
    """
    row = {}
    vision.eval()
    for scenario in cfg.eval.scenarios:
        system = "sv" if vision.config.head != "own" else "ours"
        m = evaluate_vision_system(system, vision, switcher, pose, scenario, episodes=cfg.eval.episodes,
                                   seed=cfg.eval.seed, max_steps=cfg.eval.max_steps, num_cameras=cfg.eval.num_cameras,
                                   env_kwargs={**env_kwargs(cfg), "early_termination": False}, device=cfg.device)
        row[f"eval_{scenario}_error_deg"] = m["mean_error_deg"]
        row[f"eval_{scenario}_success"] = m["success_rate"]
        row[f"eval_{scenario}_switcher_accuracy"] = m["switcher_accuracy"]
    vision.train()
    return row


def dagger_beta(cfg: TrainVisionConfig, frames: int) -> float:
    """DAgger's mixing probability after ``frames`` world-steps (linear; 0 once DAgger is over)."""
    if frames >= cfg.dagger.frames:
        return 0.0
    fraction = frames / cfg.dagger.frames
    return cfg.dagger.beta_start + (cfg.dagger.beta_end - cfg.dagger.beta_start) * fraction


def a2c_part(cfg: TrainVisionConfig, frames: int) -> str:
    """What the update after ``frames`` world-steps is: ``"dagger"``, ``"critic_warmup"`` (the value head
    alone) or ``"joint"`` (A2C on every part, with the regulariser)."""
    if frames < cfg.dagger.frames:
        return "dagger"
    if frames < cfg.dagger.frames + cfg.a2c.critic_warmup_frames:
        return "critic_warmup"
    return "joint"


def regularizer_weight(cfg: TrainVisionConfig, frames: int) -> float:
    """The regulariser's weight in the update after ``frames`` world-steps (its decay runs from the first joint
    update; 0 before it)."""
    if a2c_part(cfg, frames) != "joint":
        return 0.0
    return cfg.a2c.regularizer_weight(frames - cfg.dagger.frames - cfg.a2c.critic_warmup_frames)


def learning_rate(cfg: TrainVisionConfig, iteration: int, frames_per_batch: int, total_iterations: int) -> float:
    """The learning rate of update ``iteration`` (0-based): ``dagger.lr`` during DAgger, ``a2c.critic_warmup_lr``
    during the critic warm-up, then ``optim.lr`` decaying linearly to ``optim.lr * optim.lr_final_fraction`` at
    the end."""
    part = a2c_part(cfg, iteration * frames_per_batch)
    if part == "dagger":
        return cfg.dagger.lr
    if part == "critic_warmup":
        return cfg.a2c.critic_warmup_lr
    progress = iteration / max(total_iterations - 1, 1)
    return cfg.optim.lr * (1.0 - (1.0 - cfg.optim.lr_final_fraction) * min(progress, 1.0))


def train(cfg: TrainVisionConfig) -> dict[str, Any]:
    """Runs (or continues) a phase-2 training; returns the final summary."""
    configure_cpu(cfg.num_threads)
    torch.manual_seed(cfg.seed)
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    checkpoint_path = out / "checkpoint.pt"
    for stale in remove_stale_temp_files(checkpoint_path):  # left by a save that was killed mid-write
        print(f"removed {stale}, the temporary file of an interrupted save")
    settings = json.loads(json.dumps(to_dict(cfg)))  # plain lists: YAML- and JSON-ready

    # ---- env, system (vision actor | learned switcher | frozen pose actor), DAgger mixture
    pose, _ = load_pose_controller(cfg.pose_checkpoint, map_location=cfg.device)
    freeze(pose.to(cfg.device))
    vision = VisionController(cfg.model).to(cfg.device)
    vision.module.set_compute(channels_last=cfg.compute.channels_last,
                              autocast_dtype=cfg.compute.autocast_dtype(cfg.device))
    if tuple(cfg.env.resolution) != vision.config.image_size:
        raise ValueError(f"model.image_size={vision.config.image_size} must equal env.resolution={cfg.env.resolution}")
    switcher = LearnedSwitcher(feature_size=vision.config.hidden_size, hidden_sizes=tuple(cfg.switcher.hidden_sizes),
                               threshold=cfg.switcher.threshold,
                               detach_features=cfg.switcher.detach_features).to(cfg.device)
    ablation = vision.config.head != "own"
    if cfg.init_checkpoint and not cfg.resume:
        fresh = warm_start_vision_system(cfg.init_checkpoint, vision, switcher, map_location=cfg.device)
        print(f"warm start from {cfg.init_checkpoint}; freshly initialised: {fresh or 'nothing'}")
    # The ablations (MV, SV+P) have no switcher in the loop: vision drives every camera (the
    # switcher is still trained and reported, as for SV).
    policy = make_sv_policy(vision, switcher) if ablation else make_phase2_policy(vision, switcher, pose)
    # The KL regulariser's start policy: a frozen copy of the controller, taken at the first joint update
    # (a resumed run reads it back from its checkpoint).
    reference = freeze(copy.deepcopy(vision)) if cfg.a2c.regularizer == "kl" else None
    reference_taken = False
    # The oracle uses the env's rig and reward constants, which are the defaults here.
    oracle = VirtualTracker(out_keys=[keys.ORACLE_ACTION])
    behaviour = DAggerPolicy(policy, oracle, beta=cfg.dagger.beta_start if cfg.dagger.frames > 0 else 0.0,
                             seed=cfg.seed + 2)

    # ---- losses and optimiser
    switcher_loss = SwitcherLoss(switcher, coeff=cfg.switcher_loss.coeff,
                                 class_weighting=cfg.switcher_loss.class_weighting,
                                 positive_weight=cfg.switcher_loss.positive_weight,
                                 negative_weight=cfg.switcher_loss.negative_weight)
    imitation = ImitationLoss(only_visible=cfg.dagger.only_visible, coeff=cfg.dagger.coeff,
                              class_weighting=cfg.dagger.class_weighting)
    # the joint updates' regulariser, on the vision-driven camera-steps, its weight set before each update
    regularizer = None
    if cfg.a2c.regularizer == "kl":
        regularizer = ReferencePolicyLoss(reference, coeff=cfg.a2c.regularizer_coeff)
    elif cfg.a2c.regularizer == "imitation":
        regularizer = ImitationLoss(only_visible=cfg.dagger.only_visible, coeff=cfg.a2c.regularizer_coeff,
                                    class_weighting=cfg.dagger.class_weighting, mask=ControllerMask(VISION_SIDE))
    # the switcher's BCE (and the regulariser) read the A2C's own forward pass: one CNN pass per update
    a2c = VisionA2CLoss(make_vision_actor(vision), vision,
                        auxiliary_losses=[switcher_loss, *([regularizer] if regularizer is not None else [])],
                        **asdict(cfg.loss))
    # the critic warm-up's pass: the critic loss trains the value head; the rest is logged (no regulariser: the
    # policy does not move)
    critic_warmup = VisionA2CLoss(make_vision_actor(vision), vision, auxiliary_losses=[switcher_loss],
                                  **asdict(cfg.loss))
    value_parameters = vision.value_parameters()
    parameters = [*vision.parameters(), *switcher.parameters()]
    optimizer = torch.optim.Adam(parameters, lr=cfg.optim.lr, eps=cfg.optim.eps)
    learner_keys = [*vision.in_keys, keys.GT_VISIBLE, keys.ORACLE_ACTION]
    # Every worker (one with the single backend) renders env.num_envs worlds per batch; an
    # asynchronous collector yields one worker's batch at a time.
    frames_per_batch = cfg.env.num_envs * cfg.collector.rollout_steps * cfg.collector.batch_workers
    total_iterations = math.ceil(cfg.collector.total_frames / frames_per_batch)
    scheduler = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda iteration: learning_rate(cfg, iteration, frames_per_batch, total_iterations) / cfg.optim.lr)

    # ---- resume
    state = TrainingState()
    if cfg.resume:
        state, saved = resume_phase2(checkpoint_path, vision=vision, switcher=switcher, optimizer=optimizer,
                                     scheduler=scheduler)
        torch.set_rng_state(saved["generators"]["torch"])
        if reference is not None:
            reference_taken = resume_reference(saved, reference, checkpoint_path)
            if not reference_taken and state.frames > cfg.dagger.frames + cfg.a2c.critic_warmup_frames:
                warnings.warn(f"{checkpoint_path} holds no reference policy (its run had another a2c.regularizer): "
                              "the KL regulariser starts from the resumed weights", stacklevel=2)
        changed = sorted(k for k in settings if k != "resume" and settings[k] != saved["config"].get(k))
        if changed:
            warnings.warn(f"resuming {checkpoint_path} with changed settings: {changed}", stacklevel=2)
        print(f"resumed {checkpoint_path} at iteration {state.iteration}, {state.frames} frames")

    # A resumed run continues with fresh episodes from a seed that moved on.
    env_fn = TrackingEnvFactory("sapien", cfg.env.scenario, policy=behaviour, seed=cfg.seed + state.iteration,
                                scenario_modules=cfg.scenario_modules,
                                num_threads=cfg.collector.worker_threads if cfg.collector.backend != "single" else None,
                                num_envs=cfg.env.num_envs, num_cameras=cfg.env.num_cameras,
                                max_steps=cfg.env.max_steps, early_termination=cfg.env.early_termination,
                                config=training_world_config(cfg), device=cfg.device, **env_kwargs(cfg))
    remaining = cfg.collector.total_frames - state.frames
    log = CsvLogger(out / "metrics.csv", log_fields(cfg), resume_iteration=state.iteration if cfg.resume else None)
    # DAgger's aggregated data: the last dagger.replay_batches rollouts, replayed uniformly.
    replay = ReplayBuffer(storage=LazyTensorStorage(cfg.dagger.replay_batches, device=cfg.device),
                          sampler=RandomSampler(), batch_size=max(cfg.dagger.updates_per_iteration - 1, 1))

    augment = PhotometricAugment(strength=cfg.dagger.photometric) if cfg.dagger.photometric > 0 else None
    augment_generator = torch.Generator().manual_seed(cfg.seed + 3 + state.iteration)

    def checkpoint() -> None:
        save_phase2_checkpoint(checkpoint_path, vision=vision, switcher=switcher, optimizer=optimizer, state=state,
                               config=settings, generators={"torch": torch.get_rng_state()}, scheduler=scheduler,
                               reference=reference if reference_taken else None)

    def update(total: torch.Tensor) -> float:
        optimizer.zero_grad()
        total.backward()
        norm = torch.nn.utils.clip_grad_norm_(parameters, cfg.optim.max_grad_norm)
        optimizer.step()
        return float(norm)

    behaviour.beta = dagger_beta(cfg, state.frames)
    if remaining > 0:
        collector = make_collector(env_fn, behaviour, frames_per_batch=frames_per_batch,
                                   total_frames=math.ceil(remaining / frames_per_batch) * frames_per_batch,
                                   backend=cfg.collector.backend_settings(), device=cfg.device)
        if cfg.collector.backend != "single":
            collector.update_policy_weights_()  # a resumed or warm-started learner's weights
        bar = tqdm(total=total_iterations, initial=state.iteration, unit="it", disable=not cfg.progress,
                   dynamic_ncols=True)
        session_start, session_start_wall = time.perf_counter(), state.wall_time_s
        tick = time.perf_counter()
        with GracefulStop() as stop:  # Ctrl-C / kill: finish the iteration, save, exit
            for data in collector:
                data = worlds_by_time(data)
                part = a2c_part(cfg, state.frames)
                dagger_stage = part == "dagger"
                row: dict[str, Any] = {"dagger_stage": int(dagger_stage), "critic_warmup": int(part == "critic_warmup"),
                                       "beta": behaviour.beta}
                lr = scheduler.get_last_lr()[0]
                if dagger_stage:
                    # ---- DAgger: aggregate the rollout, replay (new rollout first), CE + BCE
                    fresh = data.select(*learner_keys)
                    replay.extend(fresh.unsqueeze(0))  # one element: the (worlds, time) rollout
                    batches = [fresh]
                    if cfg.dagger.updates_per_iteration > 1:
                        batches += list(replay.sample().unbind(0))
                    for batch in batches:
                        if augment is not None:  # one draw per (world, camera) sequence
                            # (worlds, time, cameras, H, W, 3) -> (worlds, cameras, time, 3, H, W), the augment's layout
                            pixels = batch.get(keys.PIXELS).transpose(1, 2).movedim(-1, -3)
                            batch = batch.set(keys.PIXELS, augment(pixels, augment_generator, shared_dims=1)
                                              .movedim(-3, -1).transpose(1, 2))
                        with set_recurrent_mode(True):  # (worlds, time) sequences, gradients through time
                            td = vision(batch.copy())
                        losses = imitation(td).update(switcher_loss(td))
                        row["grad_norm"] = update(losses["loss_imitation"] + losses["loss_switcher"])
                    row.update({k: float(losses[k].detach()) for k in (*DAGGER_FIELDS, *SWITCHER_FIELDS)})
                elif part == "critic_warmup":
                    # ---- the value head alone, on the current policy's rollout (the CNN, LSTM, action head and
                    # switcher frozen: no gradient reaches them, Adam skips them)
                    with train_only(parameters, value_parameters), set_recurrent_mode(True):
                        losses = critic_warmup(data)
                        row["grad_norm"] = update(losses["loss_critic"])
                    row.update({k: float(losses[k].detach()) for k in (*A2C_FIELDS, *SWITCHER_FIELDS)})
                else:
                    # ---- the paper's phase 2: gated A2C on vision-driven camera-steps + switcher BCE
                    # (+ the decaying regulariser)
                    if reference is not None and not reference_taken:  # the policy the joint updates start from
                        reference.load_state_dict(vision.state_dict())
                        reference_taken = True
                    if regularizer is not None:
                        regularizer.coeff.fill_(regularizer_weight(cfg, state.frames))
                        row["regularizer_coeff"] = float(regularizer.coeff)
                    with set_recurrent_mode(True):
                        losses = a2c(data)  # + loss_switcher (+ loss_reference or loss_imitation)
                    total = sum(v for k, v in losses.items() if k.startswith("loss_"))
                    row["grad_norm"] = update(total)
                    fields = (*A2C_FIELDS, *SWITCHER_FIELDS, *REGULARIZER_FIELDS[cfg.a2c.regularizer])
                    row.update({k: float(losses[k].detach()) for k in fields})

                # ---- bookkeeping, log, periodic evaluation and checkpoints
                now = time.perf_counter()
                state.iteration += 1
                state.frames += data.numel()
                state.wall_time_s = session_start_wall + (now - session_start)
                scheduler.step()
                behaviour.beta = dagger_beta(cfg, state.frames)
                if cfg.collector.backend != "single":
                    collector.update_policy_weights_()  # weights and beta to the workers
                row.update({"iteration": state.iteration, "frames": state.frames,
                            "camera_frames": state.frames * cfg.env.num_cameras,
                            "wall_time_s": round(state.wall_time_s, 2), "fps": round(data.numel() / (now - tick), 2),
                            "lr": lr, **phase2_batch_statistics(data, threshold=switcher.threshold)})
                last = state.iteration >= total_iterations
                over_time = (cfg.collector.max_wall_time_s is not None
                             and state.wall_time_s >= cfg.collector.max_wall_time_s)
                if cfg.eval.scenarios and (last or over_time or (cfg.eval.every_iters
                                                                  and state.iteration % cfg.eval.every_iters == 0)):
                    row.update(evaluate_maps(cfg, vision, switcher, pose))
                    error = sum(row[f"eval_{m}_error_deg"] for m in cfg.eval.scenarios) / len(cfg.eval.scenarios)
                    if error < state.best_eval_error_deg:
                        state.best_eval_error_deg = error
                        export_vision_system(out / "best.pt", vision, switcher, config=settings,
                                             summary={"iteration": state.iteration, "frames": state.frames,
                                                      "eval_mean_error_deg": error})
                log.write(row)
                bar.update(1)
                bar.set_postfix(stage={"dagger": "dagger", "critic_warmup": "critic"}.get(part, "a2c"),
                                err=f"{row['error_all_deg']:.1f}",
                                sw=f"{row['batch_switcher_accuracy']:.2f}", fps=f"{row['fps']:.1f}")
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

    # ---- summary, export, curve
    summary = {"iteration": state.iteration, "frames": state.frames,
               "camera_frames": state.frames * cfg.env.num_cameras, "wall_time_s": round(state.wall_time_s, 1),
               "frames_per_s": round(state.frames / max(state.wall_time_s, 1e-9), 2),
               "best_eval_error_deg": state.best_eval_error_deg}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if cfg.checkpoint.export_path:
        export = Path(cfg.checkpoint.export_path)
        export_vision_system(export, vision, switcher, config=settings, summary=summary)
        export.with_suffix(".yaml").write_text(yaml.safe_dump({**provenance(), "settings": settings,
                                                                "summary": summary},
                                                              sort_keys=False))
    if state.iteration > 0:
        plot_vision_curve(out / "metrics.csv", out / "train_curve.png")
    print(json.dumps(summary, indent=2))
    return summary


def train_schedule(cfg: TrainVisionConfig) -> dict[str, Any]:
    """Runs (or continues) every stage of ``cfg.schedule`` in ``cfg.output_dir``; returns the manifest."""
    settings = json.loads(json.dumps(to_dict(cfg)))
    final_export = settings["checkpoint"]["export_path"]
    settings["checkpoint"]["export_path"] = None  # each stage exports into its own folder
    return run_schedule(settings, parse_stages(settings["schedule"]["stages"]), output_dir=cfg.output_dir,
                        train=lambda stage: train(train_vision_config(stage)), export_path=final_export,
                        plot=lambda csv, png: plot_vision_curve(csv, png, title=f"Phase 2, schedule "
                                                                               f"{cfg.schedule.name!r}"))


@hydra_recipe("train_vision", schema=train_vision_config)
def main(cfg) -> None:
    if cfg.schedule.stages:
        train_schedule(cfg)
    else:
        train(cfg)


if __name__ == "__main__":
    main()

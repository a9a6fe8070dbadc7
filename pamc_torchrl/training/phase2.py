"""Phase 2 of the paper, evaluated: the vision controller and the learned switcher on SAPIEN maps.

* :func:`evaluate_vision_system` / :func:`evaluate_system` (a system file's parts): ``ours`` (full
  system), ``sv`` (vision controller alone), ``gt_gate``, ``mv`` / ``sv_p`` on a SAPIEN map, with the
  paper's metrics and the switcher's accuracy against ``gt_visible``;
  :func:`switcher_accuracy`, :func:`phase2_batch_statistics`: the figures of a rollout / batch.

The parts live where they belong and are re-exported here for existing code: the policies in
:mod:`pamc_torchrl.modules.systems`, the losses in :mod:`pamc_torchrl.objectives`
(``VisionA2CLoss``, ``ImitationLoss``), the files in :mod:`pamc_torchrl.training.checkpoint`, the
curve in :mod:`pamc_torchrl.training.plots`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import torch
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.metrics import switcher_scores, tracking_metrics, valid_step_mask
from pamc_torchrl.modules.policy import VISION_SIDE
from pamc_torchrl.modules.pose import PoseController
from pamc_torchrl.modules.switcher import SWITCH_PROB_THRESHOLD, LearnedSwitcher
from pamc_torchrl.modules.systems import (
    ABLATION_POLICIES,
    FULL_SYSTEM_HEAD,
    POLICIES,
    DAggerPolicy,
    check_full_system_head,
    freeze,
    make_gt_gate_policy,
    make_phase2_policy,
    make_sv_policy,
)
from pamc_torchrl.modules.vision import VisionController
from pamc_torchrl.objectives.gated_a2c import VisionA2CLoss
from pamc_torchrl.objectives.imitation import ImitationLoss
from pamc_torchrl.training.checkpoint import (
    VISION_SYSTEM_KIND,
    export_vision_system,
    load_vision_system,
    resume_phase2,
    save_phase2_checkpoint,
    warm_start_vision_system,
)
from pamc_torchrl.training.plots import dagger_to_a2c_frames, plot_vision_curve
from pamc_torchrl.training.system import SystemSpec, load_system_parts, policy_settings
from pamc_torchrl.training.rollouts import (GATE_IMAGE_KEYS, IMAGE_KEYS, deterministic_rollout, make_base_env,
                                            make_tracking_env)

__all__ = [
    "VISION_SYSTEM_KIND", "POLICIES", "ABLATION_POLICIES", "ImitationLoss", "DAggerPolicy", "VisionA2CLoss",
    "make_phase2_policy", "make_sv_policy", "make_gt_gate_policy", "warm_start_vision_system",
    "freeze", "save_phase2_checkpoint", "resume_phase2", "export_vision_system", "load_vision_system",
    "evaluate_vision_system", "evaluate_system", "switcher_accuracy", "phase2_batch_statistics",
    "plot_vision_curve", "dagger_to_a2c_frames",
]


# ---------------------------------------------------------------------- statistics and evaluation


GATE_SCORES: tuple[str, ...] = ("switcher_recall", "switcher_specificity", "switcher_specificity_fully_hidden",
                                "switcher_sliver_seeing")
"""The :func:`~pamc_torchrl.evaluation.metrics.switcher_scores` figures of the labels that drove ``ours``' cameras
(written ``gate_recall``, ``gate_specificity``, ...)."""


def switcher_accuracy(rollout: TensorDictBase, valid: torch.Tensor | None = None,
                      threshold: float = SWITCH_PROB_THRESHOLD) -> dict[str, float]:
    """:func:`~pamc_torchrl.evaluation.metrics.switcher_scores` of a ``(B, T)`` rollout, as floats.

    The switcher's own prediction (``switch_prob`` above ``threshold``, which callers take from
    the switcher: ``LearnedSwitcher.threshold``) is scored, so the figure is the same whether the
    label drove the cameras (``ours``) or not (``sv``, ``gt_gate``).

    Args:
        rollout: with ``("agents", "switch_prob")`` and ``("agents", "gt_visible")`` (and, when it has
            ``("agents", "gt_visible_fraction")``, the figures on slivers and fully hidden steps too).
        valid: ``(B, T)`` steps that count (``None``: all).
        threshold: the switcher's probability threshold.
    """
    said = rollout.get(keys.SWITCH_PROB).squeeze(-1) > threshold
    truth = rollout.get(keys.GT_VISIBLE).squeeze(-1)
    counted = None if valid is None else valid[..., None].expand(truth.shape)
    fraction = rollout.get(keys.GT_VISIBLE_FRACTION, None)  # (..., 1): switcher_scores reshapes it like `said`
    return {k: float(v) for k, v in switcher_scores(said, truth, counted, fraction).items()}


@torch.no_grad()
def phase2_batch_statistics(data: TensorDictBase, threshold: float = SWITCH_PROB_THRESHOLD) -> dict[str, float]:
    """Training-batch figures: reward, Mean Error and Success Rate of all cameras and of the
    vision-driven ones, the share of vision-driven camera-steps and the switcher's accuracy
    (at the switcher's ``threshold``)."""
    nxt = data.get("next")
    vision = (data.get(keys.CONTROLLER) == VISION_SIDE).double()
    reward = nxt.get(keys.REWARD).squeeze(-1).double()
    error = nxt.get(keys.GT_ERROR).abs().mean(-1).double()
    in_view = nxt.get(keys.GT_IN_VIEW).squeeze(-1).double()

    def masked(v: torch.Tensor) -> float:
        return float((v * vision).sum() / vision.sum()) if vision.sum() > 0 else float("nan")

    return {"reward_all": float(reward.mean()), "error_all_deg": float(error.mean()),
            "in_view_all": float(in_view.mean()), "reward_vision": masked(reward), "error_vision_deg": masked(error),
            "vision_fraction": float(vision.mean()), "episodes_done": float(nxt.get("done").sum()),
            **{f"batch_{k}": v for k, v in switcher_accuracy(data, threshold=threshold).items()
               if k == "switcher_accuracy"}}


@torch.no_grad()
def evaluate_vision_system(
    policy_name: str,
    vision: VisionController,
    switcher: LearnedSwitcher,
    pose: PoseController | None,
    scenario: str,
    *,
    episodes: int,
    seed: int,
    max_steps: int = 500,
    num_cameras: int = 4,
    env_kwargs: Mapping[str, Any] | None = None,
    device: str | torch.device = "cpu",
    return_rollout: bool = False,
    pose_memory: bool = False,
    consensus_deg: float | None = None,
    still_view_share: float | None = None,
    still_view_lags: Sequence[int] | None = None,
    memory_start_at_aim: bool | None = None,
    memory_after_horizon: str | None = None,
    onset_steps: int | None = None,
    still_view_delta: float | None = None,
) -> dict[str, Any] | tuple[dict[str, Any], TensorDictBase]:
    """One deterministic episode in each of ``episodes`` parallel SAPIEN worlds.

    Args:
        policy_name: one of :data:`POLICIES`.
        vision, switcher: the trained modules.
        pose: the pose controller (``ours``; unused for ``sv``).
        scenario: map.
        episodes: parallel worlds, one episode each.
        seed: env seed (fixed: the same episodes for every policy).
        max_steps: episode length.
        num_cameras: cameras per world.
        env_kwargs: further :class:`~pamc_torchrl.envs.SapienTrackingEnv` arguments
            (``resolution``, ``shader``, ``shadows``).
        device: torch device.
        return_rollout: also return the rollout TensorDict.
        pose_memory: ``ours`` / ``gt_gate``: with no seeing camera, aim at the last seen target
            (:class:`~pamc_torchrl.modules.memory.LastSeenMemory`).
        consensus_deg: ``ours``: relabel a seeing camera this far off the other seeing cameras' target
            estimate as blind (:class:`~pamc_torchrl.modules.consensus.ConsensusGate`); ``None``: off.
        still_view_share: ``ours``: relabel a seeing camera whose view changed on at most this share of its
            pixels since one of its last few views as blind (:class:`~pamc_torchrl.modules.motion.StillViewGate`);
            ``None``: off.
        still_view_lags: the still-view gate's ``lags`` (the steps back a view is compared with; ``None``: its
            default); ``still_view_delta``: its ``delta`` (``None``: its default).
        memory_start_at_aim: with ``pose_memory``, the memory's ``start_at_aim`` (``None``: its default).
        memory_after_horizon: with ``pose_memory``, who drives once nobody has seen the person for longer than the
            memory's horizon (:data:`~pamc_torchrl.modules.memory.MEMORY_AFTER_HORIZON`; ``None``: ``"pose"``).
        onset_steps: ``ours``: a camera is seeing only from this many consecutive "seeing" labels on
            (:class:`~pamc_torchrl.modules.onset.OnsetGate`, after the still-view gate); ``None``: off.

    Returns:
        :func:`~pamc_torchrl.evaluation.metrics.tracking_metrics` figures plus the switcher's
        accuracy against ``gt_visible`` (:func:`switcher_accuracy`), ``episodes`` and ``policy``;
        for ``ours``, also the scores of the labels that drove the cameras (``gate_recall``,
        ``gate_specificity`` and, on SAPIEN, ``gate_specificity_fully_hidden``, ``gate_sliver_seeing``: after the
        gates, if any; the switcher's own otherwise).
    """
    if policy_name not in POLICIES:
        raise ValueError(f"policy={policy_name!r}; valid: {POLICIES}")
    if policy_name in ("ours", "gt_gate") and pose is None:
        raise ValueError(f"policy={policy_name!r} needs the pose controller")
    if policy_name in ABLATION_POLICIES and vision.config.head != policy_name:
        raise ValueError(f"policy={policy_name!r} needs a vision controller with head={policy_name!r}; this one has "
                         f"head={vision.config.head!r} (train it with recipes/train_vision.py model.head={policy_name})")
    if policy_name in ("ours", "gt_gate"):  # and the full system the other way round, before the env is made
        check_full_system_head(vision, f"policy={policy_name!r}")
    base = make_base_env("sapien", scenario, num_envs=episodes, num_cameras=num_cameras, max_steps=max_steps,
                         seed=seed, device=device, **dict(env_kwargs or {}))
    for name, value in (("consensus_deg", consensus_deg), ("still_view_share", still_view_share),
                        ("onset_steps", onset_steps)):
        if value is not None and policy_name != "ours":
            raise ValueError(f"{name}={value} relabels the learned switcher's answers: policy='ours' "
                             f"only, got policy={policy_name!r}")
    if policy_name == "ours":
        gate = {k: v for k, v in (("still_view_lags", still_view_lags), ("still_view_delta", still_view_delta))
                if v is not None}
        policy = make_phase2_policy(vision, switcher, pose, pose_memory=pose_memory, world=base.config,
                                    consensus_deg=consensus_deg, still_view_share=still_view_share,
                                    num_cameras=num_cameras, memory_start_at_aim=memory_start_at_aim,
                                    memory_after_horizon=memory_after_horizon, onset_steps=onset_steps, **gate)
    elif policy_name == "gt_gate":
        policy = make_gt_gate_policy(vision, switcher, pose, pose_memory=pose_memory, world=base.config,
                                     memory_start_at_aim=memory_start_at_aim,
                                     memory_after_horizon=memory_after_horizon)
    else:
        policy = make_sv_policy(vision, switcher)
    exclude = GATE_IMAGE_KEYS if return_rollout else IMAGE_KEYS
    rollout = deterministic_rollout(base, policy, max_steps, exclude=exclude)
    metrics = tracking_metrics(rollout)
    valid = valid_step_mask(rollout.get(("next", "done")))
    metrics.update(switcher_accuracy(rollout, valid, threshold=switcher.threshold))
    if policy_name == "ours":
        drove = switcher_scores(rollout.get(keys.SWITCH_LABEL).squeeze(-1) > 0.5,
                                rollout.get(keys.GT_VISIBLE).squeeze(-1), valid[..., None],
                                rollout.get(keys.GT_VISIBLE_FRACTION, None))
        metrics.update({f"gate_{k.removeprefix('switcher_')}": float(v) for k, v in drove.items() if k in GATE_SCORES})
    metrics["episodes"] = episodes
    metrics["policy"] = policy_name
    return (metrics, rollout) if return_rollout else metrics


def evaluate_system(policy_name: str, spec: SystemSpec, scenario: str, *, episodes: int, seed: int, max_steps: int,
                    num_cameras: int, device: str | torch.device = "cpu", return_rollout: bool = False,
                    early_termination: bool | None = None,
                    ) -> dict[str, Any] | tuple[dict[str, Any], TensorDictBase]:
    """:func:`evaluate_vision_system` of a system's files and settings (``recipes/evaluate.py``).

    Args:
        policy_name: ``ours`` (the system ``spec`` describes: its switcher, gates and memory), ``gt_gate`` (its
            parts and memory, the ground-truth visibility as the gate), ``sv`` (its vision controller and
            switcher), or ``mv`` / ``sv_p`` (``spec.vision`` is that ablation's file, evaluated as SV).
        spec: the system (:func:`~pamc_torchrl.training.system.load_system_spec`, with any overrides).
        scenario, episodes, seed, max_steps, num_cameras, device, return_rollout: see :func:`evaluate_vision_system`.
        early_termination: the env's rule (``None``: the map's default, off on the test maps; ``False`` on
            random_room makes a validation set whose episodes, like the test maps', run on after the target is lost).

    The images are rendered as the vision controller was trained: its ``image_size``, and the shader and shadows
    of the training settings stored in its file; a switcher that reads a crop makes the env render it.
    """
    if policy_name not in POLICIES:
        raise ValueError(f"policy={policy_name!r}; valid: {POLICIES}")
    head = policy_name if policy_name in ABLATION_POLICIES else FULL_SYSTEM_HEAD
    parts = load_system_parts(spec, device=device, head=head, with_pose=policy_name in ("ours", "gt_gate"))
    settings = policy_settings(spec)
    if policy_name == "gt_gate":  # the spec's memory; its gates relabel the switcher's answers, which gt_gate ignores
        settings = {k: v for k, v in settings.items() if k.startswith(("pose_memory", "memory_"))}
    elif policy_name != "ours":  # the vision controller on every camera: no pose side
        settings = {}
    env_kwargs = {**parts.env_kwargs, "early_termination": early_termination}
    return evaluate_vision_system(policy_name, parts.vision, parts.switcher, parts.pose, scenario, episodes=episodes,
                                  seed=seed, max_steps=max_steps, num_cameras=num_cameras, env_kwargs=env_kwargs,
                                  device=device, return_rollout=return_rollout, **settings)

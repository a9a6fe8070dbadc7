"""Evaluation runners: a policy rolled out deterministically on a map, scored with the paper's metrics.

* :func:`evaluate_gated_system`: phase 1, the VirtualTracker on the seeing cameras, a pose side on the blind ones;
* :func:`evaluate_vision_system`: phase 2, a vision controller, a learned switcher (its gates, the pose side's
  memory) and the pose controller on SAPIEN (``ours``, ``sv``, ``gt_gate``, ``mv``, ``sv_p``);
* :func:`evaluate_two_stage`: the paper's two-stage baselines (an OpenCV tracker + the heuristic controller).

Each takes built modules, never files: ``recipes/evaluate.py`` and
:func:`~pamc_torchrl.training.phase2.evaluate_system` load them (from a system file) and call these.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import InitTracker, TransformedEnv

from pamc_torchrl.envs import TrackingEnvBase, keys
from pamc_torchrl.evaluation.metrics import blind_metrics_by_seeing, switcher_scores, tracking_metrics, valid_step_mask
from pamc_torchrl.evaluation.rollouts import GATE_IMAGE_KEYS, IMAGE_KEYS, deterministic_rollout, make_base_env
from pamc_torchrl.modules.policy import make_phase1_policy
from pamc_torchrl.modules.pose import PoseController
from pamc_torchrl.modules.switchers import SWITCH_PROB_THRESHOLD, LearnedSwitcher, RandomSwitcher
from pamc_torchrl.modules.systems import (
    ABLATION_POLICIES,
    POLICIES,
    check_full_system_head,
    make_gt_gate_policy,
    make_phase2_policy,
    make_sv_policy,
)
from pamc_torchrl.modules.two_stage import TRACKER_NAMES, TwoStageTracker
from pamc_torchrl.modules.vision import VisionController

__all__ = ["PoseSideFactory", "evaluate_gated_system", "GATE_SCORES", "switcher_accuracy", "evaluate_vision_system",
           "evaluate_two_stage"]

PoseSideFactory = Callable[[TrackingEnvBase], TensorDictModuleBase]
"""Builds the pose-side module for an env (a PoseController or a baseline)."""


def evaluate_gated_system(
    pose_side: PoseSideFactory,
    scenario: str,
    *,
    episodes: int,
    num_cameras: int,
    seed: int,
    max_steps: int = 500,
    env_kind: str = "pose",
    switcher_mode: str = "episode",
    min_blind: int = 1,
    max_blind: int | None = None,
    device: str | torch.device = "cpu",
    return_rollout: bool = False,
    early_termination: bool | None = None,
) -> dict[str, Any] | tuple[dict[str, Any], TensorDictBase]:
    """Phase-1 system on a map: VirtualTracker on the seeing cameras, ``pose_side`` on the blind ones.

    ``episodes`` worlds run one episode each in parallel (fixed length ``max_steps`` on the test
    maps, which never terminate early); stochastic modules take their mode. The switcher and the
    env are seeded from ``seed``, so two calls with the same seed draw the same starts and the
    same blind cameras whatever ``pose_side`` is.

    Args:
        pose_side: builds the pose-side module for the env.
        scenario: map name.
        episodes: number of episodes (= parallel worlds).
        num_cameras: cameras per world.
        seed: env and switcher seed.
        max_steps: episode length.
        env_kind: one of :data:`ENV_KINDS`.
        switcher_mode, min_blind, max_blind: the random switcher (see :class:`RandomSwitcher`).
        device: torch device.
        return_rollout: also return the rollout TensorDict.
        early_termination: the env's rule (``None``: the map's default, off on the test maps).

    Returns:
        :func:`~pamc_torchrl.evaluation.metrics.tracking_metrics` output (with ``per_controller``
        entries ``"pose"`` = blind cameras and ``"vision"`` = seeing cameras), plus ``episodes``
        and ``blind_by_seeing`` (:func:`~pamc_torchrl.evaluation.metrics.blind_metrics_by_seeing`).
    """
    base = make_base_env(env_kind, scenario, num_envs=episodes, num_cameras=num_cameras, max_steps=max_steps,
                         seed=seed, device=device, early_termination=early_termination)
    switcher = RandomSwitcher(num_cameras, mode=switcher_mode, min_blind=min_blind, max_blind=max_blind,
                              seed=seed + 1)
    policy = make_phase1_policy(base, pose_side(base), switcher=switcher)
    rollout = deterministic_rollout(base, policy, max_steps, exclude=() if return_rollout else IMAGE_KEYS)
    metrics = tracking_metrics(rollout)
    metrics["episodes"] = episodes
    metrics["blind_by_seeing"] = blind_metrics_by_seeing(rollout)
    return (metrics, rollout) if return_rollout else metrics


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
    memory_search: Mapping[str, float] | None = None,
    onset_steps: int | None = None,
    still_view_delta: float | None = None,
    hysteresis_threshold: float | None = None,
    reacquire_threshold: float | None = None,
    reacquire_after_steps: int = 3,
    zoom_tolerance: float | None = None,
    zoom_one_camera_zoom_in: bool = True,
    memory_motion_cue_pixels: int = 0,
    memory_track_prior_weight: float = 0.0,
    memory_zoom_is_minimum_range: bool = False,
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
            estimate as blind (:class:`~pamc_torchrl.modules.switchers.ConsensusGate`); ``None``: off.
        still_view_share: ``ours``: relabel a seeing camera whose view changed on at most this share of its
            pixels since one of its last few views as blind (:class:`~pamc_torchrl.modules.switchers.StillViewGate`);
            ``None``: off.
        still_view_lags: the still-view gate's ``lags`` (the steps back a view is compared with; ``None``: its
            default); ``still_view_delta``: its ``delta`` (``None``: its default).
        memory_start_at_aim: with ``pose_memory``, the memory's ``start_at_aim`` (``None``: its default).
        memory_after_horizon: with ``pose_memory``, who drives once nobody has seen the person for longer than the
            memory's horizon (:data:`~pamc_torchrl.modules.memory.MEMORY_AFTER_HORIZON`; ``None``: ``"pose"``).
        memory_search: with ``memory_after_horizon="search"``, the scan's ``amplitude_deg`` and ``period_steps``.
        onset_steps: ``ours``: a camera is seeing only from this many consecutive "seeing" labels on
            (:class:`~pamc_torchrl.modules.switchers.OnsetGate`, after the still-view gate); ``None``: off.
        hysteresis_threshold: ``ours``: a camera seeing at the last step stays seeing while the switcher's
            probability is above this (:class:`~pamc_torchrl.modules.switchers.HysteresisGate`, before the other
            gates); ``None``: off.
        reacquire_threshold, reacquire_after_steps: ``ours``: a camera of a world unseen for that many steps is
            seeing above this probability (:class:`~pamc_torchrl.modules.switchers.ReacquireGate`, after the
            hysteresis gate; needs ``pose_memory``); ``None``: off.
        zoom_tolerance: ``ours`` / ``gt_gate``: a seeing camera whose zoom is more than this off the reward's zooms
            toward it (:class:`~pamc_torchrl.modules.zoom_governor.ZoomGovernor`); ``None``: off;
            ``zoom_one_camera_zoom_in``: its ``one_camera_zoom_in``.
        memory_motion_cue_pixels: ``ours`` / ``gt_gate`` with ``pose_memory``: > 0 feeds the memory a
            :class:`~pamc_torchrl.modules.motion_cue.MotionCue` of this many changed pixels; 0: none.
        memory_track_prior_weight: ``ours`` / ``gt_gate`` with ``pose_memory``: the memory's ``track_prior_weight``
            (its estimate weighs the point it expected); 0: none.
        memory_zoom_is_minimum_range: ``ours`` / ``gt_gate`` with ``pose_memory``: the memory's
            ``zoom_is_minimum_range`` (a zoom says how far the person is at least).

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
                        ("onset_steps", onset_steps), ("hysteresis_threshold", hysteresis_threshold),
                        ("reacquire_threshold", reacquire_threshold)):
        if value is not None and policy_name != "ours":
            raise ValueError(f"{name}={value} relabels the learned switcher's answers: policy='ours' "
                             f"only, got policy={policy_name!r}")
    if policy_name == "ours":
        gate = {k: v for k, v in (("still_view_lags", still_view_lags), ("still_view_delta", still_view_delta))
                if v is not None}
        policy = make_phase2_policy(vision, switcher, pose, pose_memory=pose_memory, world=base.config,
                                    consensus_deg=consensus_deg, still_view_share=still_view_share,
                                    num_cameras=num_cameras, memory_start_at_aim=memory_start_at_aim,
                                    memory_after_horizon=memory_after_horizon, onset_steps=onset_steps,
                                    memory_search=memory_search, hysteresis_threshold=hysteresis_threshold,
                                    reacquire_threshold=reacquire_threshold,
                                    reacquire_after_steps=reacquire_after_steps, zoom_tolerance=zoom_tolerance,
                                    zoom_one_camera_zoom_in=zoom_one_camera_zoom_in,
                                    memory_motion_cue_pixels=memory_motion_cue_pixels,
                                    memory_track_prior_weight=memory_track_prior_weight,
                                    memory_zoom_is_minimum_range=memory_zoom_is_minimum_range, **gate)
    elif policy_name == "gt_gate":
        policy = make_gt_gate_policy(vision, switcher, pose, pose_memory=pose_memory, world=base.config,
                                     memory_start_at_aim=memory_start_at_aim,
                                     memory_after_horizon=memory_after_horizon, memory_search=memory_search,
                                     zoom_tolerance=zoom_tolerance, zoom_one_camera_zoom_in=zoom_one_camera_zoom_in,
                                     memory_motion_cue_pixels=memory_motion_cue_pixels, num_cameras=num_cameras,
                                     memory_track_prior_weight=memory_track_prior_weight,
                                     memory_zoom_is_minimum_range=memory_zoom_is_minimum_range)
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


@torch.no_grad()
def evaluate_two_stage(tracker: str, scenario: str, *, episodes: int, num_cameras: int, seed: int,
                       max_steps: int = 500, device: str | torch.device = "cpu", return_rollout: bool = False,
                       early_termination: bool | None = None,
                       ) -> dict[str, Any] | tuple[dict[str, Any], TensorDictBase]:
    """A two-stage baseline on every camera of ``episodes`` SAPIEN worlds.

    Each camera's OpenCV ``tracker`` (one of :data:`~pamc_torchrl.modules.two_stage.TRACKER_NAMES`) starts from
    the ground-truth box of the first frame (the person's segmentation box) and is never re-initialised; the
    heuristic controller turns its box into actions. The worlds and starts are those of any other runner with the
    same ``seed``.

    Args:
        tracker: the OpenCV tracker's name.
        scenario, episodes, num_cameras, seed, max_steps, device, return_rollout, early_termination: see
            :func:`evaluate_gated_system`.

    Returns:
        :func:`~pamc_torchrl.evaluation.metrics.tracking_metrics` output (``per_controller`` is empty: there is no
        gate), plus ``episodes`` and ``two_stage``: the tracker's counters.
    """
    if tracker not in TRACKER_NAMES:
        raise ValueError(f"tracker={tracker!r}; valid: {TRACKER_NAMES}")
    base = make_base_env("sapien", scenario, num_envs=episodes, num_cameras=num_cameras, max_steps=max_steps,
                         seed=seed, device=device, early_termination=early_termination)
    try:
        policy = TwoStageTracker.from_env(base, tracker)
        rollout = TransformedEnv(base, InitTracker()).rollout(max_steps, policy, break_when_any_done=False)
    finally:
        base.close()
    metrics = tracking_metrics(rollout)
    metrics["episodes"] = episodes
    metrics["two_stage"] = dict(policy.stats)
    return (metrics, rollout) if return_rollout else metrics


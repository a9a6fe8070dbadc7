"""Phase 2 of the paper: the vision controller and the learned switcher, pose controller frozen.

* :func:`make_phase2_policy`: ``SwitchGatedPolicy(vision=VisionController actor,
  switcher=LearnedSwitcher, pose=frozen PoseController actor)``, the full system ("ours").
* :class:`DAggerPolicy`: the imitation warm start (not in the paper). It runs the gated policy,
  writes the VirtualTracker's action as the label ``("agents", "oracle_action")`` and executes,
  per camera-step, the oracle's action with probability ``beta`` and the learner's otherwise
  (DAgger's beta-mixture); :class:`ImitationLoss` is the cross-entropy of the vision logits to
  that label.
* :func:`save_phase2_checkpoint` / :func:`resume_phase2` / :func:`export_vision_system` /
  :func:`load_vision_system`: the files of a run and the shipped model (vision controller and
  switcher in one file), on top of :mod:`pamc_torchrl.training.checkpoint`.
* :func:`evaluate_vision_system`: ``ours`` (full system) or ``sv`` (vision controller alone)
  on a SAPIEN map, with the paper's metrics and the switcher's accuracy against ``gt_visible``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import InteractionType, TensorDictModuleBase, set_interaction_type
from tensordict.utils import NestedKey
from torchrl.objectives import LossModule

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.metrics import switcher_scores, tracking_metrics, valid_step_mask
from pamc_torchrl.modules.oracle import VirtualTracker
from pamc_torchrl.modules.policy import VISION_SIDE, SwitchGatedPolicy
from pamc_torchrl.modules.pose import PoseController, make_pose_actor
from pamc_torchrl.modules.switcher import SWITCH_PROB_THRESHOLD, GroundTruthSwitcher, LearnedSwitcher
from pamc_torchrl.modules.vision import VisionController, VisionControllerConfig, make_vision_actor
from pamc_torchrl.objectives import GatedA2CLoss
from pamc_torchrl.training.checkpoint import (
    CheckpointError,
    TrainingState,
    check_model_config,
    load_weights,
    load_checkpoint,
    save_checkpoint,
)
from pamc_torchrl.training.rollouts import make_base_env, make_tracking_env

__all__ = [
    "VISION_SYSTEM_KIND", "POLICIES", "ABLATION_POLICIES", "ImitationLoss", "DAggerPolicy", "VisionA2CLoss", "make_phase2_policy", "make_sv_policy",
    "make_gt_gate_policy", "warm_start_vision_system",
    "freeze", "save_phase2_checkpoint", "resume_phase2", "export_vision_system", "load_vision_system",
    "evaluate_vision_system", "evaluate_shipped_vision_system", "switcher_accuracy", "phase2_batch_statistics",
    "plot_vision_curve", "dagger_to_a2c_frames",
]

VISION_SYSTEM_KIND = "vision_system"
"""Checkpoint kind: vision controller + learned switcher (``model`` and ``switcher`` state dicts)."""

POLICIES: tuple[str, ...] = ("ours", "sv", "gt_gate", "mv", "sv_p")
"""``ours``: vision controller + learned switcher + frozen pose controller; ``sv``: vision controller alone;
``gt_gate``: ours with the ground-truth visibility as the gate (the learned switcher still runs, for its accuracy);
``mv`` / ``sv_p``: the Table-1 ablations, a vision controller with that ``head`` on every camera."""
ABLATION_POLICIES: tuple[str, ...] = ("mv", "sv_p")
"""Systems whose vision controller has an ablation head (``VisionControllerConfig.head``)."""


class ImitationLoss(LossModule):
    """Cross-entropy of the vision logits to the VirtualTracker's action, on visible camera-steps.

    Reads logits already computed with gradients (the caller ran the vision controller over
    the batch) and the label ``("agents", "oracle_action")`` written by :class:`DAggerPolicy`.
    Only camera-steps where the target is visible count by default: elsewhere the image holds no
    information about where the target is, and the pose controller drives those cameras.

    The oracle's labels are dominated by "keep still" once a camera is centred on the target, and
    a plain cross-entropy then first learns that prior (its argmax is "keep still" everywhere);
    ``class_weighting="balanced"`` weights each counted camera-step by the inverse frequency of
    its label in the batch (every present action counts equally), which makes the rarer, informative
    corrections count from the start.

    Args:
        only_visible: count only camera-steps with ``gt_visible`` (else all).
        coeff: factor of ``loss_imitation``.
        class_weighting: ``"none"`` or ``"balanced"``.

    Returns (``forward``): ``loss_imitation`` and the detached ``imitation_accuracy``
    (argmax of the logits equals the label, on the counted camera-steps).
    """

    @dataclass
    class _AcceptedKeys:
        """Keys.

        Attributes:
            logits: the vision controller's logits ``(*lead, N, A)``.
            target: the oracle's action ``(*lead, N)``.
            visible: ground-truth visibility ``(*lead, N, 1)``.
        """

        logits: NestedKey = keys.VISION_LOGITS
        target: NestedKey = keys.ORACLE_ACTION
        visible: NestedKey = keys.GT_VISIBLE

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys

    CLASS_WEIGHTINGS: tuple[str, ...] = ("none", "balanced")

    def __init__(self, *, only_visible: bool = True, coeff: float = 1.0, class_weighting: str = "none") -> None:
        super().__init__()
        if class_weighting not in self.CLASS_WEIGHTINGS:
            raise ValueError(f"class_weighting={class_weighting!r}; valid: {self.CLASS_WEIGHTINGS}")
        self.class_weighting = class_weighting
        self.only_visible = bool(only_visible)
        self.register_buffer("coeff", torch.tensor(float(coeff)))

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        pass

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        logits = tensordict.get(self.tensor_keys.logits)
        target = tensordict.get(self.tensor_keys.target).reshape(logits.shape[:-1])
        ce = torch.nn.functional.cross_entropy(logits.flatten(0, -2), target.flatten(), reduction="none")
        if self.only_visible:
            mask = tensordict.get(self.tensor_keys.visible).reshape(target.shape).to(ce.dtype).flatten()
        else:
            mask = torch.ones_like(ce)
        count = mask.sum().clamp_min(1.0)
        weight = mask
        if self.class_weighting == "balanced":
            flat = target.flatten()
            per_class = torch.zeros(logits.shape[-1], dtype=ce.dtype, device=ce.device).index_add_(0, flat, mask)
            present = (per_class > 0).sum().clamp_min(1)
            weight = mask * count / (present * per_class.clamp_min(1.0))[flat]
        loss = (ce * weight).sum() / weight.sum().clamp_min(torch.finfo(ce.dtype).tiny)
        with torch.no_grad():
            accuracy = ((logits.flatten(0, -2).argmax(-1) == target.flatten()).to(ce.dtype) * mask).sum() / count
        return TensorDict({"loss_imitation": self.coeff * loss, "imitation_accuracy": accuracy}, batch_size=[])


class DAggerPolicy(TensorDictModuleBase):
    """DAgger's beta-mixture of the VirtualTracker and the learner, over a camera group.

    Runs ``policy`` (the gated learner), writes the oracle's action to ``label_key`` and
    replaces the executed action by it on each camera-step with probability ``beta``
    (``beta = 1``: the oracle drives; ``beta = 0``: the learner drives, and the label still
    records what the oracle would have done, which is DAgger's data). The acting controller
    ``("agents", "controller")`` is left as the learner chose it.

    Args:
        policy: the learner (:class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy`).
        oracle: a :class:`~pamc_torchrl.modules.oracle.VirtualTracker` writing ``label_key``.
        beta: initial mixing probability.
        seed: seed of the mixture's generator.
    """

    def __init__(self, policy: SwitchGatedPolicy, oracle: VirtualTracker, beta: float = 1.0,
                 seed: int | None = None, label_key=keys.ORACLE_ACTION) -> None:
        super().__init__()
        if oracle.out_keys[0] != label_key:
            raise ValueError(f"the oracle must write {label_key}, it writes {oracle.out_keys}")
        self.policy = policy
        self.oracle = oracle
        self.label_key = label_key
        # A buffer, so that collectors' weight updates carry it to worker processes.
        self.register_buffer("mixing_probability", torch.tensor(float(beta)))
        self.in_keys = list(dict.fromkeys([*policy.in_keys, *oracle.in_keys]))
        self.out_keys = list(dict.fromkeys([*policy.out_keys, label_key]))
        self._generator = torch.Generator()
        if seed is not None:
            self._generator.manual_seed(int(seed))

    @property
    def beta(self) -> float:
        """Probability that the oracle's action is executed."""
        return float(self.mixing_probability)

    @beta.setter
    def beta(self, value: float) -> None:
        if not 0.0 <= float(value) <= 1.0:
            raise ValueError(f"beta={value} must be in [0, 1]")
        self.mixing_probability.fill_(float(value))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.policy(tensordict)
        tensordict = self.oracle(tensordict)
        if self.beta > 0.0:
            action = tensordict.get(self.policy.action_key)
            label = tensordict.get(self.label_key)
            use_oracle = torch.rand(action.shape, generator=self._generator).to(action.device) < self.beta
            tensordict.set(self.policy.action_key, torch.where(use_oracle, label, action))
        return tensordict


class VisionA2CLoss(GatedA2CLoss):
    """:class:`~pamc_torchrl.objectives.GatedA2CLoss` for the vision controller.

    The same gated A2C, counted where the vision side acted (``trained_controller=1``), with the
    vision controller's value key as default (``GatedA2CLoss`` sets its default keys, the pose
    controller's value among them, before it builds the value estimator, so the key is changed
    here, in the keys dataclass, rather than with ``set_keys`` afterwards).
    """

    @dataclass
    class _AcceptedKeys(GatedA2CLoss._AcceptedKeys):
        """``GatedA2CLoss``'s keys with the vision controller's value.

        Attributes:
            value: the vision controller's value head.
        """

        value: NestedKey = keys.VISION_STATE_VALUE

    default_keys = _AcceptedKeys

    def __init__(self, actor_network, critic_network, *, trained_controller: int = VISION_SIDE, **kwargs) -> None:
        super().__init__(actor_network, critic_network, trained_controller=trained_controller, **kwargs)


def freeze(module: torch.nn.Module) -> torch.nn.Module:
    """Eval mode and no gradients (the frozen pose controller of phase 2)."""
    module.eval()
    for p in module.parameters():
        p.requires_grad_(False)
    return module


def make_phase2_policy(vision: VisionController, switcher: LearnedSwitcher,
                       pose: PoseController) -> SwitchGatedPolicy:
    """The full system: vision actor where the switcher says "visible", pose actor elsewhere."""
    return SwitchGatedPolicy(make_vision_actor(vision), switcher, make_pose_actor(pose))


class _AllVision(TensorDictModuleBase):
    """Labels every camera as seeing (the SV baseline: the vision controller drives every camera)."""

    def __init__(self, label_key=keys.SWITCH_LABEL, like_key=keys.VISION_STATE_VALUE) -> None:
        super().__init__()
        self.in_keys = [like_key]
        self.out_keys = [label_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        like = tensordict.get(self.in_keys[0])
        return tensordict.set(self.out_keys[0], torch.ones_like(like))


class _NoPose(TensorDictModuleBase):
    """A pose side that is never used (SV): proposes "keep still"."""

    def __init__(self, like_key=keys.VISION_ACTION, out_key=keys.POSE_ACTION) -> None:
        super().__init__()
        self.in_keys = [like_key]
        self.out_keys = [out_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return tensordict.set(self.out_keys[0], torch.zeros_like(tensordict.get(self.in_keys[0])))


def make_sv_policy(vision: VisionController, switcher: LearnedSwitcher | None = None) -> SwitchGatedPolicy:
    """SV: the vision controller drives every camera.

    With ``switcher`` its prediction is still computed (for its accuracy) but not used.
    """
    parts = [make_vision_actor(vision)]
    if switcher is not None:
        parts.append(switcher)

    from tensordict.nn import TensorDictSequential

    vision_side = TensorDictSequential(*parts) if len(parts) > 1 else parts[0]
    return SwitchGatedPolicy(vision_side, _AllVision(), _NoPose())


# ---------------------------------------------------------------------- checkpoints


def make_gt_gate_policy(vision: VisionController, switcher: LearnedSwitcher, pose: PoseController) -> SwitchGatedPolicy:
    """Ours with the ideal gate: ``gt_visible`` picks the controller (an evaluation reference).

    The learned switcher still runs on the vision side, so its ``switch_prob`` (and accuracy)
    is reported for the same episodes; its label is then replaced by the ground truth.
    """
    from tensordict.nn import TensorDictSequential

    return SwitchGatedPolicy(TensorDictSequential(make_vision_actor(vision), switcher), GroundTruthSwitcher(),
                             make_pose_actor(pose))


def _payload(vision: VisionController, switcher: LearnedSwitcher, **extra) -> dict[str, Any]:
    return {"model_config": asdict(vision.config), "model": vision.state_dict(),
            "switcher_config": switcher.config, "switcher": switcher.state_dict(), **extra}


def save_phase2_checkpoint(path: str | os.PathLike, *, vision: VisionController, switcher: LearnedSwitcher,
                           optimizer: torch.optim.Optimizer, state: TrainingState, config: Mapping[str, Any],
                           generators: Mapping[str, torch.Tensor]) -> Path:
    """Writes everything a phase-2 run needs to continue (atomically)."""
    return save_checkpoint(path, _payload(vision, switcher, optimizer=optimizer.state_dict(), state=state.to_dict(),
                                          config=dict(config), generators=dict(generators)),
                           kind=VISION_SYSTEM_KIND)


def resume_phase2(path: str | os.PathLike, *, vision: VisionController, switcher: LearnedSwitcher,
                  optimizer: torch.optim.Optimizer) -> tuple[TrainingState, dict[str, Any]]:
    """Loads a phase-2 training checkpoint into the modules and the optimiser.

    Raises:
        CheckpointError: unreadable, other kind or architecture, or no optimiser state.
    """
    data = load_checkpoint(path, kind=VISION_SYSTEM_KIND)
    check_model_config(_jsonable(data["model_config"]), _jsonable(asdict(vision.config)),
                       source=f"checkpoint {str(path)!r}")
    check_model_config(data["switcher_config"], switcher.config, source=f"checkpoint {str(path)!r} (switcher)")
    if "optimizer" not in data or "state" not in data:
        raise CheckpointError(f"checkpoint {str(path)!r} is an exported model without optimiser state; it cannot be "
                              "resumed (start a new run, or resume from <output_dir>/checkpoint.pt)")
    _load_weights(vision, switcher, data, path)
    try:
        optimizer.load_state_dict(data["optimizer"])
    except (ValueError, KeyError) as err:
        raise CheckpointError(f"the optimiser state in {str(path)!r} does not fit this optimiser: {err}") from err
    return TrainingState.from_dict(data["state"]), data


def export_vision_system(path: str | os.PathLike, vision: VisionController, switcher: LearnedSwitcher, *,
                         config: Mapping[str, Any], summary: Mapping[str, Any]) -> Path:
    """The slim shippable file: both modules' weights and architectures, settings, summary."""
    vision_state = {k: v.detach().clone() for k, v in vision.state_dict().items()}
    switcher_state = {k: v.detach().clone() for k, v in switcher.state_dict().items()}
    return save_checkpoint(path, {"model_config": asdict(vision.config), "model": vision_state,
                                  "switcher_config": switcher.config, "switcher": switcher_state,
                                  "config": dict(config), "summary": dict(summary)}, kind=VISION_SYSTEM_KIND)


def load_vision_system(path: str | os.PathLike, map_location: str | torch.device = "cpu", *,
                       head: str | None = None) -> tuple[VisionController, LearnedSwitcher, dict[str, Any]]:
    """The vision controller and switcher of a training checkpoint or an exported file (eval mode).

    Args:
        path: the file.
        map_location: device of the weights.
        head: the action head the caller needs (``"own"``: the full system's vision controller;
            ``"mv"`` / ``"sv_p"``: an ablation); ``None`` accepts any.

    Raises:
        CheckpointError: unreadable file, another kind of model, another head than ``head``,
            or weights that do not fit the stored architecture.
    """
    data = load_checkpoint(path, kind=VISION_SYSTEM_KIND, map_location=map_location)
    saved_head = data["model_config"].get("head", "own")
    if head is not None and saved_head != head:
        raise CheckpointError(
            f"checkpoint {str(path)!r} holds a vision controller with head={saved_head!r}, not head={head!r}"
            + (" (an ablation; evaluate it with policy=" + saved_head + ")" if saved_head != "own" else "")
            + ". Point to a checkpoint trained with model.head=" + head)
    try:
        vision = VisionController(VisionControllerConfig(**data["model_config"]))
        switcher = LearnedSwitcher(**data["switcher_config"])
    except (TypeError, ValueError) as err:
        raise CheckpointError(f"checkpoint {str(path)!r} has an invalid architecture: {err}") from err
    _load_weights(vision, switcher, data, path)
    return vision.eval(), switcher.eval(), data


def _load_weights(vision: VisionController, switcher: LearnedSwitcher, data: Mapping[str, Any], path) -> None:
    load_weights(vision, data["model"], what="the vision controller", source=repr(str(path)))
    load_weights(switcher, data["switcher"], what="the switcher", source=repr(str(path)))


def warm_start_vision_system(path: str | os.PathLike, vision: VisionController, switcher: LearnedSwitcher,
                             map_location: str | torch.device = "cpu") -> list[str]:
    """Copies every weight of a vision-system file whose name and shape fit (e.g. the CNN + LSTM
    of the shipped controller into an ablation with another head).

    Returns:
        the names of the parameters and buffers that kept their fresh initialisation.

    Raises:
        CheckpointError: unreadable file, or not even the CNN fits (another image size or CNN).
    """
    data = load_checkpoint(path, kind=VISION_SYSTEM_KIND, map_location=map_location)
    fresh = []
    for prefix, module, saved in (("", vision, data["model"]), ("switcher.", switcher, data["switcher"])):
        own = module.state_dict()
        fits = {k: v for k, v in saved.items() if k in own and own[k].shape == v.shape}
        if prefix == "" and not any(".cnn." in k for k in fits):
            raise CheckpointError(f"no CNN weight of {str(path)!r} fits this vision controller "
                                  f"(model_config there: {data['model_config']})")
        module.load_state_dict(fits, strict=False)
        fresh += [prefix + k for k in own if k not in fits]
    return fresh


def _jsonable(config: Mapping[str, Any]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in config.items()}


# ---------------------------------------------------------------------- statistics and evaluation


def switcher_accuracy(rollout: TensorDictBase, valid: torch.Tensor | None = None,
                      threshold: float = SWITCH_PROB_THRESHOLD) -> dict[str, float]:
    """:func:`~pamc_torchrl.evaluation.metrics.switcher_scores` of a ``(B, T)`` rollout, as floats.

    The switcher's own prediction (``switch_prob`` above ``threshold``, which callers take from
    the switcher: ``LearnedSwitcher.threshold``) is scored, so the figure is the same whether the
    label drove the cameras (``ours``) or not (``sv``, ``gt_gate``).

    Args:
        rollout: with ``("agents", "switch_prob")`` and ``("agents", "gt_visible")``.
        valid: ``(B, T)`` steps that count (``None``: all).
        threshold: the switcher's probability threshold.
    """
    said = rollout.get(keys.SWITCH_PROB).squeeze(-1) > threshold
    truth = rollout.get(keys.GT_VISIBLE).squeeze(-1)
    counted = None if valid is None else valid[..., None].expand(truth.shape)
    return {k: float(v) for k, v in switcher_scores(said, truth, counted).items()}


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

    Returns:
        :func:`~pamc_torchrl.evaluation.metrics.tracking_metrics` figures plus the switcher's
        accuracy against ``gt_visible`` (:func:`switcher_accuracy`), ``episodes`` and ``policy``.
    """
    if policy_name not in POLICIES:
        raise ValueError(f"policy={policy_name!r}; valid: {POLICIES}")
    if policy_name in ("ours", "gt_gate"):
        if pose is None:
            raise ValueError(f"policy={policy_name!r} needs the pose controller")
        policy = (make_phase2_policy if policy_name == "ours" else make_gt_gate_policy)(vision, switcher, pose)
    elif policy_name in ABLATION_POLICIES and vision.config.head != policy_name:
        raise ValueError(f"policy={policy_name!r} needs a vision controller with head={policy_name!r}; this one has "
                         f"head={vision.config.head!r} (train it with recipes/train_vision.py model.head={policy_name})")
    else:
        policy = make_sv_policy(vision, switcher)
    base = make_base_env("sapien", scenario, num_envs=episodes, num_cameras=num_cameras, max_steps=max_steps,
                         seed=seed, device=device, **dict(env_kwargs or {}))
    env = make_tracking_env(base, policy)
    try:
        with set_interaction_type(InteractionType.DETERMINISTIC):
            rollout = env.rollout(max_steps, policy, break_when_any_done=False)
    finally:
        env.close()
    metrics = tracking_metrics(rollout)
    valid = valid_step_mask(rollout.get(("next", "done")))
    metrics.update(switcher_accuracy(rollout, valid, threshold=switcher.threshold))
    metrics["episodes"] = episodes
    metrics["policy"] = policy_name
    return (metrics, rollout) if return_rollout else metrics


def dagger_to_a2c_frames(log: dict[str, list[float]]) -> list[float]:
    """Frames of a phase-2 log (``read_csv_log`` of ``metrics.csv``) where DAgger hands over to A2C.

    The switch is where the logged ``dagger_stage`` flag drops from 1 to 0, not where beta reaches
    0: a DAgger stage may run with beta 0 (the learner driving alone) and still imitate.
    """
    stage, frames = log.get("dagger_stage", []), log.get("frames", [])
    return [f for f, d, d_next in zip(frames, stage, stage[1:]) if d > 0 and d_next == 0]


def plot_vision_curve(csv_path: str | os.PathLike, png_path: str | os.PathLike, *,
                      title: str = "Phase 2: vision controller + learned switcher (SAPIEN random_room)") -> Path:
    """Training batch and periodic evaluation of a phase-2 run versus frames.

    Left: Mean Error of all cameras in the training batches (random_room) and of the
    deterministic evaluations per map. Right: switcher accuracy (training batch, evaluation) and
    the imitation accuracy of the DAgger stage.

    Args:
        csv_path: the ``metrics.csv`` of ``recipes/train_vision.py``.
        png_path: the figure.
        title: figure title.
    """
    import math

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pamc_torchrl.training.csvlog import read_csv_log
    from pamc_torchrl.training.plots import _SMOOTHING_WINDOW, _smooth, save_figure

    log = read_csv_log(csv_path)
    frames = [f / 1e3 for f in log["frames"]]
    fig, (ax_e, ax_s) = plt.subplots(1, 2, figsize=(11, 4))
    ax_e.plot(frames, _smooth(log["error_all_deg"], _SMOOTHING_WINDOW), label="train batch, all cameras", alpha=0.7)
    ax_e.plot(frames, _smooth(log["error_vision_deg"], _SMOOTHING_WINDOW), label="train batch, vision-driven",
              alpha=0.7)
    for key in log:
        if key.startswith("eval_") and key.endswith("_error_deg"):
            points = [(f, v) for f, v in zip(frames, log[key]) if not math.isnan(v)]
            if points:
                ax_e.plot(*zip(*points), marker="o", ms=3, label=f"{key[5:-10]} (eval, deterministic)")
    switch = [f / 1e3 for f in dagger_to_a2c_frames(log)]
    for ax in (ax_e, ax_s):
        for f in switch:
            ax.axvline(f, color="grey", ls="--", lw=1)
    ax_e.set_xlabel("frames (k world-steps; dashed: DAgger -> A2C)")
    ax_e.set_ylabel("Mean Error (deg)")
    ax_e.legend(fontsize=7)
    ax_e.grid(alpha=0.3)
    ax_s.plot(frames, _smooth(log["batch_switcher_accuracy"], _SMOOTHING_WINDOW), label="switcher, train batch")
    ax_s.plot(frames, _smooth(log["imitation_accuracy"], _SMOOTHING_WINDOW), label="imitation accuracy (DAgger)")
    ax_s.plot(frames, _smooth(log["vision_fraction"], _SMOOTHING_WINDOW), label="vision-driven share", alpha=0.6)
    for key in log:
        if key.startswith("eval_") and key.endswith("_switcher_accuracy"):
            points = [(f, v) for f, v in zip(frames, log[key]) if not math.isnan(v)]
            if points:
                ax_s.plot(*zip(*points), marker="o", ms=3, label=f"switcher, {key[5:-18]} (eval)")
    ax_s.set_ylim(0, 1)
    ax_s.set_xlabel("frames (k world-steps)")
    ax_s.legend(fontsize=7)
    ax_s.grid(alpha=0.3)
    return save_figure(fig, title, png_path)


def evaluate_shipped_vision_system(policy_name: str, vision_checkpoint: str | os.PathLike,
                                   pose_checkpoint: str | os.PathLike, scenario: str, *, episodes: int, seed: int,
                                   max_steps: int, num_cameras: int, device: str | torch.device = "cpu",
                                   return_rollout: bool = False, early_termination: bool | None = None
                                   ) -> dict[str, Any] | tuple[dict[str, Any], TensorDictBase]:
    """:func:`evaluate_vision_system` with the models of checkpoint files (``recipes/evaluate.py``).

    The images are rendered as the vision controller was trained: its ``image_size``, and the
    shader and shadows of the training settings stored in the file. ``early_termination`` is the
    env's rule (``None``: the map's default, off on the test maps; ``False`` on random_room makes
    a validation set whose episodes, like the test maps', run on after the target is lost).
    """
    head = policy_name if policy_name in ABLATION_POLICIES else "own"
    vision, switcher, data = load_vision_system(vision_checkpoint, map_location=device, head=head)
    pose = None
    if policy_name in ("ours", "gt_gate"):
        from pamc_torchrl.training.phase1 import load_pose_controller

        pose, _ = load_pose_controller(pose_checkpoint, map_location=device)
        freeze(pose.to(device))
    env_settings = dict(data.get("config", {}).get("env", {}))
    kwargs = {"resolution": tuple(vision.config.image_size), "shader": env_settings.get("shader", "minimal"),
              "shadows": bool(env_settings.get("shadows", False)), "early_termination": early_termination}
    return evaluate_vision_system(policy_name, vision.to(device), switcher.to(device), pose, scenario,
                                  episodes=episodes, seed=seed, max_steps=max_steps, num_cameras=num_cameras,
                                  env_kwargs=kwargs, device=device, return_rollout=return_rollout)

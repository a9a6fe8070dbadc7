"""Typed settings of the phase-1 training and evaluation recipes.

The values live in ``recipes/conf/*.yaml`` (Hydra); these dataclasses are their schema:
:func:`train_pose_config` / :func:`evaluate_config` merge a Hydra/OmegaConf config (or a plain
dict) into them, which rejects unknown keys and wrong types, and the same settings can be
built in Python without Hydra (``TrainPoseConfig(env=EnvSettings(num_envs=64))``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

from omegaconf import DictConfig, OmegaConf

from pamc_torchrl.modules.memory import MEMORY_AFTER_HORIZON
from pamc_torchrl.modules.pose import PoseControllerConfig
from pamc_torchrl.training.collectors import CollectorBackend
from pamc_torchrl.evaluation.protocol import VALIDATION_SCENARIOS, VALIDATION_SEED, check_selection_maps
from pamc_torchrl.validation import (InvalidValueError, check_choice, check_device, check_float, check_int,
                                     check_optional_bool, check_positive, check_seed)
from pamc_torchrl.world.maps import MAP_FILE_SUFFIXES, get_scenario, import_scenario_modules

if TYPE_CHECKING:
    from pamc_torchrl.training.system import SystemSpec

ENV_KINDS: tuple[str, ...] = ("pose", "sapien")
"""``env=`` / ``env.kind=`` values: the analytic pose env or the SAPIEN-rendered one."""
CRITIC_LOSSES: tuple[str, ...] = ("l2", "l1", "smooth_l1")
"""``loss.loss_critic_type`` values (TorchRL's ``distance_loss``)."""

__all__ = [
    "EnvSettings", "SwitcherSettings", "LossSettings", "ImitationSettings", "AuxiliarySettings", "OptimSettings", "CollectorSettings",
    "EvalSettings", "CheckpointSettings", "TrainPoseConfig", "EvaluateConfig",
    "train_pose_config", "evaluate_config", "merge_settings", "map_label", "to_dict",
]


@dataclass
class EnvSettings:
    """Training env.

    Attributes:
        kind: ``"pose"`` (phase 1 trains on the analytic env).
        scenario: training map.
        num_envs: parallel worlds.
        num_cameras: cameras per world.
        max_steps: episode length.
    """

    kind: str = "pose"
    scenario: str = "random_room"
    num_envs: int = 64
    num_cameras: int = 4
    max_steps: int = 500

    def __post_init__(self) -> None:
        check_choice("env.kind", self.kind, ENV_KINDS)
        get_scenario(self.scenario)
        check_int("env.num_envs", self.num_envs, minimum=1)
        check_int("env.num_cameras", self.num_cameras, minimum=2)
        check_int("env.max_steps", self.max_steps, minimum=1)


@dataclass
class FalseSeeingSettings:
    """False "seeing" labels in phase 1 (see :class:`~pamc_torchrl.modules.switchers.FalseSeeingSwitcher`).

    Attributes:
        enabled: add them (needs ``switcher.mode=occlusion``).
        start_on_loss: probability of a false episode on the step a camera loses the target.
        start_probability: probability of one on any other hidden camera-step.
        short_mean_steps: mean length of a short episode.
        long_mean_steps: mean length of a long episode.
        long_fraction: share of long episodes.
        drift: per-step probability of a random action (else keep still) while falsely seeing.
    """

    enabled: bool = False
    start_on_loss: float = 0.5
    start_probability: float = 0.03
    short_mean_steps: float = 2.0
    long_mean_steps: float = 60.0
    long_fraction: float = 0.1
    drift: float = 0.2

    def __post_init__(self) -> None:
        for name in ("start_on_loss", "start_probability", "long_fraction", "drift"):
            check_float(f"switcher.false_seeing.{name}", getattr(self, name), minimum=0.0, maximum=1.0)
        for name in ("short_mean_steps", "long_mean_steps"):
            check_float(f"switcher.false_seeing.{name}", getattr(self, name), minimum=1.0)


@dataclass
class SwitcherSettings:
    """Random switcher of phase 1 (see :class:`~pamc_torchrl.modules.switchers.RandomSwitcher`).

    Attributes:
        mode: ``"episode"`` (blind set drawn at reset), ``"step"`` (redrawn every step) or ``"occlusion"``
            (blind = the cameras the env says cannot see the target; :class:`~pamc_torchrl.modules.switchers.RandomSwitcher`).
        min_blind: fewest blind cameras per episode.
        max_blind: most blind cameras per episode (``None``: ``num_cameras - 1``).
        see_probability: per-step probability of seeing (step mode).
        false_seeing: false "seeing" episodes on top of the occlusion labels (occlusion mode).
    """

    mode: str = "episode"
    min_blind: int = 1
    max_blind: int | None = None
    see_probability: float = 0.5
    false_seeing: FalseSeeingSettings = field(default_factory=FalseSeeingSettings)

    def __post_init__(self) -> None:
        from pamc_torchrl.modules.switchers import SWITCH_MODES

        check_choice("switcher.mode", self.mode, SWITCH_MODES)
        check_int("switcher.min_blind", self.min_blind, minimum=0)
        if self.max_blind is not None:
            check_int("switcher.max_blind", self.max_blind, minimum=self.min_blind)
        check_float("switcher.see_probability", self.see_probability, minimum=0.0, maximum=1.0)
        if self.false_seeing.enabled and self.mode != "occlusion":
            raise ValueError(f"switcher.false_seeing.enabled=true needs switcher.mode=occlusion (the false labels are "
                             f"added to the ground-truth ones), got switcher.mode={self.mode!r}")


@dataclass
class LossSettings:
    """Gated A2C (see :class:`~pamc_torchrl.objectives.GatedA2CLoss`).

    Attributes:
        gamma: discount (authors: 0.9).
        lmbda: GAE lambda.
        entropy_coeff: entropy bonus (authors: 0.01).
        critic_coeff: value loss weight.
        normalize_advantage: standardise advantages over the masked camera-steps.
        loss_critic_type: ``"l2"``, ``"l1"`` or ``"smooth_l1"``.
    """

    gamma: float = 0.9
    lmbda: float = 1.0
    entropy_coeff: float = 0.01
    critic_coeff: float = 0.5
    normalize_advantage: bool = True
    loss_critic_type: str = "l2"

    def __post_init__(self) -> None:
        check_float("loss.gamma", self.gamma, minimum=0.0, maximum=1.0)
        check_float("loss.lmbda", self.lmbda, minimum=0.0, maximum=1.0)
        check_float("loss.entropy_coeff", self.entropy_coeff, minimum=0.0)
        check_float("loss.critic_coeff", self.critic_coeff, minimum=0.0)
        check_choice("loss.loss_critic_type", self.loss_critic_type, CRITIC_LOSSES)


@dataclass
class ImitationSettings:
    """Optional DAgger term beside the gated loss (not in the paper; :class:`~pamc_torchrl.objectives.ImitationLoss`).

    The trained controller also maximises the likelihood of the VirtualTracker's action on the
    camera-steps it drives, with a weight that decays linearly from ``coeff`` to
    ``final_coeff`` over ``decay_frames``.

    Attributes:
        coeff: initial weight (0: plain gated A2C, the authors' method; 5: the shipped recipe).
        final_coeff: weight after ``decay_frames``.
        decay_frames: world-steps of the linear decay.
    """

    coeff: float = 5.0
    final_coeff: float = 5.0
    decay_frames: int = 1_000_000

    def weight(self, frames: int) -> float:
        """The weight after ``frames`` world-steps."""
        progress = min(max(frames / max(self.decay_frames, 1), 0.0), 1.0)
        return self.coeff + (self.final_coeff - self.coeff) * progress


@dataclass
class AuxiliarySettings:
    """Auxiliary loss of the pose controller (not in the paper; see :class:`~pamc_torchrl.objectives.TargetEstimateLoss`).

    Attributes:
        target_coeff: weight of the regression of the ray readout's target estimate on the
            ground-truth target position (0: off; 1: the shipped recipe).
    """

    target_coeff: float = 1.0


@dataclass
class OptimSettings:
    """Adam.

    Attributes:
        lr: learning rate (authors: 1e-3; the shipped recipe: 2e-3).
        lr_final_fraction: the rate decays linearly to ``lr * lr_final_fraction`` at the end.
        max_grad_norm: gradient clipping norm.
        eps: Adam epsilon.
    """

    lr: float = 2e-3
    lr_final_fraction: float = 0.1
    max_grad_norm: float = 50.0
    eps: float = 1e-5

    def __post_init__(self) -> None:
        check_positive("optim.lr", self.lr)
        check_float("optim.lr_final_fraction", self.lr_final_fraction, minimum=0.0, maximum=1.0)
        check_positive("optim.max_grad_norm", self.max_grad_norm)
        check_positive("optim.eps", self.eps)


@dataclass
class CollectorSettings(CollectorBackend):
    """Data collection: how much, and where the env workers run.

    The worker fields (``backend``, ``num_workers``, ``ray_address``, ``ray_num_cpus``,
    ``ray_num_gpus``, ``ray_memory_gib``) are those of
    :class:`~pamc_torchrl.training.collectors.CollectorBackend`; with several workers each runs
    ``env.num_envs`` worlds, so one batch holds ``num_workers x num_envs x rollout_steps`` frames.

    Attributes:
        rollout_steps: steps per world per iteration (authors: 20).
        total_frames: world-steps to train for (camera-steps = frames x cameras).
        max_wall_time_s: stop earlier after this much training time (``None``: no limit).
        worker_threads: torch threads in each worker process.
    """

    rollout_steps: int = 20
    total_frames: int = 1_000_000
    max_wall_time_s: float | None = 600.0
    worker_threads: int = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        check_int("collector.rollout_steps", self.rollout_steps, minimum=1)
        check_int("collector.total_frames", self.total_frames, minimum=1)
        if self.max_wall_time_s is not None:
            check_positive("collector.max_wall_time_s", self.max_wall_time_s)
        check_int("collector.worker_threads", self.worker_threads, minimum=1)

    @property
    def workers(self) -> int:
        """Env workers (1 for ``single``)."""
        return 1 if self.backend == "single" else self.num_workers

    @property
    def batch_workers(self) -> int:
        """Env workers whose rollouts one yielded batch holds (1 for ``single`` and ``sync=False``)."""
        return self.workers if self.sync else 1

    def backend_settings(self) -> CollectorBackend:
        """Just the :class:`~pamc_torchrl.training.collectors.CollectorBackend` part."""
        return CollectorBackend(**{f.name: getattr(self, f.name) for f in fields(CollectorBackend)})


@dataclass
class EvalSettings:
    """Periodic deterministic evaluation on the validation maps (it picks ``best.pt``).

    Episodes run on after the target is lost. Held-out test maps are refused
    (:mod:`pamc_torchrl.evaluation.protocol`).

    Attributes:
        every_iters: evaluate every this many iterations (and at the end); 0: only at the end.
        scenarios: maps (validation only; default the first of ``VALIDATION_SCENARIOS``, random_room).
        episodes: episodes per map (parallel worlds).
        max_steps: episode length.
        num_cameras: cameras per world.
        seed: env/switcher seed (fixed, so the figures are comparable along the run).
    """

    every_iters: int = 100
    scenarios: list[str] = field(default_factory=lambda: list(VALIDATION_SCENARIOS[:1]))
    episodes: int = 8
    max_steps: int = 500
    num_cameras: int = 4
    seed: int = VALIDATION_SEED

    def __post_init__(self) -> None:
        check_int("eval.every_iters", self.every_iters, minimum=0)
        for scenario in self.scenarios:
            get_scenario(scenario)
        check_selection_maps("eval.scenarios", self.scenarios)
        check_int("eval.episodes", self.episodes, minimum=1)
        check_int("eval.max_steps", self.max_steps, minimum=1)
        check_int("eval.num_cameras", self.num_cameras, minimum=2)
        check_seed("eval.seed", self.seed, allow_none=False)


@dataclass
class CheckpointSettings:
    """Checkpoints.

    Attributes:
        every_iters: write ``<output_dir>/checkpoint.pt`` every this many iterations (and at the end).
        export_path: at the end, also write the slim model file (no optimiser) here; ``None``: don't.
    """

    every_iters: int = 100
    export_path: str | None = None

    def __post_init__(self) -> None:
        check_int("checkpoint.every_iters", self.every_iters, minimum=1)


@dataclass
class TrainPoseConfig:
    """Settings of ``recipes/train_pose.py``.

    Attributes:
        seed: seed of torch, the env and the switcher.
        output_dir: checkpoint, CSV log and plot go here.
        resume: continue from ``<output_dir>/checkpoint.pt``.
        device: torch device.
        num_threads: torch CPU threads (keep 1-2 on a shared 2-core machine).
        progress: show a tqdm bar.
        scenario_modules: modules (or ``.py`` files) that register maps and kinds, imported first
            (in this process and in every worker); ``scenario=`` may name their maps.
    """

    seed: int = 0
    output_dir: str = "runs/train_pose"
    resume: bool = False
    device: str = "cpu"
    num_threads: int = 1
    progress: bool = True
    scenario_modules: list[str] = field(default_factory=list)
    env: EnvSettings = field(default_factory=EnvSettings)
    switcher: SwitcherSettings = field(default_factory=SwitcherSettings)
    model: PoseControllerConfig = field(default_factory=PoseControllerConfig)
    loss: LossSettings = field(default_factory=LossSettings)
    imitation: ImitationSettings = field(default_factory=ImitationSettings)
    auxiliary: AuxiliarySettings = field(default_factory=AuxiliarySettings)
    optim: OptimSettings = field(default_factory=OptimSettings)
    collector: CollectorSettings = field(default_factory=CollectorSettings)
    eval: EvalSettings = field(default_factory=EvalSettings)
    checkpoint: CheckpointSettings = field(default_factory=CheckpointSettings)

    def __post_init__(self) -> None:
        check_run_settings(self)


@dataclass
class EvaluateConfig:
    """Settings of ``recipes/evaluate.py``.

    Attributes:
        policy: ``pose``, ``oracle``, ``hold_still``, ``random`` or ``triangulation``: what drives
            the blind cameras of the phase-1 system (the seeing ones follow the VirtualTracker);
            ``ours`` (full phase-2 system), ``sv`` (vision controller alone) or ``gt_gate`` (ours with
            the ground-truth gate): ``env=sapien`` only.
        env: ``pose`` (or ``sapien``).
        scenario: map.
        episodes: episodes (parallel worlds).
        seed: env and switcher seed.
        num_cameras: cameras per world.
        max_steps: episode length.
        system: the system file of ``policy=ours`` / ``gt_gate`` / ``sv`` (its parts and settings:
            :mod:`pamc_torchrl.training.system`; default the shipped ``checkpoints/system.yaml``). The settings
            below that are ``None`` by default take the file's value; set, they override it (:meth:`system_spec`).
        checkpoint: the pose controller (``policy=pose``, and the pose side of ``ours`` / ``gt_gate``);
            ``None``: the system file's.
        vision_checkpoint: the vision-system file (vision controller + its own switcher) of ``ours`` / ``sv`` /
            ``gt_gate`` in place of the system file's (its own switcher then, unless ``switcher_checkpoint``
            says otherwise), or an ablation's (``mv`` / ``sv_p``); ``None``: the system file's (the ablations:
            ``checkpoints/ablation_{policy}.pt``).
        switcher_checkpoint: a switcher file (``recipes/train_switcher.py``) in place of the system file's
            switcher; a crop switcher makes the env render its crop; ``own``: the vision file's own;
            ``None``: the system file's.
        output_dir: ``metrics.json`` goes here.
        switcher: the random blind-camera draw.
        device: torch device.
        num_threads: torch CPU threads.
        record: write the first episode (world 0) as a rerun recording to this ``.rrd`` path.
        video: write the first episode's camera mosaic to this ``.mp4`` path.
        early_termination: end episodes once fewer than two cameras track (``None``: the map's
            default: on for random_room, off on the test maps).
        pose_memory: where no camera of a world has seen for a few steps, aim every camera at the last
            seen target moved on at its velocity (:class:`~pamc_torchrl.modules.memory.LastSeenMemory`);
            only for policies with a pose side (``pose``, the baselines, ``ours``, ``gt_gate``).
            ``None``: the system file's memory for ``ours`` / ``gt_gate``, off for the phase-1 policies.
        scenario_modules: modules (or ``.py`` files) that register maps and kinds, imported first;
            ``scenario=`` may name their maps, or be a map file (``.yaml`` / ``.json``).
        consensus_deg: ``policy=ours``: a camera the switcher calls seeing whose axis is this many
            degrees off the other seeing cameras' target estimate is relabelled blind
            (:class:`~pamc_torchrl.modules.switchers.ConsensusGate`); ``None``: off.
        still_view: ``policy=ours``: a camera the switcher calls seeing whose view is the same as one of its
            last ``still_view_lags`` views is relabelled blind (:class:`~pamc_torchrl.modules.switchers.StillViewGate`);
            ``None``: as the system file says, ``false``: off, ``true``: on.
        still_view_share: the gate's ``max_changed_share``: the view counts as the same when at most this
            share of its pixels changed (0: none); ``None``: the system file's (or the gate's default, 0).
        still_view_lags: the steps back the gate compares a view with; ``None``: the system file's (or the
            gate's default, 1 to 8).
        memory_start_at_aim: with the memory (``pose_memory``), start each episode from the point the cameras
            aim at (``LastSeenMemory.start_at_aim``); ``None``: the system file's (phase-1 policies: its default).
        memory_after_horizon: with the memory, who drives once no camera has seen the person for longer than its
            horizon: ``pose`` (the pose controller, the paper's rule) or ``vision`` (the vision controller searches;
            the vision policies only); ``None``: the system file's (phase-1 policies: ``pose``).
        memory_motion_cue_pixels: ``policy=ours`` / ``gt_gate``: where no camera is called seeing, a camera that
            stood still while this many of its pixels changed gives the memory its estimate
            (:class:`~pamc_torchrl.modules.motion_cue.MotionCue`; 0: off); ``None``: the system file's.
        memory_track_prior_weight: with the memory, the weight of the point it expected in its estimate from the
            seeing cameras (``LastSeenMemory.track_prior_weight``; 0: off); ``None``: the system file's (phase-1
            policies: 0).
        memory_zoom_is_minimum_range: with the memory, a seeing camera's zoom says how far the person is at least
            (``LastSeenMemory.zoom_is_minimum_range``; ``false``: how far they are); ``None``: the system file's
            (phase-1 policies: ``false``).
        switcher_threshold: ``env=sapien``: the probability above which the learned switcher says "visible",
            in place of the system file's (``None``: the file's, else the one stored in the switcher's file).
        onset_steps: ``policy=ours``: a camera is seeing only from this many consecutive "seeing" labels on
            (:class:`~pamc_torchrl.modules.switchers.OnsetGate`, after the still-view gate); ``None``: off.
    """

    policy: str = "pose"
    env: str = "pose"
    scenario: str = "garden"
    episodes: int = 20
    seed: int = 0
    num_cameras: int = 4
    max_steps: int = 500
    system: str = "checkpoints/system.yaml"
    checkpoint: str | None = None
    vision_checkpoint: str | None = None
    switcher_checkpoint: str | None = None
    output_dir: str = "runs/evaluate"
    switcher: SwitcherSettings = field(default_factory=SwitcherSettings)
    device: str = "cpu"
    num_threads: int = 1
    record: str | None = None
    video: str | None = None
    early_termination: bool | None = None
    scenario_modules: list[str] = field(default_factory=list)
    pose_memory: bool | None = None
    consensus_deg: float | None = None
    still_view: bool | None = None
    still_view_share: float | None = None
    still_view_lags: list[int] | None = None
    memory_start_at_aim: bool | None = None
    memory_after_horizon: str | None = None
    memory_motion_cue_pixels: int | None = None
    memory_track_prior_weight: float | None = None
    memory_zoom_is_minimum_range: bool | None = None
    switcher_threshold: float | None = None
    onset_steps: int | None = None

    def __post_init__(self) -> None:
        check_choice("env", self.env, ENV_KINDS)
        if self.consensus_deg is not None:
            check_float("consensus_deg", self.consensus_deg, minimum=1e-6)
        if self.still_view_share is not None:
            check_float("still_view_share", self.still_view_share, minimum=0.0, maximum=0.999)
        if self.still_view_lags is not None:
            if not self.still_view_lags:
                raise InvalidValueError("still_view_lags=[] must name one or more step counts >= 1, e.g. [1, 2]")
            for i, lag in enumerate(self.still_view_lags):
                check_int(f"still_view_lags[{i}]", lag, minimum=1, hint="steps back the view is compared with")
        for name in ("still_view_share", "still_view_lags"):
            if getattr(self, name) is not None and self.still_view is False:
                raise InvalidValueError(f"{name}={getattr(self, name)} sets StillViewGate, which still_view=false "
                                        "turns off")
        if self.memory_start_at_aim is not None and not self._may_use_memory():
            raise InvalidValueError(f"memory_start_at_aim={self.memory_start_at_aim} sets LastSeenMemory's start; "
                                    f"policy={self.policy} runs without it here (pose_memory={self.pose_memory}; "
                                    "the system file's for ours / gt_gate, pose_memory=true for the phase-1 policies)")
        if self.memory_after_horizon is not None:
            check_choice("memory_after_horizon", self.memory_after_horizon, MEMORY_AFTER_HORIZON)
            if not self._may_use_memory():
                raise InvalidValueError(f"memory_after_horizon={self.memory_after_horizon} sets what LastSeenMemory "
                                        f"does after its horizon; policy={self.policy} runs without it here "
                                        f"(pose_memory={self.pose_memory})")
            if self.memory_after_horizon == "vision" and self.policy not in ("ours", "gt_gate"):
                raise InvalidValueError(f"memory_after_horizon=vision hands lost cameras to the vision controller: "
                                        f"policy=ours or gt_gate only, got policy={self.policy}")
        if self.memory_motion_cue_pixels is not None:
            check_int("memory_motion_cue_pixels", self.memory_motion_cue_pixels, minimum=0,
                      hint="changed pixels a still camera needs to cue the memory; 0: off")
            if self.policy not in ("ours", "gt_gate") or self.pose_memory is False:
                raise InvalidValueError(f"memory_motion_cue_pixels={self.memory_motion_cue_pixels} feeds the memory "
                                        "from the rendered images: policy=ours or gt_gate with the memory only, got "
                                        f"policy={self.policy}, pose_memory={self.pose_memory}")
        if self.memory_track_prior_weight is not None:
            check_float("memory_track_prior_weight", self.memory_track_prior_weight, minimum=0.0)
            if not self._may_use_memory():
                raise InvalidValueError(f"memory_track_prior_weight={self.memory_track_prior_weight} weighs "
                                        f"LastSeenMemory's expected point; policy={self.policy} runs without it here "
                                        f"(pose_memory={self.pose_memory})")
        if check_optional_bool("memory_zoom_is_minimum_range", self.memory_zoom_is_minimum_range):
            if not self._may_use_memory():
                raise InvalidValueError("memory_zoom_is_minimum_range=true sets how LastSeenMemory reads the zoom; "
                                        f"policy={self.policy} runs without it here (pose_memory={self.pose_memory})")
        if self.switcher_threshold is not None:
            check_float("switcher_threshold", self.switcher_threshold, minimum=0.001, maximum=0.999)
        if self.onset_steps is not None:
            check_int("onset_steps", self.onset_steps, minimum=1, hint="consecutive seeing labels a camera needs")
        for name, on in (("consensus_deg", self.consensus_deg is not None), ("still_view", self.still_view is True),
                         ("still_view_share", self.still_view_share is not None),
                         ("still_view_lags", self.still_view_lags is not None),
                         ("onset_steps", self.onset_steps is not None)):
            if on and self.policy != "ours":
                raise InvalidValueError(f"{name}={getattr(self, name)} relabels the learned switcher's answers: "
                                        f"policy=ours only, got policy={self.policy}")
        get_scenario(self.scenario)
        check_int("episodes", self.episodes, minimum=1, hint="one parallel world per episode")
        check_seed("seed", self.seed, allow_none=False)
        check_int("num_cameras", self.num_cameras, minimum=2)
        check_int("max_steps", self.max_steps, minimum=1)
        check_device("device", self.device)
        check_int("num_threads", self.num_threads, minimum=1)

    def _may_use_memory(self) -> bool:
        """Whether the pose side may run with LastSeenMemory: ``ours`` / ``gt_gate`` unless ``pose_memory=false``
        (their system file says whether it does), the phase-1 policies with ``pose_memory=true``."""
        if self.policy in MEMORY_SYSTEMS:
            return self.pose_memory is not False
        return self.pose_memory is True

    def system_spec(self) -> SystemSpec:
        """The :class:`~pamc_torchrl.training.system.SystemSpec` that ``policy=ours`` / ``gt_gate`` / ``sv`` / ``mv`` /
        ``sv_p`` evaluate: ``system``'s file with this config's overrides.

        ``vision_checkpoint`` replaces the vision file (and, unless ``switcher_checkpoint`` is set, the switcher by
        that file's own); ``switcher_checkpoint`` (a file or ``own``) and ``switcher_threshold`` the switcher (the
        file's ``switcher.exposure`` is kept: it is how the system feeds a switcher, not part of one);
        ``checkpoint`` the pose controller; ``pose_memory=false`` turns the memory off, ``true`` or a ``memory_*``
        setting on; ``still_view=false`` the still-view gate off, ``true`` or a ``still_view_*`` setting on;
        ``onset_steps`` and ``consensus_deg`` turn those gates on. An ablation (``mv`` / ``sv_p``) is its own file
        (``vision_checkpoint``, default ``checkpoints/ablation_{policy}.pt``) with that file's switcher.

        Raises:
            SystemFileError: the system file is missing or invalid.
        """
        from dataclasses import replace

        from pamc_torchrl.training.system import (OWN_SWITCHER, ConsensusGateSpec, GatesSpec, MemorySpec,
                                                  OnsetGateSpec, StillViewGateSpec, SwitcherSpec, load_system_spec)

        spec = load_system_spec(self.system)
        switcher = spec.switcher
        vision = spec.vision
        if self.policy in ("mv", "sv_p"):
            vision = self.vision_checkpoint or f"checkpoints/ablation_{self.policy}.pt"
            switcher = SwitcherSpec(file=OWN_SWITCHER)
            spec = replace(spec, gates=GatesSpec(), memory=None)
        elif self.vision_checkpoint is not None and Path(self.vision_checkpoint).resolve() != Path(vision).resolve():
            vision = self.vision_checkpoint  # another vision: its own switcher, still exposed as the file says
            switcher = SwitcherSpec(file=OWN_SWITCHER, exposure=spec.switcher.exposure)
        if self.switcher_checkpoint is not None:
            switcher = SwitcherSpec(file=self.switcher_checkpoint, exposure=spec.switcher.exposure)
        if self.switcher_threshold is not None:
            switcher = replace(switcher, threshold=self.switcher_threshold)
        memory = spec.memory
        if self.pose_memory is False:
            memory = None
        elif (self.pose_memory is True or self.memory_start_at_aim is not None or self.memory_after_horizon is not None
              or self.memory_motion_cue_pixels is not None or self.memory_track_prior_weight is not None
              or self.memory_zoom_is_minimum_range is not None):
            memory = memory or MemorySpec()
            if self.memory_start_at_aim is not None:
                memory = replace(memory, start_at_aim=self.memory_start_at_aim)
            if self.memory_after_horizon is not None:
                memory = replace(memory, after_horizon=self.memory_after_horizon)
            if self.memory_motion_cue_pixels is not None:
                memory = replace(memory, motion_cue_pixels=self.memory_motion_cue_pixels)
            if self.memory_track_prior_weight is not None:
                memory = replace(memory, track_prior_weight=float(self.memory_track_prior_weight))
            if self.memory_zoom_is_minimum_range is not None:
                memory = replace(memory, zoom_is_minimum_range=self.memory_zoom_is_minimum_range)
        gates = spec.gates
        still = gates.still_view
        if self.still_view is False:
            still = None
        elif self.still_view is True or self.still_view_share is not None or self.still_view_lags is not None:
            still = still or StillViewGateSpec()
            if self.still_view_share is not None:
                still = replace(still, max_changed_share=self.still_view_share)
            if self.still_view_lags is not None:
                still = replace(still, lags=tuple(self.still_view_lags))
        gates = replace(gates, still_view=still,
                        onset=gates.onset if self.onset_steps is None else OnsetGateSpec(self.onset_steps),
                        consensus=gates.consensus if self.consensus_deg is None
                        else ConsensusGateSpec(self.consensus_deg))
        return replace(spec, vision=vision, pose=self.checkpoint or spec.pose, switcher=switcher, gates=gates,
                       memory=memory)

    def pose_checkpoint(self) -> str:
        """The pose controller's file: ``checkpoint``, else the system file's."""
        if self.checkpoint is not None:
            return self.checkpoint
        from pamc_torchrl.training.system import load_system_spec

        return load_system_spec(self.system).pose


MEMORY_SYSTEMS: tuple[str, ...] = ("ours", "gt_gate")
"""The phase-2 systems with a pose side: their system file says whether it runs with
:class:`~pamc_torchrl.modules.memory.LastSeenMemory`; with the phase-1 policies, ``pose_memory=true`` applies it."""


def map_label(scenario: str) -> str:
    """A scenario's short name for folder names: a map file's stem, else the name itself.

    Registered as the OmegaConf resolver ``${map_label:...}`` (``recipes/conf/evaluate.yaml``).
    """
    scenario = str(scenario)
    return Path(scenario).stem if scenario.lower().endswith(MAP_FILE_SUFFIXES) else scenario


OmegaConf.register_new_resolver("map_label", map_label, replace=True)


def check_run_settings(cfg: Any) -> None:
    """The fields every training recipe has: ``seed``, ``device``, ``num_threads``."""
    check_seed("seed", cfg.seed, allow_none=False)
    check_device("device", cfg.device)
    check_int("num_threads", cfg.num_threads, minimum=1)


def merge_settings(schema: type, cfg: Any) -> Any:
    """``schema`` (a settings dataclass) filled from a Hydra config or a dict, validated.

    Unknown keys and wrong types are errors; Hydra's own ``hydra`` node is ignored; the config's
    ``scenario_modules`` are imported first, so that its scenarios can name the maps they register.
    """
    base = OmegaConf.structured(schema)
    if cfg is not None:
        if not isinstance(cfg, DictConfig):
            cfg = OmegaConf.create(cfg)
        cfg = OmegaConf.masked_copy(cfg, [k for k in cfg.keys() if k != "hydra"]) if "hydra" in cfg else cfg
        if cfg.get("scenario_modules"):
            import_scenario_modules(list(cfg.scenario_modules))
        base = OmegaConf.merge(base, cfg)
    return OmegaConf.to_object(base)


def train_pose_config(cfg: DictConfig | dict | None = None) -> TrainPoseConfig:
    """Validated :class:`TrainPoseConfig` from a Hydra config or a dict (unknown keys are errors)."""
    return merge_settings(TrainPoseConfig, cfg)


def evaluate_config(cfg: DictConfig | dict | None = None) -> EvaluateConfig:
    """Validated :class:`EvaluateConfig` from a Hydra config or a dict (unknown keys are errors)."""
    return merge_settings(EvaluateConfig, cfg)


def to_dict(settings: Any) -> dict[str, Any]:
    """Plain nested dict of a settings dataclass (for checkpoints and JSON)."""
    return asdict(settings)

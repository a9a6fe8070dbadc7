"""Typed settings of the phase-2 recipe (``recipes/train_vision.py``, ``recipes/conf/train_vision.yaml``).

Reuses the phase-1 setting groups of :mod:`pamc_torchrl.training.config` where they mean the
same thing (loss, optimiser, collector, evaluation, checkpoints) with phase-2 defaults, and adds
the SAPIEN env, the two models, the switcher loss, the DAgger warm start and the A2C part's critic
warm-up and regulariser.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import torch
from omegaconf import DictConfig

from pamc_torchrl.modules.vision import VisionControllerConfig
from pamc_torchrl.training.augment import PhotometricAugment
from pamc_torchrl.training.config import (
    CheckpointSettings,
    CollectorSettings,
    EvalSettings,
    LossSettings,
    OptimSettings,
    merge_settings,
    check_run_settings,
)
from pamc_torchrl.validation import InvalidValueError, check_bool, check_choice, check_float, check_int, check_positive
from pamc_torchrl.world.maps import get_scenario

SHADERS: tuple[str, ...] = ("minimal", "default")
"""SAPIEN camera shaders the SAPIEN env is tested with."""
CLASS_WEIGHTINGS: tuple[str, ...] = ("fixed", "balanced")
IMITATION_WEIGHTINGS: tuple[str, ...] = ("none", "balanced")
AUTOCAST_MODES: tuple[str, ...] = ("auto", "bf16", "none")
"""``compute.autocast`` choices."""
REGULARIZERS: tuple[str, ...] = ("none", "kl", "imitation")
"""``a2c.regularizer`` choices."""
REGULARIZER_DECAYS: tuple[str, ...] = ("linear", "exponential", "constant")
"""``a2c.regularizer_decay`` choices."""

__all__ = ["ComputeSettings", "ScheduleSettings", "SapienEnvSettings", "SwitcherModelSettings", "SwitcherLossSettings", "DAggerSettings",
           "A2CSettings", "TrainVisionConfig", "train_vision_config"]


@dataclass
class SapienEnvSettings:
    """SAPIEN training (and evaluation) env.

    Attributes:
        scenario: training map.
        num_envs: worlds in the process (one SAPIEN scene each).
        num_cameras: cameras per world.
        max_steps: episode length.
        resolution: ``[height, width]`` in pixels (authors: 80 x 80).
        shader: ``"minimal"`` (fast) or ``"default"``.
        shadows: sun shadows (a third slower).
        early_termination: end a training episode once fewer than two cameras still track
            (the env's rule); ``None`` keeps the scenario's default (on for the training
            map). ``False`` lets training see what the held-out maps show all the time:
            cameras that lost the target for hundreds of steps, looking far from it.
        aim_kick_probability, aim_kick_deg: training-time disturbances that turn a camera
            away from the target (:class:`~pamc_torchrl.world.WorldConfig`); 0 = off.
    """

    scenario: str = "random_room"
    num_envs: int = 4
    num_cameras: int = 4
    max_steps: int = 500
    resolution: list[int] = field(default_factory=lambda: [80, 80])
    shader: str = "minimal"
    shadows: bool = False
    early_termination: bool | None = None
    aim_kick_probability: float = 0.0
    aim_kick_deg: list[float] = field(default_factory=lambda: [30.0, 90.0])

    def __post_init__(self) -> None:
        get_scenario(self.scenario)
        check_int("env.num_envs", self.num_envs, minimum=1)
        check_int("env.num_cameras", self.num_cameras, minimum=2)
        check_int("env.max_steps", self.max_steps, minimum=1)
        if len(self.resolution) != 2:
            raise InvalidValueError(f"env.resolution={list(self.resolution)} is not allowed: expected [height, width]")
        for r in self.resolution:
            check_int("env.resolution", r, minimum=1, hint="[height, width] in pixels")
        check_choice("env.shader", self.shader, SHADERS)
        check_float("env.aim_kick_probability", self.aim_kick_probability, minimum=0.0, maximum=1.0)


@dataclass
class SwitcherModelSettings:
    """The learned switcher (see :class:`~pamc_torchrl.modules.switchers.LearnedSwitcher`).

    Attributes:
        hidden_sizes: MLP widths (authors: 256-256).
        threshold: probability above which a camera counts as seeing.
        detach_features: stop the BCE gradient at psi.
    """

    hidden_sizes: list[int] = field(default_factory=lambda: [256, 256])
    threshold: float = 0.5
    detach_features: bool = False

    def __post_init__(self) -> None:
        for width in self.hidden_sizes:
            check_int("switcher.hidden_sizes", width, minimum=1)
        check_float("switcher.threshold", self.threshold, minimum=0.0, maximum=1.0)


@dataclass
class SwitcherLossSettings:
    """BCE of the switcher (see :class:`~pamc_torchrl.objectives.SwitcherLoss`).

    Attributes:
        coeff: weight of ``loss_switcher``.
        class_weighting: ``"fixed"`` or ``"balanced"``.
        positive_weight: weight of visible camera-steps (fixed).
        negative_weight: weight of hidden camera-steps (fixed).
    """

    coeff: float = 1.0
    class_weighting: str = "balanced"
    positive_weight: float = 1.0
    negative_weight: float = 1.0

    def __post_init__(self) -> None:
        check_float("switcher_loss.coeff", self.coeff, minimum=0.0)
        check_choice("switcher_loss.class_weighting", self.class_weighting, CLASS_WEIGHTINGS)
        check_float("switcher_loss.positive_weight", self.positive_weight, minimum=0.0)
        check_float("switcher_loss.negative_weight", self.negative_weight, minimum=0.0)


@dataclass
class DAggerSettings:
    """Imitation warm start from the VirtualTracker (not in the paper).

    Attributes:
        frames: world-steps of DAgger before A2C takes over (0: no warm start, pure A2C).
        beta_start: probability that the oracle's action is executed, at the start.
        beta_end: the same at the end of the warm start (linear in frames).
        only_visible: imitation counted on visible camera-steps only; ``None`` (default): ``True``
            for the paper's controller (the switcher hands hidden steps to the pose side),
            ``False`` for the ablations ``model.head=mv|sv_p`` (their vision side acts on every camera).
        replay_batches: DAgger aggregates data: the last this many rollouts are kept and replayed.
        updates_per_iteration: gradient steps per collected rollout (the first on the new one).
        coeff: weight of ``loss_imitation``.
        lr: Adam learning rate during the warm start (supervised, so larger than A2C's).
        class_weighting: imitation cross-entropy weighting, ``"none"`` or ``"balanced"`` (inverse
            label frequency; the oracle mostly says "keep still").
        photometric: > 0: the views of every DAgger update pass through
            :class:`~pamc_torchrl.training.augment.PhotometricAugment` of this strength, one draw per
            camera sequence (dim, low-contrast, noisy views that rendered training worlds rarely show);
            0: the rendered views as they are.
    """

    frames: int = 0
    beta_start: float = 1.0
    beta_end: float = 0.0
    only_visible: bool | None = None
    replay_batches: int = 32
    updates_per_iteration: int = 4
    coeff: float = 1.0
    lr: float = 3e-4
    class_weighting: str = "none"
    photometric: float = 0.0

    def __post_init__(self) -> None:
        check_int("dagger.frames", self.frames, minimum=0)
        check_float("dagger.beta_start", self.beta_start, minimum=0.0, maximum=1.0)
        check_float("dagger.beta_end", self.beta_end, minimum=0.0, maximum=1.0)
        check_int("dagger.replay_batches", self.replay_batches, minimum=1)
        check_int("dagger.updates_per_iteration", self.updates_per_iteration, minimum=1)
        check_float("dagger.coeff", self.coeff, minimum=0.0)
        check_positive("dagger.lr", self.lr)
        check_choice("dagger.class_weighting", self.class_weighting, IMITATION_WEIGHTINGS)
        check_float("dagger.photometric", self.photometric, minimum=0.0)
        if self.photometric > 0:
            try:
                PhotometricAugment(strength=self.photometric)
            except InvalidValueError as error:
                raise InvalidValueError(f"dagger.photometric={self.photometric!r}: {error}") from None


@dataclass
class A2CSettings:
    """The A2C part of a run (its world-steps after ``dagger.frames``): an optional critic warm-up, then the
    joint updates with an optional pull toward what imitation learned (neither is in the paper).

    Attributes:
        critic_warmup_frames: world-steps at the start of the A2C part during which only the vision controller's
            value head learns (its CNN, LSTM and action head and the switcher are frozen) from the critic loss on
            the current policy's rollouts, so that the joint updates start from a critic fitted to that policy's
            returns (DAgger never trains the value head); 0: no warm-up.
        critic_warmup_lr: Adam's learning rate during the warm-up (the value head alone).
        regularizer: beside the A2C loss in the joint updates, on the vision-driven camera-steps: ``"none"``;
            ``"kl"``: KL(start || current) toward the start policy
            (:class:`~pamc_torchrl.objectives.ReferencePolicyLoss`), a frozen copy of the vision controller taken
            at the first joint update (after DAgger and the warm-up, which changes only the value head; a resumed
            run reads it from its checkpoint); ``"imitation"``: DAgger's imitation term, the cross-entropy to the
            VirtualTracker's action (:class:`~pamc_torchrl.objectives.ImitationLoss` with ``dagger.only_visible``
            and ``dagger.class_weighting``).
        regularizer_coeff: its weight at the first joint update.
        regularizer_decay: ``"linear"`` (to 0 at ``regularizer_decay_frames``), ``"exponential"`` (halved every
            ``regularizer_decay_frames``) or ``"constant"``.
        regularizer_decay_frames: world-steps of the decay, counted from the first joint update.
    """

    critic_warmup_frames: int = 0
    critic_warmup_lr: float = 1e-3
    regularizer: str = "none"
    regularizer_coeff: float = 1.0
    regularizer_decay: str = "linear"
    regularizer_decay_frames: int = 20_000

    def __post_init__(self) -> None:
        check_int("a2c.critic_warmup_frames", self.critic_warmup_frames, minimum=0)
        check_positive("a2c.critic_warmup_lr", self.critic_warmup_lr)
        check_choice("a2c.regularizer", self.regularizer, REGULARIZERS)
        check_float("a2c.regularizer_coeff", self.regularizer_coeff, minimum=0.0)
        check_choice("a2c.regularizer_decay", self.regularizer_decay, REGULARIZER_DECAYS)
        check_int("a2c.regularizer_decay_frames", self.regularizer_decay_frames, minimum=1)

    def regularizer_weight(self, frames: int) -> float:
        """The regulariser's weight after ``frames`` world-steps of joint updates (0 with ``regularizer="none"``).

        Examples:
            >>> settings = A2CSettings(regularizer="kl", regularizer_coeff=2.0, regularizer_decay_frames=100)
            >>> [settings.regularizer_weight(f) for f in (0, 50, 100, 200)]
            [2.0, 1.0, 0.0, 0.0]
            >>> settings.regularizer_decay = "exponential"
            >>> [settings.regularizer_weight(f) for f in (0, 100, 200)]
            [2.0, 1.0, 0.5]
        """
        if self.regularizer == "none":
            return 0.0
        progress = max(frames, 0) / self.regularizer_decay_frames
        if self.regularizer_decay == "linear":
            return self.regularizer_coeff * max(1.0 - progress, 0.0)
        if self.regularizer_decay == "exponential":
            return self.regularizer_coeff * 0.5 ** progress
        return self.regularizer_coeff


@dataclass
class ComputeSettings:
    """How the vision controller's CNN computes, in the learner and in the collection policy.

    Neither changes what is learned per frame (the same updates on the same data); both change
    the speed (``recipes/benchmark.py suites=[phase2]``). Checkpoints do not store them:
    evaluation runs float32.

    Attributes:
        channels_last: NHWC images and conv weights (oneDNN's fast CPU layout).
        autocast: ``"bf16"`` runs the CNN under ``torch.autocast(dtype=torch.bfloat16)`` (the
            weights, the LSTM, the heads and the losses stay float32); ``"none"``: float32;
            ``"auto"``: ``bf16`` where the CPU has native bfloat16 (AVX-512 BF16 / AMX, as the CI
            machine), else ``none``. On a CUDA device ``auto`` is ``bf16``.
    """

    channels_last: bool = True
    autocast: str = "auto"

    def __post_init__(self) -> None:
        check_bool("compute.channels_last", self.channels_last)
        check_choice("compute.autocast", self.autocast, AUTOCAST_MODES)

    def autocast_dtype(self, device: str = "cpu") -> torch.dtype | None:
        """The dtype :meth:`~pamc_torchrl.modules.VisionNet.set_compute` gets (``None``: float32)."""
        if self.autocast == "none":
            return None
        if self.autocast == "bf16" or torch.device(device).type == "cuda":
            return torch.bfloat16
        return torch.bfloat16 if cpu_has_native_bf16() else None


def cpu_has_native_bf16() -> bool:
    """Whether oneDNN runs bfloat16 natively on this CPU (AVX-512 BF16 or AMX)."""
    try:
        return bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    except (AttributeError, RuntimeError):  # a torch built without oneDNN
        return False


@dataclass
class ScheduleSettings:
    """A curriculum of stages (:mod:`pamc_torchrl.training.schedule`); empty: one plain run.

    Attributes:
        name: the schedule's name (``recipes/conf/schedule/<name>.yaml``).
        stages: ``{name, note, settings}`` entries; ``settings`` replace the base config's for
            that stage (``dagger``, ``collector.total_frames``, ``env``, ...).
    """

    name: str = "none"
    stages: list[Any] = field(default_factory=list)

    def __post_init__(self) -> None:
        from pamc_torchrl.training.schedule import parse_stages

        parse_stages(self.stages)


@dataclass
class TrainVisionConfig:
    """Settings of ``recipes/train_vision.py``.

    Attributes:
        seed: seed of torch and the env.
        output_dir: checkpoint, CSV log and plot go here.
        resume: continue from ``<output_dir>/checkpoint.pt``.
        device: torch device.
        num_threads: torch CPU threads.
        progress: tqdm bar.
        pose_checkpoint: the shipped phase-1 pose controller (frozen).
        init_checkpoint: start a new run from the weights of this vision-system file wherever
            names and shapes fit (e.g. the shipped CNN + LSTM under an ablation head,
            ``model.head=mv``); ignored when resuming.
        scenario_modules: modules (or ``.py`` files) that register maps and kinds, imported first
            (here and in every worker).
    """

    seed: int = 0
    output_dir: str = "runs/train_vision"
    resume: bool = False
    device: str = "cpu"
    num_threads: int = 1
    progress: bool = True
    pose_checkpoint: str = "checkpoints/pose_controller.pt"
    init_checkpoint: str | None = None
    scenario_modules: list[str] = field(default_factory=list)
    env: SapienEnvSettings = field(default_factory=SapienEnvSettings)
    model: VisionControllerConfig = field(default_factory=VisionControllerConfig)
    switcher: SwitcherModelSettings = field(default_factory=SwitcherModelSettings)
    switcher_loss: SwitcherLossSettings = field(default_factory=SwitcherLossSettings)
    dagger: DAggerSettings = field(default_factory=DAggerSettings)
    a2c: A2CSettings = field(default_factory=A2CSettings)
    loss: LossSettings = field(default_factory=lambda: LossSettings(gamma=0.95, entropy_coeff=0.001))
    optim: OptimSettings = field(default_factory=lambda: OptimSettings(lr=1e-4))
    collector: CollectorSettings = field(default_factory=lambda: CollectorSettings(total_frames=200_000))
    eval: EvalSettings = field(default_factory=lambda: EvalSettings(every_iters=100, episodes=2, max_steps=100))
    checkpoint: CheckpointSettings = field(default_factory=lambda: CheckpointSettings(every_iters=20))
    compute: ComputeSettings = field(default_factory=ComputeSettings)
    schedule: ScheduleSettings = field(default_factory=ScheduleSettings)

    def __post_init__(self) -> None:
        check_run_settings(self)
        if self.a2c.critic_warmup_frames > 0 and self.dagger.frames >= self.collector.total_frames:
            raise InvalidValueError(
                f"a2c.critic_warmup_frames={self.a2c.critic_warmup_frames} is not allowed with no A2C part: "
                f"collector.total_frames={self.collector.total_frames} must exceed dagger.frames={self.dagger.frames} "
                "(or set a2c.critic_warmup_frames=0)")
        if self.dagger.only_visible is None:
            self.dagger.only_visible = self.model.head == "own"


def train_vision_config(cfg: DictConfig | dict | None = None) -> TrainVisionConfig:
    """Validated :class:`TrainVisionConfig` from a Hydra config or a dict (unknown keys are errors)."""
    return merge_settings(TrainVisionConfig, cfg)

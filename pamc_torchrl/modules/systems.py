"""The phase-2 systems as policies: the full system, its references and DAgger's behaviour policy.

* :func:`make_phase2_policy`: ``SwitchGatedPolicy(vision=VisionController actor,
  switcher=LearnedSwitcher, pose=frozen PoseController actor)``, the full system ("ours"), with its gates and
  memory as arguments (the shipped system's are data: ``checkpoints/system.yaml``, built by
  :func:`pamc_torchrl.load_system`).
* :func:`make_sv_policy` (vision on every camera: SV and the MV / SV+P ablations) and
  :func:`make_gt_gate_policy` (ours with the ground-truth visibility as the gate).
* :class:`DAggerPolicy`: the imitation warm start (not in the paper). It runs the gated policy,
  writes the VirtualTracker's action as the label ``("agents", "oracle_action")`` and executes,
  per camera-step, the oracle's action with probability ``beta`` and the learner's otherwise
  (DAgger's beta-mixture); :class:`~pamc_torchrl.objectives.ImitationLoss` is the cross-entropy
  of the vision logits to that label.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers import ConsensusGate
from pamc_torchrl.modules.switchers import STILL_VIEW_LAGS, StillViewGate
from pamc_torchrl.modules.switchers import HysteresisGate, OnsetGate, ReacquireGate
from pamc_torchrl.modules.memory import MEMORY_AFTER_HORIZON, LastSeenMemory
from pamc_torchrl.modules.motion_cue import MotionCue
from pamc_torchrl.modules.oracle import VirtualTracker
from pamc_torchrl.modules.policy import SwitchGatedPolicy
from pamc_torchrl.modules.pose import PoseController, make_pose_actor
from pamc_torchrl.modules.switchers import GroundTruthSwitcher, LearnedSwitcher
from pamc_torchrl.modules.vision import VisionController, make_vision_actor
from pamc_torchrl.modules.zoom_governor import ZoomGovernor
from pamc_torchrl.world.simulation import WorldConfig

__all__ = ["POLICIES", "ABLATION_POLICIES", "FULL_SYSTEM_HEAD", "check_full_system_head", "DAggerPolicy", "freeze",
           "make_phase2_policy", "make_pose_side", "make_sv_policy", "make_gt_gate_policy"]

POLICIES: tuple[str, ...] = ("ours", "sv", "gt_gate", "mv", "sv_p")
"""``ours``: vision controller + learned switcher + frozen pose controller; ``sv``: vision controller alone;
``gt_gate``: ours with the ground-truth visibility as the gate (the learned switcher still runs, for its accuracy);
``mv`` / ``sv_p``: the Table-1 ablations, a vision controller with that ``head`` on every camera."""
ABLATION_POLICIES: tuple[str, ...] = ("mv", "sv_p")
"""Systems whose vision controller has an ablation head (``VisionControllerConfig.head``)."""
FULL_SYSTEM_HEAD = "own"
"""The ``VisionControllerConfig.head`` of the full system's vision controller (each camera's own heads)."""


def check_full_system_head(vision: VisionController, builder: str) -> None:
    """Refuses a vision controller that is not the full system's (an MV or SV+P ablation).

    Args:
        vision: the vision controller handed to ``builder``.
        builder: the name of the function that checks it (for the message).

    Raises:
        ValueError: ``vision.config.head`` is not :data:`FULL_SYSTEM_HEAD`.
    """
    head = vision.config.head
    if head != FULL_SYSTEM_HEAD:
        hint = (f"; head={head!r} is the {head!r} ablation, which drives every camera: evaluate it with "
                f"make_sv_policy or policy={head!r}") if head in ABLATION_POLICIES else ""
        raise ValueError(f"{builder}: vision.config.head={head!r} is not allowed: the full system's vision "
                         f"controller has head={FULL_SYSTEM_HEAD!r} (load it with "
                         f"load_vision_system(path, head={FULL_SYSTEM_HEAD!r})){hint}")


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


def freeze(module: torch.nn.Module) -> torch.nn.Module:
    """Eval mode and no gradients (the frozen pose controller of phase 2)."""
    module.eval()
    for p in module.parameters():
        p.requires_grad_(False)
    return module


def make_pose_side(pose: PoseController, pose_memory: bool = False, world: WorldConfig | None = None,
                   memory_start_at_aim: bool | None = None, memory_after_horizon: str | None = None,
                   memory_search: Mapping[str, float] | None = None,
                   motion_cue: MotionCue | None = None,
                   track_prior_weight: float = 0.0,
                   zoom_is_minimum_range: bool = False) -> TensorDictModuleBase:
    """The pose controller's actor, wrapped in :class:`~pamc_torchrl.modules.memory.LastSeenMemory` if asked.

    ``world``: the env's constants (its rig and reward rule aim the memory's cameras; default ``WorldConfig()``).
    ``memory_start_at_aim``: the memory's ``start_at_aim`` (``None``: its default).
    ``memory_after_horizon``: one of :data:`MEMORY_AFTER_HORIZON` (``None``: ``"pose"``; ``"search"``: the memory's
    sweep, :func:`~pamc_torchrl.modules.memory.search_actions`); ``"vision"`` needs a policy
    whose vision side writes ``keys.VISION_ACTION`` before the pose side runs (:class:`SwitchGatedPolicy` does).
    ``memory_search``: with ``"search"``, the scan's ``amplitude_deg`` and ``period_steps`` (``None``: the memory's
    defaults).
    ``motion_cue``: the memory's ``motion_cue`` (needs ``pose_memory``; see :func:`make_motion_cue`).
    ``track_prior_weight``: the memory's ``track_prior_weight`` (needs ``pose_memory``; 0: off).
    ``zoom_is_minimum_range``: the memory's ``zoom_is_minimum_range`` (needs ``pose_memory``).
    """
    after = "pose" if memory_after_horizon is None else memory_after_horizon
    if after not in MEMORY_AFTER_HORIZON:
        raise ValueError(f"memory_after_horizon={memory_after_horizon!r}; valid: {MEMORY_AFTER_HORIZON} or None")
    actor = make_pose_actor(pose)
    if not pose_memory:
        if motion_cue is not None:
            raise ValueError("motion_cue feeds LastSeenMemory's estimate; pose_memory=False runs without the memory")
        if track_prior_weight:
            raise ValueError(f"track_prior_weight={track_prior_weight} weighs LastSeenMemory's expected point; "
                             "pose_memory=False runs without the memory")
        if zoom_is_minimum_range:
            raise ValueError("zoom_is_minimum_range=True sets how LastSeenMemory reads the zoom; pose_memory=False runs "
                             "without the memory")
        if after != "pose":
            raise ValueError(f"memory_after_horizon={after!r} sets what LastSeenMemory does after its horizon; "
                             "pose_memory=False runs without the memory")
        return actor
    world = world or WorldConfig()
    search = {f"search_{k}": v for k, v in (memory_search or {}).items()} if after == "search" else {}
    return LastSeenMemory(actor, rig=world.rig, reward=world.reward, start_at_aim=memory_start_at_aim,
                          after_horizon_key=keys.VISION_ACTION if after == "vision" else None,
                          search=after == "search", motion_cue=motion_cue, track_prior_weight=track_prior_weight,
                          zoom_is_minimum_range=zoom_is_minimum_range, **search)


def make_motion_cue(min_pixels: int, num_cameras: int | None, image_size: Sequence[int],
                    world: WorldConfig | None) -> MotionCue | None:
    """The :class:`~pamc_torchrl.modules.motion_cue.MotionCue` of ``min_pixels`` changed pixels for ``world``'s rig
    (``None`` where ``min_pixels`` is 0: no cue).

    Raises:
        ValueError: a cue without ``num_cameras`` (the env's cameras per world).
    """
    if not min_pixels:
        return None
    if num_cameras is None:
        raise ValueError(f"memory_motion_cue_pixels={min_pixels} needs num_cameras (the env's cameras per world)")
    return MotionCue(num_cameras, image_size, (world or WorldConfig()).rig, min_pixels=min_pixels)


def make_phase2_policy(vision: VisionController, switcher: LearnedSwitcher,
                       pose: PoseController, *, pose_memory: bool = False,
                       world: WorldConfig | None = None, consensus_deg: float | None = None,
                       still_view_share: float | None = None, num_cameras: int | None = None,
                       still_view_lags: Sequence[int] = STILL_VIEW_LAGS,
                       memory_start_at_aim: bool | None = None,
                       memory_after_horizon: str | None = None,
                       onset_steps: int | None = None, still_view_delta: float = 8.0,
                       memory_search: Mapping[str, float] | None = None,
                       hysteresis_threshold: float | None = None,
                       reacquire_threshold: float | None = None,
                       reacquire_after_steps: int = 3,
                       zoom_tolerance: float | None = None,
                       zoom_one_camera_zoom_in: bool = True,
                       memory_motion_cue_pixels: int = 0,
                       memory_track_prior_weight: float = 0.0,
                       memory_zoom_is_minimum_range: bool = False) -> SwitchGatedPolicy:
    """The full system: vision actor where the switcher says "visible", pose actor elsewhere.

    ``pose_memory``: once no camera of a world has been labelled as seeing for a few steps, aim every
    camera at the last seen target moved on at its velocity (:class:`~pamc_torchrl.modules.memory.LastSeenMemory`),
    with the rig and reward rule of ``world`` (the env's ``config``); ``memory_start_at_aim``: its ``start_at_aim``
    (``None``: its default); ``memory_after_horizon``, ``memory_search``: see :func:`make_pose_side`;
    ``memory_motion_cue_pixels``: > 0 gives the memory a :class:`~pamc_torchrl.modules.motion_cue.MotionCue` that
    needs this many changed pixels (needs ``pose_memory`` and ``num_cameras``; 0: no cue);
    ``memory_track_prior_weight``: the memory's ``track_prior_weight`` (its estimate weighs the point it expected);
    ``memory_zoom_is_minimum_range``: the memory's ``zoom_is_minimum_range`` (a zoom says how far the person is at
    least).
    ``consensus_deg``: wrap the switcher in :class:`~pamc_torchrl.modules.switchers.ConsensusGate` with this
    threshold (a seeing camera this far off the other seeing cameras' target estimate is relabelled blind).
    ``still_view_share``: wrap the switcher in :class:`~pamc_torchrl.modules.switchers.StillViewGate` with this
    ``max_changed_share`` (a seeing camera whose view is the same as one of its last few is relabelled blind);
    it needs ``num_cameras`` (the env's ``N``) and reads images of the vision controller's ``image_size``;
    ``still_view_lags``: the gate's ``lags`` (the steps back a view is compared with); ``still_view_delta``: its
    ``delta`` (a pixel changed when a channel moved by more than this, of 255).
    ``onset_steps``: wrap the switcher in :class:`~pamc_torchrl.modules.switchers.OnsetGate` (a camera is seeing
    only from this many consecutive "seeing" labels on; needs ``num_cameras``).
    ``hysteresis_threshold``: wrap the switcher in :class:`~pamc_torchrl.modules.switchers.HysteresisGate` with
    this ``keep_threshold`` (a camera that was seeing at the last step stays seeing while the switcher's probability
    is above it; needs ``num_cameras``).
    ``reacquire_threshold``: wrap the switcher in :class:`~pamc_torchrl.modules.switchers.ReacquireGate` with this
    ``lost_threshold`` (a camera of a world that the memory has counted unseen for ``reacquire_after_steps`` steps is
    seeing above it; needs ``pose_memory``).
    The gates in this order: hysteresis, reacquire, still view, onset, consensus.
    ``zoom_tolerance``: a seeing camera whose zoom is more than this off the reward's at the person's distance
    zooms toward it (:class:`~pamc_torchrl.modules.zoom_governor.ZoomGovernor`, with ``world``'s rig and reward);
    ``zoom_one_camera_zoom_in``: its ``one_camera_zoom_in``.

    Raises:
        ValueError: ``vision`` is not the full system's vision controller (its ``config.head`` is an
            ablation's, see :func:`check_full_system_head`), a gate lacks ``num_cameras``, or the reacquire gate
            lacks ``pose_memory``.
    """
    check_full_system_head(vision, "make_phase2_policy")
    if hysteresis_threshold is not None:
        if num_cameras is None:
            raise ValueError(f"hysteresis_threshold={hysteresis_threshold} needs num_cameras (the env's cameras per "
                             "world)")
        switcher = HysteresisGate(switcher, num_cameras, keep_threshold=hysteresis_threshold)
    if reacquire_threshold is not None:
        if not pose_memory:
            raise ValueError(f"reacquire_threshold={reacquire_threshold} needs pose_memory=True: the gate reads the "
                             "memory's count of the steps without a seeing camera")
        switcher = ReacquireGate(switcher, lost_threshold=reacquire_threshold, after_unseen_steps=reacquire_after_steps)
    if still_view_share is not None:
        if num_cameras is None:
            raise ValueError(f"still_view_share={still_view_share} needs num_cameras (the env's cameras per world)")
        switcher = StillViewGate(switcher, num_cameras, vision.config.image_size, max_changed_share=still_view_share,
                                 lags=still_view_lags, delta=still_view_delta)
    if onset_steps is not None:
        if num_cameras is None:
            raise ValueError(f"onset_steps={onset_steps} needs num_cameras (the env's cameras per world)")
        switcher = OnsetGate(switcher, num_cameras, steps=onset_steps)
    if consensus_deg is not None:
        switcher = ConsensusGate(switcher, threshold_deg=consensus_deg)
    return SwitchGatedPolicy(make_vision_actor(vision), switcher,
                             make_pose_side(pose, pose_memory, world, memory_start_at_aim, memory_after_horizon,
                                            memory_search, make_motion_cue(memory_motion_cue_pixels, num_cameras,
                                                                      vision.config.image_size, world),
                                            memory_track_prior_weight, memory_zoom_is_minimum_range),
                             vision_refiner=zoom_governor(zoom_tolerance, world, zoom_one_camera_zoom_in))


def zoom_governor(tolerance: float | None, world: WorldConfig | None,
                  one_camera_zoom_in: bool = True) -> ZoomGovernor | None:
    """The :class:`~pamc_torchrl.modules.zoom_governor.ZoomGovernor` at ``tolerance`` for ``world``'s rig and reward
    (defaults without a world); ``None`` for ``tolerance=None`` (off)."""
    if tolerance is None:
        return None
    world = world or WorldConfig()
    return ZoomGovernor(tolerance, rig=world.rig, reward=world.reward, one_camera_zoom_in=one_camera_zoom_in)


class _FilledLike(TensorDictModuleBase):
    """Writes ``out_key`` = ``fill`` in the shape and dtype of ``like_key`` (SV's fixed switcher and pose side)."""

    def __init__(self, fill: float, like_key, out_key) -> None:
        super().__init__()
        self.fill = fill
        self.in_keys = [like_key]
        self.out_keys = [out_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return tensordict.set(self.out_keys[0], torch.full_like(tensordict.get(self.in_keys[0]), self.fill))


def make_sv_policy(vision: VisionController, switcher: LearnedSwitcher | None = None) -> SwitchGatedPolicy:
    """SV: the vision controller drives every camera.

    With ``switcher`` its prediction is still computed (for its accuracy) but not used.
    """
    parts = [make_vision_actor(vision)]
    if switcher is not None:
        parts.append(switcher)

    from tensordict.nn import TensorDictSequential

    vision_side = TensorDictSequential(*parts) if len(parts) > 1 else parts[0]
    # every camera labelled as seeing; a pose side that is never used proposes "keep still"
    all_vision = _FilledLike(1, like_key=keys.VISION_STATE_VALUE, out_key=keys.SWITCH_LABEL)
    no_pose = _FilledLike(0, like_key=keys.VISION_ACTION, out_key=keys.POSE_ACTION)
    return SwitchGatedPolicy(vision_side, all_vision, no_pose)


# ---------------------------------------------------------------------- checkpoints


def make_gt_gate_policy(vision: VisionController, switcher: LearnedSwitcher, pose: PoseController, *,
                        pose_memory: bool = False, world: WorldConfig | None = None,
                        memory_start_at_aim: bool | None = None,
                        memory_after_horizon: str | None = None,
                        memory_search: Mapping[str, float] | None = None,
                        zoom_tolerance: float | None = None,
                        zoom_one_camera_zoom_in: bool = True,
                        memory_motion_cue_pixels: int = 0,
                        num_cameras: int | None = None,
                        memory_track_prior_weight: float = 0.0,
                        memory_zoom_is_minimum_range: bool = False) -> SwitchGatedPolicy:
    """Ours with the ideal gate: ``gt_visible`` picks the controller (an evaluation reference).
    ``zoom_tolerance``, ``zoom_one_camera_zoom_in``, ``memory_motion_cue_pixels`` (with ``num_cameras``),
    ``memory_track_prior_weight``, ``memory_zoom_is_minimum_range``: as in :func:`make_phase2_policy`.

    The learned switcher still runs on the vision side, so its ``switch_prob`` (and accuracy)
    is reported for the same episodes; its label is then replaced by the ground truth.

    Raises:
        ValueError: ``vision`` is not the full system's vision controller (see :func:`check_full_system_head`).
    """
    check_full_system_head(vision, "make_gt_gate_policy")
    from tensordict.nn import TensorDictSequential

    return SwitchGatedPolicy(TensorDictSequential(make_vision_actor(vision), switcher), GroundTruthSwitcher(),
                             make_pose_side(pose, pose_memory, world, memory_start_at_aim, memory_after_horizon,
                                            memory_search, make_motion_cue(memory_motion_cue_pixels, num_cameras,
                                                                      vision.config.image_size, world),
                                            memory_track_prior_weight, memory_zoom_is_minimum_range),
                             vision_refiner=zoom_governor(zoom_tolerance, world, zoom_one_camera_zoom_in))

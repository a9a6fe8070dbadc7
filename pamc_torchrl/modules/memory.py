"""LastSeenMemory: what the pose side does when no camera of a world sees the target.

The paper's pose controller (and ours, :class:`~pamc_torchrl.modules.pose.PoseController`) has
no memory in time: every step it reads the poses and labels of the cameras *now*. While one
camera sees, that is enough, the seeing cameras' optical axes say where the person is. When
none sees (the person walks behind a building block that hides it from every camera, which the
street and hall families do for seconds on end), there is nothing left to read, and the
least-squares estimate falls back on the centre of the camera set: in the pose env with the
ground-truth occlusions as labels, the blind cameras of such steps are about 20 deg off.

:class:`LastSeenMemory` wraps any pose side. It keeps, per world, the last target estimate of
the seeing cameras (:func:`~pamc_torchrl.modules.baselines.triangulate_poses`, the classical
baseline's estimate, from poses and labels only) and a smoothed velocity of that estimate; on a
step where no camera of the world has been labelled as seeing for ``min_unseen_steps`` (3) steps in a
row, every camera of the world turns toward
the last estimate moved on at that velocity (for at most ``horizon_steps``; then the wrapped pose side
takes over again, which on its own turns the cameras toward the middle of the set), with
the greedy rule of :func:`~pamc_torchrl.modules.baselines.aim_actions`. Where a camera sees, the
wrapped pose side's proposal is kept unchanged, so in phase 1's episode mode, where at least one
camera always sees, the wrapper changes nothing.

With ``start_at_aim`` (the default), a world that has not been seen yet starts from where its cameras' axes meet
at the episode start: the envs start every camera aimed at the person (give or take
``WorldConfig.init_yaw_noise_deg`` / ``init_pitch_noise_deg``, for every mount without a given aim), so that
point is about 5 deg off for the cameras against 15-28 deg for the middle of the set (validation maps, 30
worlds each). That prior is held (no velocity) until a camera sees; it matters where the person starts hidden
from every camera (street: 6 of 30 worlds). Turn it off where the cameras start aimed elsewhere
(``Layout.camera_aim_given``). On the validation maps it lowers street's Mean Error from 2.74 to 1.89 deg
(docs/runs/families/long_occlusion/README.md).

The state lives in the TensorDict at ``memory_key`` (``(*batch, 9)``: position, velocity,
steps since seen, valid, start prior), carried from step to step by the primer of
:meth:`LastSeenMemory.make_tensordict_primer` (``get_env_transforms_from_module(policy)`` finds
it) and cleared at episode starts by ``"is_init"``.

With ``search`` (``after_horizon="search"`` in a system file), a world lost for longer than the horizon is
searched instead (:func:`search_actions`): every camera zooms out (to its widest view, or with
``search_zoom_scale`` > 0 to that share of the zoom the reward expects at the estimate) and keeps looking at the last
estimate, held (no velocity), until a camera sees again; ``search_amplitude_deg`` > 0 also scans to and fro around it
(one scan in ``search_period_steps``, neighbouring cameras to opposite sides). The pose controller alone turns a
lost rig toward the middle of the camera set, zoomed in and pitched down (the worst fresh-draw worlds:
``docs/runs/fresh_draw``). On validation, the wider the scan the worse: a full 360-deg sweep, 90 and 45 deg were all
worse than holding the estimate (``docs/runs/search_sweep``).

With ``motion_cue`` (a :class:`~pamc_torchrl.modules.motion_cue.MotionCue`, ``memory.motion_cue_pixels`` in a system
file), a world in which no camera is called seeing but a still camera sees pixels change takes the ray through those
pixels as its estimate (where it meets the aim-height plane; several cued rays are intersected): the estimate is
that point, held (no velocity), and the count of unseen steps starts again at ``min_unseen_steps``, so every camera
turns toward it at the zoom the reward expects there (the search's widest zoom hides a far person from the switcher:
``docs/runs/motion_cue``). The pose env renders no images, so it runs without.

With ``track_prior_weight`` > 0 (``memory.track_prior_weight`` in a system file), the seeing cameras' estimate also
weighs the point the state expected (:func:`~pamc_torchrl.modules.baselines.triangulate_rays`' point prior, its weight
falling as ``1 / (1 + unseen steps)``). One far camera's ray meets the aim-height plane at a grazing angle: from a 3 m
mount at 30 m, 1 deg of pitch moves that point by about 7 m, and beyond the zoom range's 20 m the zoom says nothing
about the distance. On the long platforms of the fresh draws such one-camera estimates were a median 9.5 m off at
20-30 m and 26.5 m beyond, and a lost rig then held a point tens of metres from the person
(``docs/runs/track_prior``). The prior keeps the depth the estimate had; an estimate behind a seeing camera (a lone
ray pitched up meets the plane behind it) is not taken.

With ``zoom_is_minimum_range``, a seeing camera's zoom says how far the person is at least, not how far they are. The
vision controller zooms a far person in too little: on release 0.14's worst fresh-draw batches a seeing camera 20-30 m
from the person, zoomed inside the rig's range, reads a median 0.69 of the true distance and beyond 30 m 0.52, so a
lone far camera's zoom pulled the estimate toward it by tens of metres while the track prior held the right depth
(``docs/runs/min_range``).

It is an evaluation-time part: an overridden camera-step's log-probability is that of the
wrapped pose side's own proposal, so do not train a pose controller through it.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Unbounded
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.baselines import TYPICAL_AIM_HEIGHT_M, aim_actions, triangulate_poses, triangulate_rays
from pamc_torchrl.modules.motion_cue import MotionCue
from pamc_torchrl.modules.oracle import greedy_actions
from pamc_torchrl.world.reward import RewardConfig, expected_zoom
from pamc_torchrl.world.geometry import angle_error_deg, camera_axes, direction_angles_deg
from pamc_torchrl.world.rig import ACTION_NAMES, RigConfig

__all__ = ["LastSeenMemory", "MEMORY_KEY", "MEMORY_FIELDS", "MEMORY_AFTER_HORIZON", "search_actions"]

MEMORY_KEY = keys.TARGET_MEMORY
"""Root key of the per-world memory state (``keys.TARGET_MEMORY``)."""

#: Layout of the last dimension of the memory state.
MEMORY_FIELDS: tuple[str, ...] = ("x_m", "y_m", "z_m", "vx_m", "vy_m", "vz_m", "unseen_steps", "valid", "start_prior")

MEMORY_AFTER_HORIZON: tuple[str, ...] = ("pose", "vision", "search")
"""Who drives a world's cameras once it has gone unseen for longer than the memory's horizon (the recipes'
``memory_after_horizon``): the wrapped pose side (the paper's pose controller), the vision controller
(``after_horizon_key=keys.VISION_ACTION``) or a sweep (``search=True``, :func:`search_actions`)."""

#: The search's defaults: the half-width of its scan around the last estimate (0: the estimate is held, zoomed out;
#: wider scans measured worse on validation, ``docs/runs/search_sweep``) and the scan's period.
SEARCH_AMPLITUDE_DEG = 0.0
SEARCH_PERIOD_STEPS = 20
#: The search's zoom as a share of the zoom the reward expects at the estimate's distance (0: the widest view).
SEARCH_ZOOM_SCALE = 0.0
#: With a track prior, an estimate less than this far in front of a seeing camera (behind it: a lone ray pitched up
#: meets the aim-height plane behind the camera) is not taken as a sighting.
MIN_ESTIMATE_DEPTH_M = 0.5


def search_actions(pose: torch.Tensor, centre_m: torch.Tensor, steps: torch.Tensor, rig: RigConfig,
                   reward: RewardConfig, *, amplitude_deg: float = SEARCH_AMPLITUDE_DEG,
                   period_steps: int = SEARCH_PERIOD_STEPS, zoom_scale: float = SEARCH_ZOOM_SCALE) -> torch.Tensor:
    """``(*batch, N)`` actions that scan every camera of a world around a point, zoomed out.

    Each camera searches at the zoom ``zoom_scale`` times the one the reward expects at its distance to the point,
    within ``rig.zoom_range`` (``zoom_scale=0``: its widest view). A camera zoomed in further zooms out first (one
    ``zoom_out`` a step: at a high zoom a turn is short and the view narrow); a wider one may zoom in as the greedy
    rule chooses. The widest view holds the most of the scene, but a far person in it is a few pixels, under what a
    switcher can tell (``docs/runs/search_zoom``). Zoomed out, camera ``i`` is steered (the greedy rule of
    :func:`~pamc_torchrl.modules.oracle.greedy_actions`) toward the direction of ``centre_m`` turned sideways by
    ``amplitude_deg * sin(2 pi steps / period_steps)``, the wave half a period later for odd ``i`` (neighbouring
    cameras look to opposite sides); ``amplitude_deg=0`` holds the point, zoomed out. Only poses are read, so it runs
    the same on the pose env and on SAPIEN.

    Args:
        pose: ``(*batch, N, 6)`` camera poses (``POSE_FIELDS``).
        centre_m: ``(*batch, 3)`` the point scanned around (the last estimate).
        steps: ``(*batch, 1)`` steps since the scan began (the wave's time).
        rig: step sizes and limits.
        reward: the error weights of the greedy rule.
        amplitude_deg: the scan's half-width in yaw.
        period_steps: the steps of one scan left and right.
        zoom_scale: the search zoom as a share of the zoom the reward expects at the point's distance (``>= 0``).
    """
    position = pose[..., :3]
    target = centre_m[..., None, :]
    target_pitch, target_yaw = direction_angles_deg(position, target)
    index = torch.arange(pose.shape[-2], device=pose.device, dtype=pose.dtype)
    phase = 2.0 * torch.pi * steps.to(pose.dtype) / float(period_steps) + torch.pi * (index % 2)
    error = angle_error_deg(pose[..., 3], pose[..., 4], target_pitch, target_yaw + amplitude_deg * torch.sin(phase))
    wanted = (zoom_scale * expected_zoom((target - position).norm(dim=-1), reward, rig.zoom_range)).clamp(
        *rig.zoom_range)
    turn = greedy_actions(pose, error, wanted, rig, reward)
    zoomed_in = pose[..., 5] > wanted + 0.5 * rig.zoom_step
    return torch.where(zoomed_in, torch.full_like(turn, ACTION_NAMES.index("zoom_out")), turn)


_RESET_KEY = "_reset"


class LastSeenMemory(TensorDictModuleBase):
    """Pose-side wrapper: with no seeing camera, aim at the last seen target, moved on at its velocity.

    Args:
        pose_side: the wrapped pose side (writes ``action_key``), e.g. the
            :class:`~pamc_torchrl.modules.pose.PoseController`'s actor.
        rig: the env's camera rig (step sizes, limits).
        reward: the env's reward constants (error weights, expected zoom rule).
        smoothing: weight of the newest step in the velocity's exponential average, in ``(0, 1]``.
        horizon_steps: the memory acts for at most this many unseen steps; after that the wrapped
            pose side's proposal is kept again (the estimate is stale: the person has turned or stopped).
        max_speed_m_per_step: the velocity's horizontal norm is clipped to this (a person walks
            below 2 m/s; at 0.2 s a step that is 0.4 m), against jumps of the estimate.
        update_min_seeing: the state follows the estimate only on steps where at least this many
            cameras see (one seeing camera's estimate is a ray, the plane and its zoom: noisier);
            the memory still acts only where none sees.
        min_unseen_steps: the memory acts from this many consecutive unseen steps on (a switcher's
            one-step misses are left to the wrapped pose side).
        keep_zoom: the memory only turns the cameras, it does not change their zoom.
        aim_height_m: height of the plane prior of the one-seeing-camera estimate.
        start_at_aim: at an episode start, the state starts from the point every camera's axis points at
            (the envs start the cameras aimed at the person); it is kept, without a velocity, until a camera
            sees. ``False``: nothing is known until a camera sees (the memory of earlier releases). ``None``
            (the default): ``True``, the shipped setting, so callers can pass an unset option straight through.
        after_horizon_key: where a world has been seen but no camera has seen it for more than ``horizon_steps``,
            the proposal at this key drives instead of the wrapped pose side's, e.g. ``keys.VISION_ACTION`` (the
            vision controller, which reacts to what the images show, searches); ``None``: the wrapped pose side's.
        search: where a world has been seen but no camera has seen it for more than ``horizon_steps``, its cameras
            scan around the last estimate (:func:`search_actions`) instead of following the wrapped pose side; not
            with ``after_horizon_key``.
        search_amplitude_deg, search_period_steps: the scan's half-width in yaw and its period.
        search_zoom_scale: the scan's zoom as a share of the zoom the reward expects at the estimate (0: the
            widest view; see :func:`search_actions`).
        motion_cue: run before the state's update; where no camera is called seeing and some camera is cued, the
            cued rays become the estimate (see above). ``None``: no cue.
        track_prior_weight: the seeing cameras' estimate also weighs, with this weight over ``1 + unseen steps``,
            the point the state expected (the last estimate moved on at its velocity, or the start prior): a prior
            that holds the depth along a lone far ray, which the aim-height plane fixes poorly (see above); an
            estimate behind a seeing camera is then no sighting. 0: neither (the memory of release 0.13 and
            earlier).
        zoom_is_minimum_range: a seeing camera's zoom says how far the person is *at least*
            (:func:`~pamc_torchrl.modules.baselines.triangulate_poses`' ``zoom_is_minimum_range``): the vision
            controller zooms a far person in too little, and read as the distance its zoom pulls a lone far
            camera's estimate toward the camera (see above). ``False``: the zoom is read as the distance (release
            0.14 and earlier).
        pose_key, label_key, init_key: inputs (poses ``(*batch, N, 6)``, labels ``(*batch, N, 1)``,
            the root episode-start flag ``(*batch, 1)``).
        action_key: the pose side's proposal, overridden where no camera sees.
        memory_key: where the state is kept.

    Examples:
        >>> from torchrl.envs import TransformedEnv
        >>> from torchrl.modules.utils import get_env_transforms_from_module
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> from pamc_torchrl.modules import TriangulationController, make_phase1_policy
        >>> base = PoseTrackingEnv("garden", num_envs=2, num_cameras=4, seed=0)
        >>> side = LastSeenMemory.from_env(base, TriangulationController.from_env(base))
        >>> policy = make_phase1_policy(base, side, seed=0)
        >>> env = TransformedEnv(base, get_env_transforms_from_module(policy))
        >>> env.rollout(5, policy)[MEMORY_KEY].shape
        torch.Size([2, 5, 9])
    """

    def __init__(
        self,
        pose_side: TensorDictModuleBase,
        rig: RigConfig | None = None,
        reward: RewardConfig | None = None,
        *,
        smoothing: float = 0.3,
        horizon_steps: int = 25,
        max_speed_m_per_step: float = 0.4,
        update_min_seeing: int = 1,
        min_unseen_steps: int = 3,
        keep_zoom: bool = False,
        aim_height_m: float = TYPICAL_AIM_HEIGHT_M,
        start_at_aim: bool | None = None,
        after_horizon_key=None,
        search: bool = False,
        search_amplitude_deg: float = SEARCH_AMPLITUDE_DEG,
        search_period_steps: int = SEARCH_PERIOD_STEPS,
        search_zoom_scale: float = SEARCH_ZOOM_SCALE,
        motion_cue: MotionCue | None = None,
        track_prior_weight: float = 0.0,
        zoom_is_minimum_range: bool = False,
        pose_key=keys.POSE,
        label_key=keys.SWITCH_LABEL,
        init_key=keys.IS_INIT,
        action_key=keys.POSE_ACTION,
        memory_key=MEMORY_KEY,
    ) -> None:
        super().__init__()
        if not 0.0 < float(smoothing) <= 1.0:
            raise ValueError(f"smoothing={smoothing!r} must be in (0, 1]")
        if int(horizon_steps) < 0 or int(horizon_steps) != horizon_steps:
            raise ValueError(f"horizon_steps={horizon_steps!r} must be an integer >= 0")
        if int(update_min_seeing) < 1 or int(update_min_seeing) != update_min_seeing:
            raise ValueError(f"update_min_seeing={update_min_seeing!r} must be an integer >= 1")
        if int(min_unseen_steps) < 1 or int(min_unseen_steps) != min_unseen_steps:
            raise ValueError(f"min_unseen_steps={min_unseen_steps!r} must be an integer >= 1")
        if not float(max_speed_m_per_step) >= 0.0:
            raise ValueError(f"max_speed_m_per_step={max_speed_m_per_step!r} must be >= 0")
        if search and after_horizon_key is not None:
            raise ValueError(f"search=True and after_horizon_key={after_horizon_key!r} both set who drives after the "
                             "horizon; choose one")
        if not 0.0 <= float(search_amplitude_deg) <= 180.0:
            raise ValueError(f"search_amplitude_deg={search_amplitude_deg!r} must be in [0, 180]")
        if int(search_period_steps) < 2 or int(search_period_steps) != search_period_steps:
            raise ValueError(f"search_period_steps={search_period_steps!r} must be an integer >= 2")
        if not 0.0 <= float(search_zoom_scale) <= 1.0:
            raise ValueError(f"search_zoom_scale={search_zoom_scale!r} must be in [0, 1]")
        if not float(track_prior_weight) >= 0.0:
            raise ValueError(f"track_prior_weight={track_prior_weight!r} must be >= 0")
        if action_key not in pose_side.out_keys:
            raise ValueError(f"{type(pose_side).__name__} must write {action_key}; its out_keys are {pose_side.out_keys}")
        self.pose_side = pose_side
        self.rig = rig or RigConfig()
        self.reward = reward or RewardConfig()
        self.smoothing = float(smoothing)
        self.horizon_steps = int(horizon_steps)
        self.max_speed_m_per_step = float(max_speed_m_per_step)
        self.update_min_seeing = int(update_min_seeing)
        self.min_unseen_steps = int(min_unseen_steps)
        self.keep_zoom = bool(keep_zoom)
        self.aim_height_m = float(aim_height_m)
        self.start_at_aim = True if start_at_aim is None else bool(start_at_aim)
        self.pose_key, self.label_key, self.init_key = pose_key, label_key, init_key
        self.action_key, self.memory_key = action_key, memory_key
        self.after_horizon_key = after_horizon_key
        self.search = bool(search)
        self.search_amplitude_deg, self.search_period_steps = float(search_amplitude_deg), int(search_period_steps)
        self.search_zoom_scale = float(search_zoom_scale)
        self.motion_cue = motion_cue
        self.track_prior_weight = float(track_prior_weight)
        self.zoom_is_minimum_range = bool(zoom_is_minimum_range)
        extra = [] if after_horizon_key is None else [after_horizon_key]
        cue_in = [] if motion_cue is None else motion_cue.in_keys
        cue_out = [] if motion_cue is None else motion_cue.out_keys
        self.in_keys = list(dict.fromkeys([*pose_side.in_keys, pose_key, label_key, init_key, memory_key, *extra,
                                           *cue_in]))
        self.out_keys = list(dict.fromkeys([*pose_side.out_keys, memory_key, *cue_out]))

    @classmethod
    def from_env(cls, env, pose_side: TensorDictModuleBase, **kwargs) -> "LastSeenMemory":
        """A wrapper using ``env.config``'s rig and reward constants."""
        base = getattr(env, "base_env", env)
        return cls(pose_side, rig=base.config.rig, reward=base.config.reward, **kwargs)

    def update(self, memory: torch.Tensor, pose: torch.Tensor, seeing: torch.Tensor, cue: torch.Tensor | None = None,
               direction: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """One step of the state.

        Args:
            memory: ``(*batch, 9)`` previous state (zeros: nothing seen yet).
            pose: ``(*batch, N, 6)`` poses.
            seeing: ``(*batch, N)`` bool labels.
            cue, direction: ``(*batch, N)`` bool motion cues and ``(*batch, N, 3)`` their unit directions
                (:class:`~pamc_torchrl.modules.motion_cue.MotionCue`); ``None``: none.

        Returns:
            The new state and the ``(*batch, 3)`` point the blind cameras aim at when none sees.
        """
        position, velocity = memory[..., 0:3], memory[..., 3:6]
        unseen, valid, prior = memory[..., 6:7], memory[..., 7:8] > 0.5, memory[..., 8:9] > 0.5
        any_seen = seeing.sum(-1, keepdim=True) >= self.update_min_seeing
        prior_weight = self.track_prior_weight * valid.to(pose.dtype) / (unseen + 1.0)
        estimate = triangulate_poses(pose, seeing.to(pose.dtype), reward=self.reward, zoom_range=self.rig.zoom_range,
                                     aim_height_m=self.aim_height_m, prior_m=position + velocity * (unseen + 1.0),
                                     prior_weight=prior_weight.squeeze(-1),
                                     zoom_is_minimum_range=self.zoom_is_minimum_range)
        if self.track_prior_weight:  # a seeing camera looks at the person: an estimate behind one is no sighting
            forward, _, _ = camera_axes(pose[..., 3], pose[..., 4])
            depth = ((estimate[..., None, :] - pose[..., :3]) * forward).sum(-1)
            any_seen = any_seen & ~(seeing & (depth < MIN_ESTIMATE_DEPTH_M)).any(-1, keepdim=True)
        step_velocity = (estimate - position) / (unseen + 1.0)
        step_velocity = step_velocity * torch.tensor([1.0, 1.0, 0.0], dtype=pose.dtype, device=pose.device)
        # (the start prior is no sighting: no velocity from it to the first estimate)
        blended = torch.where(valid & ~prior, (1.0 - self.smoothing) * velocity + self.smoothing * step_velocity,
                              torch.zeros_like(velocity))
        speed = blended.norm(dim=-1, keepdim=True)
        blended = blended * (self.max_speed_m_per_step / speed.clamp(min=1e-9)).clamp(max=1.0)
        new_position = torch.where(any_seen, estimate, position)
        new_velocity = torch.where(any_seen, blended, velocity)
        new_unseen = torch.where(any_seen, torch.zeros_like(unseen), unseen + valid.to(unseen.dtype))
        new_valid = (valid | any_seen).to(memory.dtype)  # (fewer seeing than update_min_seeing: counts as unseen)
        new_prior = (prior & ~any_seen).to(memory.dtype)
        if cue is not None:  # nobody called seeing, a still camera saw something move: aim along its ray
            cued = ~seeing.any(-1, keepdim=True) & cue.any(-1, keepdim=True)
            point = triangulate_rays(pose[..., :3], direction, cue.to(pose.dtype), aim_height_m=self.aim_height_m)
            new_position = torch.where(cued, point, new_position)
            new_velocity = torch.where(cued, torch.zeros_like(new_velocity), new_velocity)
            new_unseen = torch.where(cued, torch.full_like(new_unseen, float(self.min_unseen_steps)), new_unseen)
            new_valid = torch.where(cued, torch.ones_like(new_valid), new_valid)
            new_prior = torch.where(cued, torch.zeros_like(new_prior), new_prior)
        state = torch.cat([new_position, new_velocity, new_unseen, new_valid, new_prior], dim=-1)
        return state, new_position + new_velocity * new_unseen

    def start_state(self, pose: torch.Tensor) -> torch.Tensor:
        """``(*batch, 9)`` state at an episode start: zeros, or (``start_at_aim``) the point every camera aims at."""
        state = torch.zeros(*pose.shape[:-2], len(MEMORY_FIELDS), dtype=pose.dtype, device=pose.device)
        if not self.start_at_aim:
            return state
        state[..., 0:3] = triangulate_poses(pose, torch.ones(pose.shape[:-1], dtype=pose.dtype, device=pose.device),
                                            reward=self.reward, zoom_range=self.rig.zoom_range,
                                            aim_height_m=self.aim_height_m)
        state[..., 7:9] = 1.0  # valid, a start prior
        return state

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.pose_side(tensordict)
        cue = direction = None
        if self.motion_cue is not None:
            tensordict = self.motion_cue(tensordict)
            cue = tensordict.get(self.motion_cue.cue_key).squeeze(-1) > 0.5
            direction = tensordict.get(self.motion_cue.direction_key)
        pose = tensordict.get(self.pose_key)
        batch = pose.shape[:-2]
        seeing = tensordict.get(self.label_key).reshape(pose.shape[:-1]) > 0.5
        memory = tensordict.get(self.memory_key, None)
        if memory is None:
            memory = torch.zeros(*batch, len(MEMORY_FIELDS), dtype=pose.dtype, device=pose.device)
        is_init = tensordict.get(self.init_key, None)
        if is_init is not None:
            start = is_init.reshape(*batch, 1).bool()
            memory = torch.where(start, self.start_state(pose), memory.to(pose.dtype))
        state, point = self.update(memory, pose, seeing, cue, direction)
        proposal = tensordict.get(self.action_key)
        # (*batch, 1): nobody sees, something was seen, not longer ago than the horizon
        unseen = state[..., 6:7]
        unseen_known = ~seeing.any(-1, keepdim=True) & (state[..., 7:8] > 0.5)
        act = unseen_known & (unseen >= self.min_unseen_steps) & (unseen <= self.horizon_steps)
        fallback = aim_actions(pose, point, self.rig, self.reward, keep_zoom=self.keep_zoom).to(proposal.dtype)
        action = torch.where(act.expand_as(proposal), fallback, proposal)
        if self.after_horizon_key is not None or self.search:
            lost = unseen_known & (unseen > self.horizon_steps)
            if self.search:
                other = search_actions(pose, state[..., 0:3], unseen - self.horizon_steps, self.rig, self.reward,
                                       amplitude_deg=self.search_amplitude_deg, period_steps=self.search_period_steps,
                                       zoom_scale=self.search_zoom_scale)
            else:
                other = tensordict.get(self.after_horizon_key)
            action = torch.where(lost.expand_as(proposal), other.reshape(proposal.shape).to(proposal.dtype), action)
        tensordict.set(self.action_key, action)
        return tensordict.set(self.memory_key, state)

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the state in the env's specs and carries it across steps."""
        return TensorDictPrimer({self.memory_key: Unbounded(shape=(len(MEMORY_FIELDS),))}, expand_specs=True,
                                reset_key=_RESET_KEY)

    def extra_repr(self) -> str:
        return (f"smoothing={self.smoothing}, horizon_steps={self.horizon_steps}, "
                f"max_speed_m_per_step={self.max_speed_m_per_step}, start_at_aim={self.start_at_aim}, "
                f"after_horizon_key={self.after_horizon_key}, search={self.search}"
                + (f", amplitude {self.search_amplitude_deg} deg, period {self.search_period_steps}, "
                   f"zoom scale {self.search_zoom_scale}" if self.search else "")
                + ("" if self.motion_cue is None else f", motion cue min_pixels={self.motion_cue.min_pixels}")
                + (f", track_prior_weight={self.track_prior_weight}" if self.track_prior_weight else "")
                + (", zoom_is_minimum_range=True" if self.zoom_is_minimum_range else ""))

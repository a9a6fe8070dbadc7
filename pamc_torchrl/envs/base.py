"""The shared TorchRL environment over :class:`~pamc_torchrl.world.TrackingWorld`.

Subclasses decide only how cameras *sense* the world (:meth:`TrackingEnvBase._sense`):
:class:`~pamc_torchrl.envs.PoseTrackingEnv` uses the analytic visibility,
:class:`~pamc_torchrl.envs.SapienTrackingEnv` renders images and reads the visibility
from the segmentation. Specs, reset, step, reward and done logic live here once.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from pamc_torchrl.envs import keys
from pamc_torchrl.world.rig import NUM_ACTIONS, validate_actions
from pamc_torchrl.world.scenarios import Scenario, get_scenario
from pamc_torchrl.world.simulation import POSE_FIELDS, Measurement, TrackingWorld, WorldConfig

__all__ = ["TrackingEnvBase"]


class TrackingEnvBase(EnvBase):
    """Multi-camera active tracking as a batched, multi-agent TorchRL environment.

    Args:
        scenario: ``"random_room"`` (training), ``"garden"`` or ``"urban_city"`` (test maps),
            or any registered :class:`~pamc_torchrl.world.Scenario`.
        num_envs: number of independent worlds (the env's batch size is ``(num_envs,)``).
        num_cameras: cameras per world, ``>= 2``.
        max_steps: episode length; episodes are truncated after this many steps.
        seed: seed of the env's own ``torch.Generator`` (``None``: a random seed).
        device: torch device of the world and of every output.
        early_termination: end an episode when fewer than ``config.min_tracking_cameras``
            cameras have seen the target in the last ``config.lost_patience_steps`` steps.
            ``None`` (default) enables it on training maps only.
        config: task constants (rig, reward, target motion, visibility threshold).
        compile_geometry: run the world's per-step geometry through ``torch.compile``
            (``TrackingWorld(compile=True)``): faster at thousands of worlds, some seconds of
            compilation at the first step, eager fallback without a C++ compiler. (Not TorchRL's
            own ``compile=`` kwarg, which traces the whole env step and is slower here: the
            step has data-dependent shapes and host syncs that break its graph.)
    """

    batch_locked = True

    def __init__(
        self,
        scenario: str | Scenario = "random_room",
        num_envs: int = 1,
        num_cameras: int = 4,
        max_steps: int = 500,
        seed: int | None = None,
        device: torch.device | str = "cpu",
        early_termination: bool | None = None,
        config: WorldConfig | None = None,
        compile_geometry: bool = False,
    ) -> None:
        scenario = get_scenario(scenario) if isinstance(scenario, str) else scenario
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
        if not isinstance(num_cameras, int) or num_cameras < 2:
            raise ValueError(f"num_cameras={num_cameras!r} is not allowed; the camera network needs num_cameras >= 2")
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps={max_steps!r} must be an integer >= 1")
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        self.scenario = scenario
        self.num_envs = num_envs
        self.num_cameras = num_cameras
        self.max_steps = max_steps
        self.early_termination = scenario.training if early_termination is None else bool(early_termination)
        self.world = TrackingWorld(scenario, num_envs, num_cameras, config, self.device, compile=compile_geometry)
        self.config = self.world.config
        self._generator = torch.Generator(device=self.device)
        self._zero_reset_td: TensorDictBase | None = None
        self._make_specs()
        self.set_seed(seed)

    # ------------------------------------------------------------------ specs

    @property
    def agent_names(self) -> list[str]:
        """``camera_0 .. camera_{N-1}``, in the order of the group dimension."""
        return [f"camera_{i}" for i in range(self.num_cameras)]

    @property
    def group_map(self) -> dict[str, list[str]]:
        """TorchRL-style group map: one group, ``"agents"``, with every camera."""
        return {keys.GROUP: self.agent_names}

    def _extra_observation_specs(self) -> dict[str, Any]:
        """Per-camera observation specs a subclass adds to the group (e.g. pixels)."""
        return {}

    def _make_specs(self) -> None:
        B, N = tuple(self.batch_size), self.num_cameras
        g = (*B, N)
        flag = lambda shape: Categorical(2, shape=shape, dtype=torch.bool, device=self.device)  # noqa: E731
        zoom_lo, zoom_hi = self.config.rig.zoom_range
        group_obs = Composite(
            pose=Unbounded(shape=(*g, len(POSE_FIELDS)), device=self.device),
            gt_visible=flag((*g, 1)),
            gt_in_view=flag((*g, 1)),
            gt_error=Bounded(-180.0, 180.0, shape=(*g, 2), device=self.device),
            gt_distance=Unbounded(shape=(*g, 1), device=self.device),
            gt_expected_zoom=Bounded(zoom_lo, zoom_hi, shape=(*g, 1), device=self.device),
            gt_visible_fraction=Bounded(0.0, 1.0, shape=(*g, 1), device=self.device),
            **self._extra_observation_specs(),
            shape=g,
            device=self.device,
        )
        self.observation_spec = Composite(
            {keys.GROUP: group_obs},
            gt_target_position=Unbounded(shape=(*B, 3), device=self.device),
            gt_target_velocity=Unbounded(shape=(*B, 3), device=self.device),
            shape=B,
            device=self.device,
        )
        self.action_spec = Composite(
            {keys.GROUP: Composite(action=Categorical(NUM_ACTIONS, shape=g, device=self.device), shape=g,
                                   device=self.device)},
            shape=B,
            device=self.device,
        )
        self.reward_spec = Composite(
            {keys.GROUP: Composite(reward=Bounded(-1.0, 1.0, shape=(*g, 1), device=self.device), shape=g,
                                   device=self.device)},
            shape=B,
            device=self.device,
        )
        self.done_spec = Composite(
            done=flag((*B, 1)), terminated=flag((*B, 1)), truncated=flag((*B, 1)),
            **{keys.GROUP: Composite(done=flag((*g, 1)), terminated=flag((*g, 1)), truncated=flag((*g, 1)),
                                     shape=g, device=self.device)},
            shape=B,
            device=self.device,
        )

    # ------------------------------------------------------------------ sensing

    def _start_sensing(self, idx: torch.Tensor | None = None) -> None:
        """Called right after the world moved, before it is measured: renderers start here.

        :meth:`_sense` follows once the world's measurement is done, so a renderer that works
        in another thread overlaps its pictures with the measurement. No-op by default.

        Args:
            idx: the worlds that moved (after a partial reset), ``None`` for all.
        """

    def _sense(self, m: Measurement, idx: torch.Tensor | None = None) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Visibility ``(B, N)`` and extra per-camera observations for the current state.

        Args:
            m: the world's measurement of the same worlds.
            idx: the worlds ``m`` covers (after a partial reset), ``None`` for all.

        The analytic default uses the world's geometry; renderers override this.
        """
        return m.visible, {}

    # ------------------------------------------------------------------ EnvBase API

    def _set_seed(self, seed: int | None) -> None:
        if seed is None:
            self._generator.seed()
        else:
            self._generator.manual_seed(int(seed))

    def _pack(self, m: Measurement, pose: torch.Tensor, visible: torch.Tensor, extra: dict[str, torch.Tensor],
              reward: torch.Tensor | None, done: torch.Tensor, terminated: torch.Tensor,
              truncated: torch.Tensor, target_position: torch.Tensor, target_velocity: torch.Tensor) -> TensorDictBase:
        B, N = pose.shape[:2]
        group = {
            "pose": pose,
            "gt_visible": visible[..., None],
            "gt_in_view": m.in_view[..., None],
            "gt_error": m.error_deg,
            "gt_distance": m.distance_m[..., None],
            "gt_expected_zoom": m.expected_zoom[..., None],
            "gt_visible_fraction": m.visible_fraction[..., None],
            "done": done[:, None].expand(B, N, 1),
            "terminated": terminated[:, None].expand(B, N, 1),
            "truncated": truncated[:, None].expand(B, N, 1),
            **extra,
        }
        if reward is not None:
            group["reward"] = reward
        return TensorDict(
            {
                keys.GROUP: TensorDict(group, batch_size=(B, N), device=self.device),
                "gt_target_position": target_position,
                "gt_target_velocity": target_velocity,
                "done": done,
                "terminated": terminated,
                "truncated": truncated,
            },
            batch_size=(B,),
            device=self.device,
        )

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None
        if tensordict is not None:
            mask = tensordict.get("_reset", None)
            if mask is None:
                group_mask = tensordict.get((keys.GROUP, "_reset"), None)
                if group_mask is not None:
                    mask = group_mask.reshape(self.num_envs, -1).any(-1)
            if mask is not None:
                mask = mask.reshape(self.num_envs)
        idx = self.world.reset(self._generator, mask)
        self._start_sensing(idx)
        # After a partial reset only the reset worlds are measured (and rendered): TorchRL
        # keeps the other worlds' entries from the input tensordict.
        m = self.world.measure(idx)
        visible, extra = self._sense(m, idx)
        target = self.world.state.target
        position, velocity = target.position_m, target.velocity_mps
        if idx is not None:
            position, velocity = position[idx], velocity[idx]
        false = torch.zeros(visible.shape[0], 1, dtype=torch.bool, device=self.device)
        td = self._pack(m, self.world.pose(idx), visible, extra, None, false, false, false, position, velocity)
        if idx is None:
            return td
        # TorchRL only reads the reset worlds' rows; the others are zeros (one copy of a
        # cached template is several times cheaper than building it from the specs).
        if self._zero_reset_td is None:
            self._zero_reset_td = self.full_observation_spec.zero().update(self.full_done_spec.zero())
        full = self._zero_reset_td.clone()
        full[idx] = td
        return full

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get(keys.ACTION)
        expected = (self.num_envs, self.num_cameras)
        if tuple(action.shape) != expected:
            raise ValueError(
                f"{keys.ACTION} has shape {tuple(action.shape)}; expected {expected} "
                f"(num_envs={self.num_envs}, num_cameras={self.num_cameras}), one action id per camera"
            )
        validate_actions(action)
        self.world.step(action, self._generator)
        self._start_sensing()
        # Visibility is only known after sensing, so the reward and termination follow it.
        m = self.world.measure()
        visible, extra = self._sense(m)
        reward = self.world.reward(m, visible)[..., None]
        lost = self.world.update_lost(visible)
        terminated = (lost & self.early_termination)[:, None]
        truncated = (self.world.state.step_count >= self.max_steps)[:, None]
        done = terminated | truncated
        target = self.world.state.target
        return self._pack(m, self.world.pose(), visible, extra, reward, done, terminated, truncated,
                          target.position_m, target.velocity_mps)

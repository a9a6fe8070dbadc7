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
from pamc_torchrl.validation import check_device, check_int, check_optional_bool, check_seed
from pamc_torchrl.world.maps import resolve_scenario
from pamc_torchrl.world.scenarios import Scenario
from pamc_torchrl.world.simulation import POSE_FIELDS, Measurement, TrackingWorld, WorldConfig

__all__ = ["TrackingEnvBase"]


class TrackingEnvBase(EnvBase):
    """Multi-camera active tracking as a batched, multi-agent TorchRL environment.

    Args:
        scenario: ``"random_room"`` (training), ``"garden"`` or ``"urban_city"`` (test maps),
            any registered :class:`~pamc_torchrl.world.Scenario` (or its name: a
            :class:`~pamc_torchrl.world.MapSpec` registers itself), or a map file
            (``"my_map.yaml"``, :func:`~pamc_torchrl.world.load_map`).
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
        scenario = resolve_scenario(scenario)
        num_envs = check_int("num_envs", num_envs, minimum=1)
        num_cameras = check_int("num_cameras", num_cameras, minimum=2, hint="the camera network needs two or more")
        max_steps = check_int("max_steps", max_steps, minimum=1)
        early_termination = check_optional_bool("early_termination", early_termination)
        compile_geometry = check_optional_bool("compile_geometry", compile_geometry)
        device = check_device("device", device)
        seed = check_seed("seed", seed)
        if config is not None and not isinstance(config, WorldConfig):
            raise TypeError(f"config={config!r} is not allowed: expected a WorldConfig or None")
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        self.scenario = scenario
        self.num_envs = num_envs
        self.num_cameras = num_cameras
        self.max_steps = max_steps
        self.early_termination = scenario.training if early_termination is None else early_termination
        self.world = TrackingWorld(scenario, num_envs, num_cameras, config, self.device, compile=bool(compile_geometry))
        self.config = self.world.config
        self._generator = torch.Generator(device=self.device)
        self._last_output: TensorDictBase | None = None
        """Observations and done flags of the latest reset or step, all worlds (a partial reset
        returns them for the worlds it does not reset)."""
        self._make_specs()
        self.set_seed(seed)

    # ------------------------------------------------------------------ specs

    @property
    def generator(self) -> torch.Generator:
        """The env's random generator (layouts, starts, routes); :meth:`set_seed` re-seeds it.

        Policy parts that draw at random can share it (``RandomSwitcher(generator=env.generator)``)
        so that ``env.set_seed(s)`` repeats a whole rollout.
        """
        return self._generator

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
        # Each step's reward lies in [-1, 1] (world.reward clips it), but the spec is Unbounded:
        # TorchRL's RewardSum clones the reward spec for the episode's sum, which a bounded
        # spec would not hold (check_env_specs on TransformedEnv(env, RewardSum(...)) failed).
        self.reward_spec = Composite(
            {keys.GROUP: Composite(reward=Unbounded(shape=(*g, 1), device=self.device), shape=g,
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
        seed = check_seed("seed", seed)
        if seed is None:
            self._generator.seed()
        else:
            self._generator.manual_seed(seed)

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

    def _reset_mask(self, tensordict: TensorDictBase | None) -> torch.Tensor | None:
        """The ``(B,)`` worlds to reset, from the root ``"_reset"`` or the group's ``("agents", "_reset")``.

        The cameras of a world share it, so a group mask must set all of a world's cameras or none.
        """
        if tensordict is None:
            return None
        mask = tensordict.get("_reset", None)
        if mask is not None:
            return mask.reshape(self.num_envs)
        group_mask = tensordict.get((keys.GROUP, "_reset"), None)
        if group_mask is None:
            return None
        group_mask = group_mask.reshape(self.num_envs, self.num_cameras)
        mixed = group_mask.any(-1) & ~group_mask.all(-1)
        if mixed.any():
            worlds = mixed.nonzero().flatten().tolist()
            raise ValueError(
                f"({keys.GROUP!r}, '_reset') marks only some cameras of world(s) {worlds}: the cameras of a world "
                "share its target and are reset together. Set all cameras of a world (or none), or pass a root "
                f"'_reset' of shape ({self.num_envs}, 1)")
        return group_mask.any(-1)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = self._reset_mask(tensordict)
        idx = self.world.reset(self._generator, mask)
        self._start_sensing(idx)
        # After a partial reset only the reset worlds are measured (and rendered).
        m = self.world.measure(idx)
        visible, extra = self._sense(m, idx)
        target = self.world.state.target
        position, velocity = target.position_m, target.velocity_mps
        if idx is not None:
            position, velocity = position[idx], velocity[idx]
        false = torch.zeros(visible.shape[0], 1, dtype=torch.bool, device=self.device)
        td = self._pack(m, self.world.pose(idx), visible, extra, None, false, false, false, position, velocity)
        if idx is not None:
            # The other worlds keep their current observations: TorchRL reads only the reset
            # rows after a root "_reset", but a group "_reset" or a user's own code reads them all.
            full = self._last_output.exclude((keys.GROUP, "reward")).clone()
            full[idx] = td
            td = full
        self._last_output = td
        return td

    def step(self, tensordict: TensorDictBase) -> TensorDictBase:
        """TorchRL's ``EnvBase.step`` after checking the input's batch size and action (clear errors)."""
        self._check_step_input(tensordict)
        return super().step(tensordict)

    def _check_step_input(self, tensordict: TensorDictBase) -> None:
        expected = (self.num_envs, self.num_cameras)
        usage = (f"expected a TensorDict of batch_size ({self.num_envs},) holding {keys.ACTION} of shape {expected} "
                 f"(num_envs={self.num_envs}, num_cameras={self.num_cameras}): one action id 0..{NUM_ACTIONS - 1} "
                 "per camera, e.g. td = env.reset().update(env.full_action_spec.rand())")
        if not isinstance(tensordict, TensorDictBase):
            raise TypeError(f"step got a {type(tensordict).__name__}; {usage}")
        action = tensordict.get(keys.ACTION, None)
        if action is None:
            found = [k for k in ("action", (keys.GROUP, "actions"), keys.ACTION[-1]) if k in tensordict.keys(True)]
            where = f" (found {found[0]!r} instead)" if found else ""
            raise KeyError(f"step: no {keys.ACTION} in the input TensorDict{where}; {usage}")
        if not isinstance(action, torch.Tensor):
            raise TypeError(f"step: {keys.ACTION} is a {type(action).__name__}, not a tensor; {usage}")
        if tuple(action.shape) != expected:
            raise ValueError(f"step: {keys.ACTION} has shape {tuple(action.shape)}; {usage}")
        if tuple(tensordict.batch_size) != (self.num_envs,):
            raise ValueError(f"step: the input TensorDict has batch_size {tuple(tensordict.batch_size)}; {usage}")

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.world.state is None:
            raise RuntimeError(f"{type(self).__name__}.step was called before reset(): call env.reset() first "
                               "(env.rollout does it for you)")
        action = tensordict.get(keys.ACTION, None)
        if action is None or tuple(action.shape) != (self.num_envs, self.num_cameras):
            self._check_step_input(tensordict)  # raises, naming what is wrong
        validate_actions(action, name=str(keys.ACTION))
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
        out = self._pack(m, self.world.pose(), visible, extra, reward, done, terminated, truncated,
                         target.position_m, target.velocity_mps)
        self._last_output = out
        return out

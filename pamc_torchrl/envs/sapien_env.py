"""SapienTrackingEnv: the camera network rendered by SAPIEN 3, over the same world as the pose env."""

from __future__ import annotations

import dataclasses
import importlib.util

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Categorical

from pamc_torchrl.envs import keys
from pamc_torchrl.envs.base import TrackingEnvBase
from pamc_torchrl.world.scenarios import Scenario
from pamc_torchrl.world.simulation import Measurement, WorldConfig

_has_sapien = importlib.util.find_spec("sapien") is not None

if _has_sapien:
    from pamc_torchrl.envs.sapien_scene import LAYOUT_FIELDS, SapienRenderConfig, TrackingScene

__all__ = ["SapienTrackingEnv"]

_PIXELS = keys.PIXELS[-1]
_CROP = keys.CROP[-1]
_VISIBLE_FRACTION = keys.GT_VISIBLE_FRACTION[-1]
_MASK = keys.GT_MASK[-1]


class SapienTrackingEnv(TrackingEnvBase):
    """The camera network rendered by SAPIEN: the paper's phase-2 environment.

    **Task**: ``num_cameras`` pan/tilt/zoom cameras per world follow one walking person;
    each camera picks one of 11 actions per step and is rewarded for keeping the person
    centred and suitably zoomed (``pamc_torchrl.world.reward``). Every camera sees an RGB image.
    **Randomizations**: on ``random_room`` the room, obstacles (shape, size, place), camera
    mounts, surface textures, light (direction, colour, intensity, ambient) and the person's
    clothes, height, route and speed change every episode; ``garden`` and ``urban_city`` are
    fixed held-out maps (only the person's start along its route changes; the garden's light
    changes over time).
    **Success**: Mean Error (degrees) and Success Rate (target in the field of view), see
    :mod:`pamc_torchrl.evaluation`.

    The dynamics, reward and done logic are the :class:`~pamc_torchrl.world.TrackingWorld` of
    :class:`~pamc_torchrl.envs.PoseTrackingEnv` (same seed and actions give the same poses and
    target path). Only sensing differs: each step renders every camera at its pose and zoom
    (pinhole; ``tan(half_fov) = tan(half_fov at zoom 1) / zoom``, horizontal and vertical set
    separately, so the non-square field of view fills the image exactly), and the target
    counts as visible when its segmentation mask covers more than
    ``config.min_visible_fraction`` of the image. Whether it is in view (aim point inside the
    field of view), which separates "occluded" from "out of view" in the reward, is geometric.
    ``("agents", "gt_visible_fraction")`` holds the rendered mask fraction.

    Args:
        scenario: ``"random_room"`` (training), ``"garden"``, ``"urban_city"``, any registered
            scenario or a map file (see :class:`~pamc_torchrl.envs.base.TrackingEnvBase`).
        num_cameras: cameras per world, ``>= 2``.
        resolution: ``(height, width)`` of every image in pixels.
        seed: seed of the env's ``torch.Generator`` (``None``: random).
        shader: SAPIEN camera shader (``"minimal"``: fast; ``"default"``: nicer, slower).
        shadows: whether the sun casts shadows (costs about a third of the speed).
        num_envs: worlds in this process (one SAPIEN scene each; keep it small).
        crop_zoom: also observe ``("agents", "crop")``, each camera's centre at ``crop_zoom`` times
            the pixels (a co-mounted camera with ``crop_zoom`` times the focal length, same
            ``resolution``; about one more render per camera). ``None``: no crop.
        target_mask: also observe ``("agents", "gt_mask")``, the person's visible pixels in each
            camera's image (bool ``(N, H, W)``; privileged ground truth, e.g. to supervise
            :class:`~pamc_torchrl.modules.switchers.MaskSwitcher`). Costs no extra render.
        render_config: further rendering settings; ``shader`` and ``shadows`` above win over
            its fields of the same name.
        max_steps, device, early_termination, config: see
            :class:`~pamc_torchrl.envs.base.TrackingEnvBase`.

    Raises:
        ImportError: when ``sapien`` is not installed.
        VulkanDeviceError: when SAPIEN finds no Vulkan device; the message names the fix
            (``make setup``).

    Examples:
        >>> from torchrl.envs.utils import check_env_specs
        >>> env = SapienTrackingEnv("garden", resolution=(48, 48), seed=0)
        >>> check_env_specs(env)
        >>> td = env.rollout(5)
        >>> td["next", "agents", "pixels"].shape
        torch.Size([1, 5, 4, 48, 48, 3])

    Images follow TorchRL's pixel convention, uint8 ``(*batch, N, H, W, 3)``, so its image transforms apply
    unchanged (``torchvision`` is needed for ``Resize``)::

        >>> from torchrl.envs import Compose, Resize, ToTensorImage, TransformedEnv
        >>> env = TransformedEnv(SapienTrackingEnv("garden", resolution=(48, 64), seed=0),
        ...                      Compose(ToTensorImage(in_keys=[("agents", "pixels")]),
        ...                              Resize(32, 32, in_keys=[("agents", "pixels")])))
        >>> env.rollout(5)["next", "agents", "pixels"].shape  # float in [0, 1]
        torch.Size([1, 5, 4, 3, 32, 32])
    """

    def __init__(
        self,
        scenario: str | Scenario = "random_room",
        num_cameras: int = 4,
        resolution: tuple[int, int] = (80, 80),
        seed: int | None = None,
        shader: str = "minimal",
        shadows: bool = False,
        num_envs: int = 1,
        crop_zoom: float | None = None,
        target_mask: bool = False,
        render_config: SapienRenderConfig | None = None,
        max_steps: int = 500,
        device: torch.device | str = "cpu",
        early_termination: bool | None = None,
        config: WorldConfig | None = None,
    ) -> None:
        if not _has_sapien:
            raise ImportError("SapienTrackingEnv needs the `sapien` package (3.0.x): run `make setup`, "
                              "or `pip install 'sapien>=3.0,<3.1'`")
        if len(resolution) != 2 or any(int(r) != r or r < 1 for r in resolution):
            raise ValueError(f"resolution={resolution!r} must be (height, width) in pixels, both integers >= 1")
        self.resolution = (int(resolution[0]), int(resolution[1]))
        if crop_zoom is not None and not (isinstance(crop_zoom, (int, float)) and 1.0 <= crop_zoom < float("inf")):
            raise ValueError(f"crop_zoom={crop_zoom!r} must be a number >= 1 (or None: no crop observation)")
        self.crop_zoom = None if crop_zoom is None else float(crop_zoom)
        self.target_mask = bool(target_mask)
        self.render_config = dataclasses.replace(render_config or SapienRenderConfig(), shader=shader,
                                                 shadows=bool(shadows))
        super().__init__(scenario=scenario, num_envs=num_envs, num_cameras=num_cameras, max_steps=max_steps,
                         seed=seed, device=device, early_termination=early_termination, config=config)
        rig = self.config.rig
        self._rendering: list[int] | None = None
        """Worlds whose pictures were submitted and not read yet."""
        self.scenes = [TrackingScene(num_cameras, self.resolution, rig.fov_h_deg, rig.fov_v_deg,
                                     self.render_config, self.scenario.light_schedule, crop_zoom=self.crop_zoom)
                       for _ in range(num_envs)]
        # TorchRL's EnvBase starts every env with is_closed=True; as its wrappers of external
        # simulators do, this env holds resources (SAPIEN scenes) from here until close().
        self.is_closed = False

    def _extra_observation_specs(self) -> dict:
        shape = (*self.batch_size, self.num_cameras, *self.resolution, 3)  # TorchRL's (..., H, W, 3) pixels
        specs = {_PIXELS: Bounded(0, 255, shape=shape, dtype=torch.uint8, device=self.device)}
        if self.crop_zoom is not None:
            specs[_CROP] = Bounded(0, 255, shape=shape, dtype=torch.uint8, device=self.device)
        if self.target_mask:
            specs[_MASK] = Categorical(2, shape=(*self.batch_size, self.num_cameras, *self.resolution),
                                       dtype=torch.bool, device=self.device)
        return specs

    # ------------------------------------------------------------------ sensing

    def _start_sensing(self, idx: torch.Tensor | None = None) -> None:
        """Poses the worlds ``idx`` (all by default) and submits their pictures.

        SAPIEN's ``take_picture`` only submits the frame: the renderer draws it in its own
        threads while the base env measures the world, and :meth:`_sense` reads the pictures
        (waiting for them) afterwards. Fresh episodes are re-dressed first.
        """
        worlds = list(range(self.num_envs)) if idx is None else idx.tolist()
        state = self.world.state if idx is None else self.world.state[idx]
        target = state.target
        pose = self.world.pose(idx).detach().cpu().numpy().astype(np.float64)
        step_s = self.config.target.step_s
        # x, y, heading, speed, steps since reset: one transfer instead of many small ones.
        motion = torch.cat([target.position_m[:, :2], target.heading_rad[:, None],
                            target.velocity_mps[:, :2].norm(dim=-1, keepdim=True),
                            state.step_count[:, None].to(target.position_m.dtype)], dim=-1).cpu().numpy()
        for row, b in enumerate(worlds):
            fresh = motion[row, 4] == 0  # the world has just been reset: a new episode
            if fresh:
                self._initialize(b)
            walked_m = 0.0 if fresh else float(motion[row, 3]) * step_s
            self.scenes[b].update(pose[row], motion[row, :2], float(motion[row, 2]), walked_m,
                                  float(motion[row, 4]) * step_s)
            self.scenes[b].render()
        self._rendering = worlds

    def _sense(self, m: Measurement, idx: torch.Tensor | None = None) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Reads the pictures :meth:`_start_sensing` submitted; visibility from the segmentation."""
        if self._rendering is None:
            self._start_sensing(idx)
        worlds, self._rendering = self._rendering, None
        rgb = np.empty((len(worlds), self.num_cameras, *self.resolution, 3), dtype=np.uint8)
        crop = None if self.crop_zoom is None else np.empty_like(rgb)
        mask = np.empty((len(worlds), self.num_cameras, *self.resolution), dtype=bool) if self.target_mask else None
        fraction = np.empty((len(worlds), self.num_cameras))
        for row, b in enumerate(worlds):
            fraction[row] = self.scenes[b].read(rgb[row], None if crop is None else crop[row],
                                                None if mask is None else mask[row])
        fraction_t = torch.from_numpy(fraction).to(device=self.device, dtype=torch.float32)
        visible = fraction_t > self.config.min_visible_fraction
        extra = {_PIXELS: torch.from_numpy(rgb).to(self.device), _VISIBLE_FRACTION: fraction_t[..., None]}
        if crop is not None:
            extra[_CROP] = torch.from_numpy(crop).to(self.device)
        if mask is not None:
            extra[_MASK] = torch.from_numpy(mask).to(self.device)
        return visible, extra

    def _initialize(self, world_index: int) -> None:
        """Re-dresses one world's scene from its freshly drawn layout (builds it the first time)."""
        layout = self.world.state.layout[world_index]
        fields = {name: getattr(layout, name).detach().cpu().numpy() for name in LAYOUT_FIELDS}
        scene = self.scenes[world_index]
        if not scene.built:
            scene.build(num_boxes=fields["box_valid"].shape[0], num_cylinders=fields["cyl_valid"].shape[0])
        scene.initialize(fields)

    # ------------------------------------------------------------------ closing

    def _check_open(self, call: str) -> None:
        """Raises a clear error when the env was closed (its scenes are gone).

        Raises:
            RuntimeError: :meth:`close` was called on this env.
        """
        if self.is_closed:
            raise RuntimeError(f"{type(self).__name__}.{call} was called after close(): a closed env has released "
                               "its SAPIEN scenes and cannot be reset or stepped again; create a new "
                               f"{type(self).__name__}")

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        self._check_open("reset")
        return super()._reset(tensordict, **kwargs)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        self._check_open("step")
        return super()._step(tensordict)

    def close(self, *, raise_if_closed: bool = True) -> None:
        """Releases the SAPIEN scenes; afterwards ``is_closed`` is ``True`` and reset and step raise.

        Closing twice is harmless (``raise_if_closed`` is accepted for TorchRL's signature).
        """
        for scene in getattr(self, "scenes", []):
            scene.close()
        self.scenes = []
        super().close(raise_if_closed=raise_if_closed)

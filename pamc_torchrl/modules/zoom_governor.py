"""ZoomGovernor: a seeing camera whose zoom is far from the reward's at the person's distance zooms toward it.

The vision controller chooses its zoom from its own image. In the rendered runs its zoom is on average 0.35 off the
zoom the reward asks for at the person's distance, against 0.13 for the VirtualTracker, and at an episode start it
zooms in late (``docs/runs/search_zoom``). Both cost twice: a person held too wide is a few pixels, under what the
switcher can tell, and the pose controller reads a seeing camera's zoom as its range to the person.

:class:`ZoomGovernor` runs after the switch (``SwitchGatedPolicy(..., vision_refiner=...)``) on the cameras the
switcher calls seeing. It estimates each one's distance to the person from poses and labels only, and where the
camera's zoom is more than ``tolerance`` off the zoom the reward expects there (:func:`~pamc_torchrl.world.reward.
expected_zoom`), the camera takes ``zoom_in`` or ``zoom_out`` instead of the vision controller's action. The
distance never reads the zoom itself (that would only confirm it):

- two or more seeing cameras in the world: the distance to the point their optical axes meet
  (:func:`~pamc_torchrl.modules.baselines.triangulate_poses` with ``use_zoom=False``);
- one: where its axis meets the aim-height plane, if it looks down by at least ``min_down_deg`` (a level axis says
  nothing about depth); otherwise its action is left alone. That depth is ill-conditioned at shallow angles (at an
  episode start the axes are a few degrees off the person, and a camera 2 m above the plane looking 5 deg down
  misplaces the person by about 4.6 m per degree), and zooming in on a wrong depth can push the person out of the
  frame: with ``one_camera_zoom_in=False`` such a camera is only ever zoomed out (``docs/runs/zoom_governor``).

It is an evaluation-time part, like :class:`~pamc_torchrl.modules.memory.LastSeenMemory`: an overridden
camera-step keeps the vision controller's log-probability, so do not train through it.
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.baselines import TYPICAL_AIM_HEIGHT_M, triangulate_poses
from pamc_torchrl.world.geometry import camera_axes
from pamc_torchrl.world.reward import RewardConfig, expected_zoom
from pamc_torchrl.world.rig import ACTION_NAMES, RigConfig

__all__ = ["ZoomGovernor"]

_ZOOM_IN = ACTION_NAMES.index("zoom_in")
_ZOOM_OUT = ACTION_NAMES.index("zoom_out")


class ZoomGovernor(TensorDictModuleBase):
    """Rewrites the vision action of a seeing camera whose zoom is more than ``tolerance`` off the reward's.

    Args:
        tolerance: the zoom error (in zoom units; one zoom action moves ``rig.zoom_step``) left to the vision
            controller; > 0.
        rig: the env's rig (its zoom range).
        reward: the env's reward constants (the expected zoom's reference distance).
        aim_height_m: the height of the plane a single seeing camera's axis is met with.
        min_down_deg: a single seeing camera's axis must point down by at least this much (degrees, > 0).
        one_camera_zoom_in: whether a camera whose distance comes from its own axis and the plane (the only seeing
            camera of its world) may be zoomed in; ``False``: only out.
        pose_key, label_key, action_key: the poses and switch labels read, the vision action rewritten.

    Raises:
        ValueError: ``tolerance`` or ``min_down_deg`` not > 0.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> env = PoseTrackingEnv("garden", num_envs=2, seed=0)
        >>> td = env.reset().set(keys.SWITCH_LABEL, torch.ones(2, 4, 1))
        >>> td = td.set(keys.VISION_ACTION, torch.zeros(2, 4, dtype=torch.long))
        >>> ZoomGovernor(tolerance=0.5, rig=env.config.rig, reward=env.config.reward)(td)[keys.VISION_ACTION].shape
        torch.Size([2, 4])
    """

    def __init__(self, tolerance: float, rig: RigConfig | None = None, reward: RewardConfig | None = None, *,
                 aim_height_m: float = TYPICAL_AIM_HEIGHT_M, min_down_deg: float = 3.0,
                 one_camera_zoom_in: bool = True, pose_key=keys.POSE, label_key=keys.SWITCH_LABEL,
                 action_key=keys.VISION_ACTION) -> None:
        super().__init__()
        if not tolerance > 0:
            raise ValueError(f"tolerance={tolerance} must be > 0 (zoom units; one zoom action is rig.zoom_step)")
        if not min_down_deg > 0:
            raise ValueError(f"min_down_deg={min_down_deg} must be > 0 degrees")
        self.tolerance = float(tolerance)
        self.rig = rig or RigConfig()
        self.reward = reward or RewardConfig()
        self.aim_height_m = float(aim_height_m)
        self.min_down_deg = float(min_down_deg)
        self.one_camera_zoom_in = bool(one_camera_zoom_in)
        self.pose_key, self.label_key, self.action_key = pose_key, label_key, action_key
        self.in_keys = [pose_key, label_key, action_key]
        self.out_keys = [action_key]

    def distance_from_axes(self, pose: torch.Tensor, seeing: torch.Tensor
                           ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """``(*batch, N)`` each camera's distance to the person as poses and labels say, whether it is known, and
        whether it comes from one camera and the plane."""
        position = pose[..., :3]
        point = triangulate_poses(pose, seeing.to(pose.dtype), use_zoom=False, aim_height_m=self.aim_height_m)
        between = (point[..., None, :] - position).norm(dim=-1)
        forward, _, _ = camera_axes(pose[..., 3], pose[..., 4])
        down = -forward[..., 2]
        looks_down = down >= math.sin(math.radians(self.min_down_deg))
        along = (position[..., 2] - self.aim_height_m) / down.clamp_min(1e-6)
        several = seeing.sum(-1, keepdim=True) >= 2
        distance = torch.where(several, between, along)
        known = seeing & (several | (looks_down & (along > 0)))
        return distance, known, known & ~several.expand_as(known)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        pose = tensordict.get(self.pose_key)
        seeing = tensordict.get(self.label_key).reshape(pose.shape[:-1]) > 0.5
        action = tensordict.get(self.action_key)
        distance, known, from_plane = self.distance_from_axes(pose, seeing)
        wanted = expected_zoom(distance, self.reward, self.rig.zoom_range)
        off = pose[..., 5] - wanted
        zoom = torch.where(off > 0, _ZOOM_OUT, _ZOOM_IN).to(action.dtype).reshape(action.shape)
        allowed = known if self.one_camera_zoom_in else known & ~(from_plane & (off < 0))
        override = (allowed & (off.abs() > self.tolerance)).reshape(action.shape)
        return tensordict.set(self.action_key, torch.where(override, zoom, action))

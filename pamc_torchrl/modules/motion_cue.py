"""MotionCue: a camera that has not moved sees the person by what changes in its view.

Once no camera of a world is called seeing, the rig only knows where the person was (``LastSeenMemory``): it holds
that estimate, zoomed out, until the switcher calls a camera seeing again. In the worlds lost for good the person
walks through some camera's view again and again, but at the widest zoom a far person is a few pixels, too few for the
switcher to call. Those cameras are still then (they hold the estimate), and in a scene where only the person
moves, the pixels that change between two views of a still camera are the person (and its shadow). On two
validation batches that lose worlds (the failure finder's street and car_park, seed 7373, release 0.12), still
cameras of lost worlds had 3 or more changed pixels on 697 camera-steps, and the person was visible in 655 of them
(`docs/runs/motion_cue/README.md`). That is the cue's assumption: a scene where something else moves (a second
walker, a door) cues there too.

:class:`MotionCue` reads only each camera's own images and poses. A camera whose pose is the same as at the last
step and whose view changed on at least ``min_pixels`` pixels (a channel moved by more than ``delta`` of 255), and
on at most ``max_share`` of them, is cued, and the direction from the camera through the centre of its changed pixels is written
(``keys.MOTION_DIRECTION``). :class:`~pamc_torchrl.modules.memory.LastSeenMemory` (``motion_cue=``) turns that ray
into its estimate where no camera is called seeing, so every camera of the world turns toward the person.

The last image and pose of every camera are kept in the TensorDict (``view_key``, ``last_pose_key``), carried by
the primer of :meth:`MotionCue.make_tensordict_primer`; at an episode start (``"is_init"``) no camera is still.
Leave the kept image out of stored rollouts (:data:`~pamc_torchrl.evaluation.rollouts.IMAGE_KEYS` does).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Composite, Unbounded
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.world.camera import pixel_directions
from pamc_torchrl.world.rig import RigConfig

__all__ = ["MotionCue", "MOTION_CUE_MAX_SHARE", "MOTION_CUE_MIN_PIXELS", "changed_pixels"]

MOTION_CUE_MIN_PIXELS = 3
"""The changed pixels a still camera needs for a cue (on the two validation batches of the study: 3 or more changed
pixels had the person visible on 94 % of the cued camera-steps, 1 or more on 89 %)."""

MOTION_CUE_MAX_SHARE = 0.25
"""A view with more than this share of its pixels changed is not cued: that is not a person the switcher missed but
the whole view changing (a light switched on, a renderer with noise from frame to frame). On the study's two
batches no still camera of a lost world had more than 266 of 6,400 pixels (4 %) changed."""

_RESET_KEY = "_reset"


def changed_pixels(view: torch.Tensor, before: torch.Tensor, delta: float) -> torch.Tensor:
    """``(*lead, H, W)`` bool: the pixels of ``view`` that differ from ``before`` by more than ``delta`` in some channel.

    Args:
        view, before: ``(*lead, H, W, 3)`` uint8 images (the env's pixel layout).
        delta: the change (of 255) below which a pixel counts as unchanged.
    """
    return (view.to(torch.int16) - before.to(torch.int16)).abs().amax(-1) > delta


class MotionCue(TensorDictModuleBase):
    """Per camera: did it stand still while its view changed, and in which direction did it change?

    Args:
        num_cameras: cameras per world ``N`` (the primer's shape).
        image_size: ``(H, W)`` of ``pixels_key``.
        rig: the env's rig (its fields of view turn pixels into directions; default ``RigConfig()``).
        min_pixels: the changed pixels a still camera needs to be cued (an integer >= 1).
        max_share: a view with more than this share of its pixels changed is not cued (in ``(0, 1]``).
        delta: a pixel changed when one of its channels moved by more than this (of 255).
        pixels_key, pose_key, init_key: inputs (images ``(*batch, N, H, W, 3)`` uint8, poses ``(*batch, N, 6)``, the
            root episode-start flag ``(*batch, 1)``).
        cue_key, direction_key: outputs (``(*batch, N, 1)`` 0/1, ``(*batch, N, 3)`` unit directions, zeros where no
            cue).
        view_key, last_pose_key: where the last image and pose are kept.

    Examples:
        >>> from tensordict import TensorDict
        >>> cue = MotionCue(num_cameras=1, image_size=(4, 4))
        >>> pose = torch.tensor([[[0.0, 0.0, 3.0, 0.0, 0.0, 1.0]]])
        >>> view = torch.zeros(1, 1, 4, 4, 3, dtype=torch.uint8)
        >>> td = cue(TensorDict({keys.PIXELS: view, keys.POSE: pose, keys.IS_INIT: torch.ones(1, 1, dtype=torch.bool)}, [1]))
        >>> moved = view.clone()
        >>> moved[0, 0, 0:3, 3] = 200  # three pixels of the right edge changed; the camera did not move
        >>> kept = {k: td[k] for k in (keys.MOTION_VIEW, keys.MOTION_POSE)}
        >>> td = cue(TensorDict({keys.PIXELS: moved, keys.POSE: pose, keys.IS_INIT: torch.zeros(1, 1, dtype=torch.bool),
        ...                      **kept}, [1]))
        >>> td[keys.MOTION_CUE].item(), round(td[keys.MOTION_DIRECTION][0, 0, 1].item(), 2)  # cued, to the right (-y)
        (1.0, -0.6)
    """

    def __init__(self, num_cameras: int, image_size: Sequence[int], rig: RigConfig | None = None, *,
                 min_pixels: int = MOTION_CUE_MIN_PIXELS, max_share: float = MOTION_CUE_MAX_SHARE,
                 delta: float = 8.0, pixels_key=keys.PIXELS,
                 pose_key=keys.POSE, init_key=keys.IS_INIT, cue_key=keys.MOTION_CUE,
                 direction_key=keys.MOTION_DIRECTION, view_key=keys.MOTION_VIEW,
                 last_pose_key=keys.MOTION_POSE) -> None:
        super().__init__()
        if isinstance(num_cameras, bool) or int(num_cameras) < 1 or int(num_cameras) != num_cameras:
            raise ValueError(f"num_cameras={num_cameras!r} must be an integer >= 1")
        image_size = tuple(int(s) for s in image_size)
        if len(image_size) != 2 or min(image_size) < 1:
            raise ValueError(f"image_size={image_size!r} must be (height, width), both >= 1")
        if isinstance(min_pixels, bool) or int(min_pixels) < 1 or int(min_pixels) != min_pixels:
            raise ValueError(f"min_pixels={min_pixels!r} must be an integer >= 1")
        if not 0.0 < float(max_share) <= 1.0:
            raise ValueError(f"max_share={max_share!r} must be in (0, 1]")
        if not 0.0 <= float(delta) < 255.0:
            raise ValueError(f"delta={delta!r} must be in [0, 255)")
        if view_key[:-1] != last_pose_key[:-1] or len(view_key) != 2:
            raise ValueError(f"view_key={view_key} and last_pose_key={last_pose_key} must be two leaves of one "
                             "camera group")
        self.num_cameras, self.image_size = int(num_cameras), image_size
        self.rig = rig or RigConfig()
        self.min_pixels, self.max_share, self.delta = int(min_pixels), float(max_share), float(delta)
        self.pixels_key, self.pose_key, self.init_key = pixels_key, pose_key, init_key
        self.cue_key, self.direction_key = cue_key, direction_key
        self.view_key, self.last_pose_key = view_key, last_pose_key
        self.in_keys = [pixels_key, pose_key, init_key, view_key, last_pose_key]
        self.out_keys = [cue_key, direction_key, view_key, last_pose_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        view = tensordict.get(self.pixels_key)
        pose = tensordict.get(self.pose_key)
        before = tensordict.get(self.view_key, None)
        last = tensordict.get(self.last_pose_key, None)
        if before is None or last is None:
            before, last = torch.zeros_like(view), torch.full_like(pose, float("nan"))
        is_init = tensordict.get(self.init_key, None)
        still = (pose == last.to(pose.dtype)).all(-1)  # (*batch, N); NaN (nothing kept) is never equal
        if is_init is not None:
            still = still & ~is_init.reshape(*pose.shape[:-2], 1).bool()
        changed = changed_pixels(view, before, self.delta)  # (*batch, N, H, W)
        count = changed.sum((-2, -1))
        height, width = self.image_size
        cue = still & (count >= self.min_pixels) & (count <= self.max_share * height * width)
        weight = changed.to(pose.dtype)
        rows = torch.arange(height, dtype=pose.dtype, device=pose.device) + 0.5
        cols = torch.arange(width, dtype=pose.dtype, device=pose.device) + 0.5
        total = count.clamp(min=1).to(pose.dtype)
        row = (weight.sum(-1) * rows).sum(-1) / total
        col = (weight.sum(-2) * cols).sum(-1) / total
        direction = pixel_directions(pose, row, col, self.image_size, self.rig.fov_h_deg, self.rig.fov_v_deg)
        tensordict.set(self.cue_key, cue.to(pose.dtype).unsqueeze(-1))
        tensordict.set(self.direction_key, torch.where(cue.unsqueeze(-1), direction, torch.zeros_like(direction)))
        tensordict.set(self.view_key, view)
        return tensordict.set(self.last_pose_key, pose)

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the kept image and pose in the env's specs and carries them across steps."""
        n, (h, w) = self.num_cameras, self.image_size
        leaves = {self.view_key[-1]: Unbounded(shape=(n, h, w, 3), dtype=torch.uint8),
                  self.last_pose_key[-1]: Unbounded(shape=(n, 6))}
        return TensorDictPrimer({self.view_key[0]: Composite(leaves, shape=(n,))}, expand_specs=True,
                                reset_key=_RESET_KEY)

    def extra_repr(self) -> str:
        return (f"num_cameras={self.num_cameras}, image_size={self.image_size}, min_pixels={self.min_pixels}, "
                f"max_share={self.max_share}, delta={self.delta}")

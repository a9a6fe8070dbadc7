"""Camera kinematics: the 11 discrete pan/tilt/zoom actions and their limits."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from pamc_torchrl.world.geometry import wrap_deg

__all__ = ["ACTION_NAMES", "NUM_ACTIONS", "ACTION_DIRECTIONS", "RigConfig", "apply_actions", "validate_actions"]

#: The paper's 11 actions. Index = action id.
ACTION_NAMES: tuple[str, ...] = (
    "keep_still",
    "turn_left", "turn_right", "turn_up", "turn_down",
    "turn_up_left", "turn_up_right", "turn_down_left", "turn_down_right",
    "zoom_in", "zoom_out",
)
NUM_ACTIONS = len(ACTION_NAMES)

#: ``(pitch sign, yaw sign, zoom sign)`` of each action; turning left increases yaw.
ACTION_DIRECTIONS = torch.tensor(
    [
        [0, 0, 0],
        [0, 1, 0], [0, -1, 0], [1, 0, 0], [-1, 0, 0],
        [1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0],
        [0, 0, 1], [0, 0, -1],
    ],
    dtype=torch.float32,
)


@dataclass
class RigConfig:
    """Pan/tilt/zoom mechanics of every camera.

    Attributes:
        yaw_step_deg: yaw change of one turn at zoom 1 (divided by the zoom scale).
        pitch_step_deg: pitch change of one turn at zoom 1 (divided by the zoom scale).
        zoom_step: additive zoom change of one zoom action.
        zoom_range: allowed zoom scale ``xi``.
        pitch_limit_deg: the pitch stays within ``+-pitch_limit_deg``.
        fov_h_deg: horizontal half field of view at zoom 1.
        fov_v_deg: vertical half field of view at zoom 1.
    """

    yaw_step_deg: float = 15.0
    pitch_step_deg: float = 10.0
    zoom_step: float = 0.25
    zoom_range: tuple[float, float] = (1.0, 3.3)
    pitch_limit_deg: float = 80.0
    fov_h_deg: float = 45.0
    fov_v_deg: float = 30.0

    def __post_init__(self) -> None:
        lo, hi = self.zoom_range
        if not 1.0 <= lo <= hi:
            raise ValueError(f"zoom_range={self.zoom_range} must satisfy 1 <= low <= high")
        for name in ("yaw_step_deg", "pitch_step_deg", "zoom_step", "pitch_limit_deg", "fov_h_deg", "fov_v_deg"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}={getattr(self, name)} must be > 0")
        if self.fov_h_deg >= 90 or self.fov_v_deg >= 90:
            raise ValueError(f"half fields of view must be < 90 deg, got fov_h_deg={self.fov_h_deg}, "
                             f"fov_v_deg={self.fov_v_deg}")


def validate_actions(action: torch.Tensor, name: str = "action") -> None:
    """Raises a clear error for a non-integer action or ids outside ``0..10`` (any integer dtype is fine).

    Args:
        action: the action ids.
        name: how the message calls them (the env passes its action key).
    """
    if action.dtype.is_floating_point or action.dtype.is_complex or action.dtype == torch.bool:
        raise TypeError(f"{name} must be an integer tensor of ids 0..{NUM_ACTIONS - 1}, got dtype {action.dtype}")
    if action.numel() and (int(action.min()) < 0 or int(action.max()) >= NUM_ACTIONS):
        bad = action[(action < 0) | (action >= NUM_ACTIONS)][0].item()
        raise ValueError(f"{name} contains {bad}; allowed action ids are 0..{NUM_ACTIONS - 1} ({', '.join(ACTION_NAMES)})")


def apply_actions(orientation: torch.Tensor, action: torch.Tensor, config: RigConfig) -> torch.Tensor:
    """New ``(pitch_deg, yaw_deg, zoom)`` after one action per camera.

    Args:
        orientation: ``(*batch, 3)`` current ``pitch_deg, yaw_deg, zoom``.
        action: ``(*batch,)`` integer action ids.
        config: the rig.

    Returns:
        ``(*batch, 3)``; yaw wrapped to ``(-180, 180]``, pitch and zoom clamped to their limits.

    Examples:
        >>> o = torch.tensor([[0.0, 0.0, 2.0]])
        >>> apply_actions(o, torch.tensor([1]), RigConfig())  # turn left at zoom 2
        tensor([[0.0000, 7.5000, 2.0000]])
    """
    # .long(): uint8 ids would index as a boolean-like mask, int8/int16 cannot index at all.
    d = ACTION_DIRECTIONS.to(orientation.device)[action.long()]
    pitch, yaw, zoom = orientation.unbind(-1)
    new_pitch = (pitch + d[..., 0] * config.pitch_step_deg / zoom).clamp(-config.pitch_limit_deg, config.pitch_limit_deg)
    new_yaw = wrap_deg(yaw + d[..., 1] * config.yaw_step_deg / zoom)
    new_zoom = (zoom + d[..., 2] * config.zoom_step).clamp(*config.zoom_range)
    return torch.stack([new_pitch, new_yaw, new_zoom], dim=-1)

"""The paper's per-camera reward (section "Reward Structure")."""

from __future__ import annotations

from dataclasses import dataclass

import torch

__all__ = ["RewardConfig", "distance_from_zoom", "expected_zoom", "tracking_reward"]


@dataclass
class RewardConfig:
    """Reward constants.

    Attributes:
        pitch_error_max_deg: ``alpha_max`` of the direction reward (authors: 30).
        yaw_error_max_deg: ``beta_max`` of the direction reward (authors: 45).
        zoom_error_max: ``xi_max`` of the zoom reward.
        zoom_reference_distance_m: the expected zoom is 1 up to this distance and grows
            linearly with distance beyond it (clamped to the rig's zoom range), so that a
            far person fills about as much of the image as a near one.
        occluded_reward: reward when the target is in the field of view but hidden.
        out_of_view_reward: reward when the target is outside the field of view.
    """

    pitch_error_max_deg: float = 30.0
    yaw_error_max_deg: float = 45.0
    zoom_error_max: float = 3.3
    zoom_reference_distance_m: float = 6.0
    occluded_reward: float = 0.0
    out_of_view_reward: float = -1.0

    def __post_init__(self) -> None:
        for name in ("pitch_error_max_deg", "yaw_error_max_deg", "zoom_error_max", "zoom_reference_distance_m"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}={getattr(self, name)} must be > 0")


def expected_zoom(distance_m: torch.Tensor, config: RewardConfig, zoom_range: tuple[float, float]) -> torch.Tensor:
    """The zoom scale the reward asks for at a camera-target distance."""
    return (distance_m / config.zoom_reference_distance_m).clamp(*zoom_range)


def distance_from_zoom(zoom: torch.Tensor, config: RewardConfig, zoom_range: tuple[float, float],
                       margin: float = 1e-3) -> tuple[torch.Tensor, torch.Tensor]:
    """Inverse of :func:`expected_zoom`: the distance a camera zoomed as the reward asks implies.

    Returns:
        ``distance_m`` (same shape as ``zoom``) and ``informative``: whether the zoom lies strictly
        inside ``zoom_range`` (a zoom at either limit only bounds the distance from one side).
    """
    informative = (zoom > zoom_range[0] + margin) & (zoom < zoom_range[1] - margin)
    return zoom * config.zoom_reference_distance_m, informative


def tracking_reward(
    error_deg: torch.Tensor,
    zoom: torch.Tensor,
    target_zoom: torch.Tensor,
    visible: torch.Tensor,
    in_view: torch.Tensor,
    config: RewardConfig,
) -> torch.Tensor:
    """``R = clip(R_d + R_z, -1, 1)`` per camera.

    Args:
        error_deg: ``(*batch, 2)`` signed pitch and yaw errors.
        zoom: ``(*batch,)`` current zoom scale.
        target_zoom: ``(*batch,)`` expected zoom scale.
        visible: ``(*batch,)`` bool, the target is seen (case a).
        in_view: ``(*batch,)`` bool, the target is inside the field of view; in view but not
            visible is the occluded case (b); neither is case (c).
        config: constants.

    Returns:
        ``(*batch,)`` float reward in ``[-1, 1]``.
    """
    r_d = 1.0 - error_deg[..., 0].abs() / config.pitch_error_max_deg - error_deg[..., 1].abs() / config.yaw_error_max_deg
    r_z = 1.0 - (zoom - target_zoom).abs() / config.zoom_error_max
    hidden = torch.where(in_view, torch.full_like(r_d, config.occluded_reward),
                         torch.full_like(r_d, config.out_of_view_reward))
    return torch.where(visible, r_d + r_z, hidden).clamp(-1.0, 1.0)

"""Training-time aim disturbances (``WorldConfig.aim_kick_probability``)."""

from __future__ import annotations

import pytest
import torch

from pamc_torchrl.world import TrackingWorld, WorldConfig
from pamc_torchrl.world.geometry import wrap_deg
from pamc_torchrl.world.rig import apply_actions

KEEP_STILL = 0


def _stepped_yaw_change(config: WorldConfig, steps: int = 20, num_envs: int = 64) -> torch.Tensor:
    """``(steps, B, N)`` yaw change of each step beyond what the keep-still action does (none)."""
    world = TrackingWorld("random_room", num_envs, 4, config)
    gen = torch.Generator().manual_seed(0)
    world.reset(gen)
    action = torch.full((num_envs, 4), KEEP_STILL, dtype=torch.long)
    changes = []
    for _ in range(steps):
        before = apply_actions(world.state.orientation, action, world.config.rig)
        world.step(action, gen)
        changes.append(wrap_deg(world.state.orientation[..., 1] - before[..., 1]))
        assert torch.equal(world.state.orientation[..., 0], before[..., 0])  # pitch and zoom untouched
        assert torch.equal(world.state.orientation[..., 2], before[..., 2])
    return torch.stack(changes)


def test_no_kicks_by_default():
    assert torch.count_nonzero(_stepped_yaw_change(WorldConfig())) == 0


def test_kicks_turn_the_chosen_share_of_cameras_by_the_configured_angle():
    change = _stepped_yaw_change(WorldConfig(aim_kick_probability=0.25, aim_kick_deg=(30.0, 90.0)))
    kicked = change.abs() > 1e-3
    share = kicked.float().mean().item()
    assert 0.2 < share < 0.3, share  # 5,120 camera-steps at p = 0.25
    size = change[kicked].abs()
    assert size.min() >= 30.0 - 1e-3 and size.max() <= 90.0 + 1e-3
    assert (change[kicked] > 0).any() and (change[kicked] < 0).any()  # both directions


@pytest.mark.parametrize("field, value", [("aim_kick_probability", 1.5), ("aim_kick_probability", -0.1),
                                          ("aim_kick_deg", (90.0, 30.0)), ("aim_kick_deg", (0.0, 200.0))])
def test_bad_kick_settings_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        WorldConfig(**{field: value})

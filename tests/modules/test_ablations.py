"""Ablation heads (MV, SV+P): shapes, and that they mix information across the cameras."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.ablations import MultiViewHead, PoseFusionHead, make_ablation_head
from pamc_torchrl.world.rig import NUM_ACTIONS

FEATURES = 32


def _pose(batch: int, n: int) -> torch.Tensor:
    angle = torch.arange(n) * 2 * torch.pi / n
    one = torch.stack([5 * angle.cos(), 5 * angle.sin(), torch.full_like(angle, 3.0), torch.zeros(n),
                       torch.rad2deg(angle) + 180, torch.ones(n)], dim=-1)
    return one.expand(batch, n, 6).clone()


@pytest.mark.parametrize("lead", [(2,), (2, 5)])
@pytest.mark.parametrize("n", [2, 4, 6])
def test_shapes(lead, n):
    torch.manual_seed(0)
    psi = torch.randn(*lead, n, FEATURES)
    logits, value = MultiViewHead(FEATURES)(psi)
    assert logits.shape == (*lead, n, NUM_ACTIONS) and value.shape == (*lead, n, 1)
    pose = _pose(2, n).reshape(2, *([1] * (len(lead) - 1)), n, 6).expand(*lead, n, 6)
    logits, value = PoseFusionHead(FEATURES)(psi, pose)
    assert logits.shape == (*lead, n, NUM_ACTIONS) and value.shape == (*lead, n, 1)


def test_mv_mixes_cameras_and_sv_p_sees_other_poses():
    torch.manual_seed(0)
    psi = torch.randn(1, 4, FEATURES)
    mv = MultiViewHead(FEATURES)
    changed = psi.clone()
    changed[0, 3] += 1.0  # only camera 3's features change...
    delta = (mv(changed)[0] - mv(psi)[0]).abs().amax(-1)[0]
    assert (delta > 1e-6).all()  # ...and every camera's logits move (Bi-GRU across cameras)
    sv_p = PoseFusionHead(FEATURES)
    pose = _pose(1, 4)
    moved = pose.clone()
    moved[0, 3, 4] += 30.0  # camera 3 turns
    delta = (sv_p(psi, moved)[0] - sv_p(psi, pose)[0]).abs().amax(-1)[0]
    assert (delta > 1e-6).all()


def test_tensordict_factory():
    td = TensorDict({keys.VISION_FEATURES: torch.zeros(3, 4, FEATURES), keys.POSE: _pose(3, 4)}, [3])
    for name in ("mv", "sv_p"):
        out = make_ablation_head(name, FEATURES)(td.clone())
        assert out[keys.VISION_LOGITS].shape == (3, 4, NUM_ACTIONS)
        assert out[keys.VISION_STATE_VALUE].shape == (3, 4, 1)
    with pytest.raises(ValueError, match="SV is the vision controller"):
        make_ablation_head("sv", FEATURES)

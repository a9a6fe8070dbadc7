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


@pytest.mark.parametrize("head", ["mv", "sv_p"])
def test_vision_controller_with_an_ablation_head(head):
    """``head=mv|sv_p`` replaces the per-camera heads: cameras now influence each other's logits."""
    from tensordict import TensorDict

    from pamc_torchrl.envs import keys
    from pamc_torchrl.modules import VisionController

    torch.manual_seed(0)
    controller = VisionController(image_size=(16, 16), channels=(4,), kernel_sizes=(3,), strides=(2,), pools=(2,),
                                  feature_size=8, hidden_size=8, head=head)
    assert (keys.POSE in controller.in_keys) == (head == "sv_p")
    pixels = torch.randint(0, 255, (2, 5, 3, 16, 16, 3), dtype=torch.uint8)  # (B, T, N, H, W, 3)
    pose = torch.randn(2, 5, 3, 6)
    td = TensorDict({keys.PIXELS: pixels, keys.POSE: pose}, batch_size=[2, 5])
    out = controller(td.clone())
    assert out[keys.VISION_LOGITS].shape == (2, 5, 3, 11) and out[keys.VISION_STATE_VALUE].shape == (2, 5, 3, 1)
    # Changing camera 2's input changes camera 0's logits: for MV through psi, for SV+P through its pose.
    changed = td.clone()
    if head == "mv":
        changed[keys.PIXELS][..., 2, :, :, :] = 255 - changed[keys.PIXELS][..., 2, :, :, :]
    else:
        changed[keys.POSE][..., 2, :] += 5.0
    out2 = controller(changed)
    assert not torch.allclose(out[keys.VISION_LOGITS][..., 0, :], out2[keys.VISION_LOGITS][..., 0, :])
    # the own per-camera heads would not do that
    own = VisionController(image_size=(16, 16), channels=(4,), kernel_sizes=(3,), strides=(2,), pools=(2,),
                           feature_size=8, hidden_size=8)
    a, b = own(td.clone()), own(changed)
    assert torch.allclose(a[keys.VISION_LOGITS][..., 0, :], b[keys.VISION_LOGITS][..., 0, :])


def test_unknown_vision_head_is_a_clear_error():
    from pamc_torchrl.modules import VisionControllerConfig

    with pytest.raises(ValueError, match="head='gnn' is not known; valid: \\('own', 'mv', 'sv_p'\\)"):
        VisionControllerConfig(head="gnn")

"""TargetEstimateLoss: the ray readout's estimate regressed on the ground-truth target."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import PoseController, RandomSwitcher
from pamc_torchrl.modules.pose import camera_set_frame, to_set_frame
from pamc_torchrl.objectives import TargetEstimateLoss

SMALL = dict(embed_size=16, hidden_size=16, head_size=16, num_points=0)


def test_set_frame_is_centred_on_the_cameras_and_scaled_by_their_radius():
    pose = torch.tensor([[[4.0, 1, 3, 0, 0, 1], [-4.0, 1, 3, 0, 0, 1], [0.0, 5, 3, 0, 0, 1], [0.0, -3, 3, 0, 0, 1]]])
    centre, radius = camera_set_frame(pose)
    torch.testing.assert_close(centre[0, 0], torch.tensor([0.0, 1.0, 3.0]))
    assert radius.item() == pytest.approx(4.0)
    torch.testing.assert_close(to_set_frame(torch.tensor([[2.0, 1.0, 0.8]]), pose), torch.tensor([[0.5, 0.0, 0.2]]))


def _batch(num_envs: int = 32) -> TensorDict:
    env = PoseTrackingEnv("random_room", num_envs=num_envs, num_cameras=4, seed=0)
    td = env.reset()
    return RandomSwitcher(4, seed=0)(td)


def test_loss_is_the_mean_squared_horizontal_error_in_set_radii():
    torch.manual_seed(0)
    controller = PoseController(**SMALL)
    td = _batch()
    out = TargetEstimateLoss(controller, coeff=0.5)(td)
    pose = td.get(keys.POSE)
    estimate = controller.module.target_estimate(pose, td.get(keys.SWITCH_LABEL))
    target = to_set_frame(td.get(keys.GT_TARGET_POSITION), pose)
    squared = ((estimate[:, :2] - target[:, :2]) ** 2).sum(-1)
    torch.testing.assert_close(out.get("loss_target"), 0.5 * squared.mean())
    torch.testing.assert_close(out.get("target_error_rel"), squared.sqrt().mean())


def test_a_few_steps_move_the_estimate_toward_the_target():
    torch.manual_seed(0)
    controller = PoseController(**SMALL)
    loss = TargetEstimateLoss(controller)
    td = _batch(64)
    optimizer = torch.optim.Adam(controller.parameters(), lr=1e-2)
    before = loss(td).get("target_error_rel").item()
    for _ in range(60):
        optimizer.zero_grad()
        loss(td).get("loss_target").backward()
        optimizer.step()
    assert loss(td).get("target_error_rel").item() < 0.7 * before


def test_needs_a_ray_readout():
    with pytest.raises(ValueError, match="ray_readout"):
        TargetEstimateLoss(PoseController(**{**SMALL, "num_points": 2}, ray_readout=False))

"""PoseController: features, shapes for any number of cameras, sampling conventions."""

from __future__ import annotations

import math

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, set_interaction_type

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import PoseController, PoseControllerConfig, make_pose_actor, pose_features
from pamc_torchrl.modules.pose import POSE_FEATURE_NAMES

SMALL = PoseControllerConfig(embed_size=16, hidden_size=16, head_size=16)


def _group(batch: int, n: int, seed: int = 0) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    angle = torch.linspace(0, 2 * math.pi, n + 1)[:n]
    xy = torch.stack([8 * angle.cos(), 6 * angle.sin()], -1).expand(batch, n, 2)
    pose = torch.cat([xy, torch.full((batch, n, 1), 3.0), (torch.rand(batch, n, 2, generator=g) - 0.5) * 120,
                      1 + 2 * torch.rand(batch, n, 1, generator=g)], -1)
    label = (torch.rand(batch, n, 1, generator=g) > 0.5).float()
    return TensorDict({keys.GROUP: TensorDict({"pose": pose, "switch_label": label}, [batch, n])}, [batch])


def test_features_are_centred_and_scaled_by_the_set_radius():
    pose = torch.tensor([[[4.0, 0, 3, 0, 90, 2], [-4.0, 0, 3, 30, -90, 1]]])
    f = pose_features(pose, torch.tensor([[[1.0], [0.0]]]))
    assert f.shape == (1, 2, len(POSE_FEATURE_NAMES))
    named = dict(zip(POSE_FEATURE_NAMES, f[0, 0].tolist()))
    assert named["label"] == 1.0
    assert named["x_rel"] == pytest.approx(1.0)
    assert named["y_rel"] == pytest.approx(0.0)
    assert named["height_rel"] == pytest.approx(3.0 / 4.0)
    assert named["sin_yaw"] == pytest.approx(1.0) and named["cos_yaw"] == pytest.approx(0.0, abs=1e-6)
    assert named["log_zoom"] == pytest.approx(math.log(2.0))
    assert f[0, 1, 0] == 0.0 and f[0, 1, 5] == pytest.approx(0.5)  # label, sin(30 deg)


def test_features_ignore_where_the_room_is_and_how_big_it_is():
    pose = _group(3, 5).get(keys.POSE)
    label = torch.ones(3, 5, 1)
    moved = pose.clone()
    moved[..., :2] += torch.tensor([30.0, -12.0])
    scaled = pose.clone()
    scaled[..., :3] *= 2.5
    reference = pose_features(pose, label)
    torch.testing.assert_close(pose_features(moved, label), reference)
    torch.testing.assert_close(pose_features(scaled, label), reference)


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_one_set_of_weights_serves_any_number_of_cameras(n):
    torch.manual_seed(0)
    controller = PoseController(SMALL)
    td = controller(_group(7, n))
    assert td.get(keys.POSE_LOGITS).shape == (7, n, 11)
    assert td.get(keys.POSE_STATE_VALUE).shape == (7, n, 1)
    assert torch.isfinite(td.get(keys.POSE_LOGITS)).all()


def test_each_camera_output_depends_on_every_other_camera():
    torch.manual_seed(0)
    controller = PoseController(SMALL)
    td = _group(1, 4)
    base = controller(td.clone()).get(keys.POSE_LOGITS)
    for j in range(4):
        changed = td.clone()
        changed[keys.SWITCH_LABEL][0, j] = 1 - changed[keys.SWITCH_LABEL][0, j]
        logits = controller(changed).get(keys.POSE_LOGITS)
        # the Bi-GRU carries the change to every camera, both directions
        assert ((logits - base).abs().amax(-1) > 0).all()


def test_actor_takes_the_mode_when_deterministic_and_samples_when_random():
    torch.manual_seed(0)
    actor = make_pose_actor(PoseController(SMALL))
    td = _group(64, 4)
    with set_interaction_type(InteractionType.DETERMINISTIC):
        out = actor(td.clone())
    logits = out.get(keys.POSE_LOGITS)
    action = out.get(keys.POSE_ACTION)
    assert torch.equal(action, torch.distributions.Categorical(logits=logits).mode)
    # the mode is the largest logit (up to ties of the near-uniform initial policy)
    torch.testing.assert_close(logits.gather(-1, action[..., None]).squeeze(-1), logits.amax(-1), atol=1e-6, rtol=0)
    torch.testing.assert_close(out.get(keys.POSE_LOG_PROB),
                               logits.log_softmax(-1).gather(-1, action[..., None]).squeeze(-1))
    with set_interaction_type(InteractionType.RANDOM):
        sampled = actor(td.clone()).get(keys.POSE_ACTION)
    # a near-uniform initial policy: most samples differ from the argmax
    assert (sampled != logits.argmax(-1)).float().mean() > 0.5


def test_keyword_overrides_and_bad_keys():
    controller = PoseController(SMALL, hidden_size=8)
    assert controller.config.hidden_size == 8 and controller.config.embed_size == 16
    with pytest.raises(ValueError, match="2 in_keys"):
        PoseController(in_keys=[keys.POSE])
    with pytest.raises(ValueError, match="hidden_size"):
        PoseControllerConfig(hidden_size=0)


def test_triangulation_readout_is_the_baselines_estimate_seen_by_each_camera():
    from pamc_torchrl.modules.baselines import triangulate_poses, triangulate_rays
    from pamc_torchrl.modules.pose import PoseNet, egocentric_readout, to_set_frame
    from pamc_torchrl.world.geometry import camera_axes

    # Cameras on a ring aimed at a target at (1, 2, 0.875): the readout must find it.
    target = torch.tensor([1.0, 2.0, 0.875])
    angle = torch.linspace(0, 2 * math.pi, 5)[:4]
    position = torch.stack([10 * angle.cos(), 8 * angle.sin(), torch.full((4,), 3.0)], -1)
    d = target - position
    pitch = torch.rad2deg(torch.atan2(d[:, 2], d[:, :2].norm(dim=-1)))
    yaw = torch.rad2deg(torch.atan2(d[:, 1], d[:, 0]))
    zoom = d.norm(dim=-1, keepdim=True) / 6.0  # zoomed as the reward asks: the zoom says the distance
    pose = torch.cat([position, pitch[:, None], yaw[:, None], zoom], -1)[None]
    label = torch.tensor([[[1.0], [0.0], [1.0], [0.0]]])
    for zoom_range_readout in (False, True):
        net = PoseNet(PoseControllerConfig(zoom_range_readout=zoom_range_readout))
        estimate = net.triangulated_target(pose, label)
        torch.testing.assert_close(estimate, to_set_frame(target[None], pose), atol=1e-3, rtol=0)
        torch.testing.assert_close(estimate, to_set_frame(triangulate_poses(pose, label, use_zoom=zoom_range_readout),
                                                          pose))
    forward, _, _ = camera_axes(pose[..., 3], pose[..., 4])
    torch.testing.assert_close(PoseNet(PoseControllerConfig(zoom_range_readout=False)).triangulated_target(pose, label),
                               to_set_frame(triangulate_rays(pose[..., :3], forward, label[..., 0]), pose))
    # ... and every camera reads it on its own axis: bearing and elevation error ~0 for the seeing ones.
    readout = egocentric_readout(estimate[:, None, None, :].expand(1, 4, 1, 3), pose_features(pose, label))
    assert readout[0, [0, 2], 2].abs().max() < 1e-3 and readout[0, [0, 2], 3].abs().max() < 1e-3


def test_zoomed_readout_scales_the_angles_by_the_zoom():
    from pamc_torchrl.modules.pose import EGOCENTRIC_POINT_FEATURES, ZOOMED_ANGLE_SCALE, ZOOMED_POINT_FEATURES
    from pamc_torchrl.modules.pose import egocentric_readout

    pose = _group(2, 4).get(keys.POSE)
    features = pose_features(pose, torch.ones(2, 4, 1))
    points = torch.randn(2, 4, 3, 3)
    plain = egocentric_readout(points, features).unflatten(-1, (3, len(EGOCENTRIC_POINT_FEATURES)))
    zoomed = egocentric_readout(points, features, zoomed=True).unflatten(
        -1, (3, len(EGOCENTRIC_POINT_FEATURES) + len(ZOOMED_POINT_FEATURES)))
    torch.testing.assert_close(zoomed[..., :len(EGOCENTRIC_POINT_FEATURES)], plain)
    zoom = pose[..., 5:6]
    torch.testing.assert_close(zoomed[..., -2], plain[..., 2] * zoom * ZOOMED_ANGLE_SCALE)  # bearing
    torch.testing.assert_close(zoomed[..., -1], plain[..., 3] * zoom * ZOOMED_ANGLE_SCALE)  # elevation error


@pytest.mark.parametrize("readouts", [dict(triangulation_readout=False, zoomed_readout=False),
                                      dict(triangulation_readout=True, zoomed_readout=False),
                                      dict(triangulation_readout=True, zoomed_readout=True)])
def test_readout_options_build_and_run(readouts):
    controller = PoseController(SMALL, **readouts)
    td = controller(_group(3, 5))
    assert td.get(keys.POSE_LOGITS).shape == (3, 5, 11)
    assert torch.isfinite(td.get(keys.POSE_LOGITS)).all()

"""ZoomGovernor: a seeing camera far from the reward's zoom zooms toward it; the others keep the vision action."""

from __future__ import annotations

import pytest
import torch

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.baselines import TYPICAL_AIM_HEIGHT_M
from pamc_torchrl.modules.zoom_governor import ZoomGovernor
from pamc_torchrl.world.geometry import direction_angles_deg
from pamc_torchrl.world.reward import RewardConfig, expected_zoom
from pamc_torchrl.world.rig import ACTION_NAMES, RigConfig
from tensordict import TensorDict

KEEP = ACTION_NAMES.index("turn_left")  # the vision controller's action in these worlds
TARGET = torch.tensor([0.0, 0.0, TYPICAL_AIM_HEIGHT_M])


def _pose(position: tuple[float, float, float], zoom: float, target: torch.Tensor = TARGET) -> torch.Tensor:
    position = torch.tensor(position)
    pitch, yaw = direction_angles_deg(position, target)
    return torch.cat([position, torch.stack([pitch, yaw]), torch.tensor([zoom])])


def _step(poses: list[torch.Tensor], seeing: list[bool]) -> TensorDict:
    n = len(poses)
    return TensorDict({keys.POSE: torch.stack(poses)[None], keys.SWITCH_LABEL: torch.tensor(seeing).float()[None, :, None],
                       keys.VISION_ACTION: torch.full((1, n), KEEP)}, batch_size=[1])


def _governed(td: TensorDict, tolerance: float = 0.5) -> list[str]:
    out = ZoomGovernor(tolerance, rig=RigConfig(), reward=RewardConfig())(td)[keys.VISION_ACTION]
    return [ACTION_NAMES[int(a)] for a in out[0]]


def test_a_single_camera_looking_down_zooms_toward_the_reward_zoom_at_the_plane():
    far = (18.0, 0.0, 4.0)  # 18 m away: the reward asks for zoom 3
    distance = (torch.tensor(far) - TARGET).norm()
    assert expected_zoom(distance, RewardConfig(), RigConfig().zoom_range) == pytest.approx(3.0, abs=0.05)
    assert _governed(_step([_pose(far, 1.0)], [True])) == ["zoom_in"]
    assert _governed(_step([_pose(far, 2.9)], [True])) == ["turn_left"]  # within the tolerance
    assert _governed(_step([_pose((3.0, 0.0, 3.0), 3.0)], [True])) == ["zoom_out"]  # 3.7 m: zoom 1
    assert _governed(_step([_pose(far, 1.0)], [False])) == ["turn_left"]  # a blind camera is the pose side's


def test_a_level_single_camera_is_left_alone_and_two_cameras_triangulate():
    level = (18.0, 0.0, TYPICAL_AIM_HEIGHT_M)  # its axis never meets the aim-height plane
    assert _governed(_step([_pose(level, 1.0)], [True])) == ["turn_left"]
    other = (0.0, 18.0, TYPICAL_AIM_HEIGHT_M)  # with a second seeing camera the axes meet at the person
    assert _governed(_step([_pose(level, 1.0), _pose(other, 3.0)], [True, True])) == ["zoom_in", "turn_left"]


def test_it_never_reads_the_zoom_it_corrects():
    """The distance comes from the axes alone: any zoom of the cameras gives the same estimate."""
    governor = ZoomGovernor(0.5)
    poses = [_pose((18.0, 0.0, 4.0), 1.0), _pose((0.0, 10.0, 3.0), 1.0)]
    zoomed = [p.clone() for p in poses]
    for p in zoomed:
        p[5] = 3.3
    seeing = torch.tensor([[True, True]])
    a, _, _ = governor.distance_from_axes(torch.stack(poses)[None], seeing)
    b, _, _ = governor.distance_from_axes(torch.stack(zoomed)[None], seeing)
    assert torch.allclose(a, b)
    assert a[0, 0] == pytest.approx(float((torch.tensor([18.0, 0.0, 4.0]) - TARGET).norm()), rel=0.02)


@pytest.mark.parametrize("kwargs, match", [({"tolerance": 0.0}, "tolerance=0.0 must be > 0"),
                                           ({"tolerance": 0.5, "min_down_deg": -1}, "min_down_deg=-1 must be > 0")])
def test_bad_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ZoomGovernor(**kwargs)


def test_one_camera_zoom_in_false_only_zooms_the_lone_camera_out():
    """The plane's depth is ill-conditioned: a lone seeing camera may still zoom out, never in; two cameras may."""
    far, near = (18.0, 0.0, 4.0), (3.0, 0.0, 3.0)
    governor = ZoomGovernor(0.5, one_camera_zoom_in=False)

    def governed(td):
        return [ACTION_NAMES[int(a)] for a in governor(td)[keys.VISION_ACTION][0]]

    assert governed(_step([_pose(far, 1.0)], [True])) == ["turn_left"]
    assert governed(_step([_pose(near, 3.0)], [True])) == ["zoom_out"]
    level, other = (18.0, 0.0, TYPICAL_AIM_HEIGHT_M), (0.0, 18.0, TYPICAL_AIM_HEIGHT_M)
    assert governed(_step([_pose(level, 1.0), _pose(other, 3.0)], [True, True])) == ["zoom_in", "turn_left"]

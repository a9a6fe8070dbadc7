"""ConsensusGate: a seeing camera far off the other seeing cameras' target estimate is relabelled blind."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import ConsensusGate, GroundTruthSwitcher, consensus_disagreement_deg
from pamc_torchrl.modules.switchers import relabel_outliers
from pamc_torchrl.world.geometry import direction_angles_deg

TARGET = torch.tensor([1.0, 4.0, 1.2])
POSITIONS = torch.tensor([[-6.0, 0.0, 3.0], [-2.0, -1.0, 4.0], [3.0, 0.0, 2.5], [7.0, 1.0, 3.5], [0.0, 9.0, 3.0]])


def _poses(off: dict[int, float] | None = None) -> torch.Tensor:
    """(1, 5, 6) poses aimed at TARGET, camera i turned by off[i] degrees in yaw."""
    pitch, yaw = direction_angles_deg(POSITIONS, TARGET)
    for i, turn in (off or {}).items():
        yaw[i] = yaw[i] + turn
    return torch.cat([POSITIONS, pitch[:, None], yaw[:, None], torch.ones(5, 1)], dim=-1)[None]


def test_cameras_aimed_at_one_point_agree():
    disagreement = consensus_disagreement_deg(_poses(), torch.ones(1, 5, dtype=torch.bool))
    # not 0: the estimate also weighs the aim-height plane (1 m; the target is at 1.2 m)
    assert disagreement.shape == (1, 5) and (disagreement < 3.0).all()


def test_the_disagreement_needs_enough_other_seeing_cameras():
    seeing = torch.tensor([[True, True, False, False, False]])
    assert consensus_disagreement_deg(_poses(), seeing).isnan().all()  # one other camera is not enough
    seeing = torch.tensor([[True, True, True, False, False]])
    d = consensus_disagreement_deg(_poses(), seeing)
    assert not d[0, :3].isnan().any() and d[0, 3:].isnan().all()  # the blind ones are not judged


@pytest.mark.parametrize("bad", [0, 2, 4])
def test_one_camera_off_is_the_only_one_relabelled(bad):
    pose = _poses({bad: 40.0})
    seeing = torch.ones(1, 5, dtype=torch.bool)
    kept = relabel_outliers(pose, seeing, threshold_deg=15.0)
    expected = torch.ones(1, 5, dtype=torch.bool)
    expected[0, bad] = False
    assert torch.equal(kept, expected)
    # judged all at once, the camera that is off would pull the others' estimates too
    assert consensus_disagreement_deg(pose, seeing).max() > 15.0


def test_two_cameras_off_in_different_ways_are_both_relabelled():
    kept = relabel_outliers(_poses({1: 50.0, 3: -35.0}), torch.ones(1, 5, dtype=torch.bool), threshold_deg=15.0)
    assert kept.tolist() == [[True, False, True, False, True]]


def test_small_errors_and_too_few_others_keep_every_label():
    pose = _poses({0: 5.0, 3: -4.0})
    assert relabel_outliers(pose, torch.ones(1, 5, dtype=torch.bool), threshold_deg=15.0).all()
    two = torch.tensor([[True, False, True, False, False]])  # two disagreeing cameras cannot outvote each other
    assert torch.equal(relabel_outliers(_poses({0: 60.0}), two, threshold_deg=15.0), two)


def test_the_gate_wraps_a_switcher_and_keeps_its_probability():
    visible = torch.ones(2, 5, 1, dtype=torch.bool)
    td = TensorDict({keys.POSE: torch.cat([_poses({4: 45.0}), _poses()]), keys.GT_VISIBLE: visible}, batch_size=[2])
    gate = ConsensusGate(GroundTruthSwitcher(), threshold_deg=15.0)
    assert keys.POSE in gate.in_keys and gate.out_keys == [keys.SWITCH_LABEL]
    labels = gate(td)[keys.SWITCH_LABEL]
    assert labels.shape == (2, 5, 1)
    assert labels[0].flatten().tolist() == [1.0, 1.0, 1.0, 1.0, 0.0] and labels[1].eq(1).all()


def test_the_gate_runs_in_the_pose_env_with_its_poses():
    env = PoseTrackingEnv("square", num_envs=3, num_cameras=4, seed=0)
    start = env.reset()
    td = GroundTruthSwitcher()(start.clone())
    gated = ConsensusGate(GroundTruthSwitcher(), threshold_deg=15.0)(start.clone())
    assert gated[keys.SWITCH_LABEL].shape == td[keys.SWITCH_LABEL].shape
    assert (gated[keys.SWITCH_LABEL] <= td[keys.SWITCH_LABEL]).all()  # the gate only ever takes labels away


@pytest.mark.parametrize("kwargs, match", [(dict(threshold_deg=0.0), "threshold_deg"), (dict(min_others=1), "min_others")])
def test_invalid_settings_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ConsensusGate(GroundTruthSwitcher(), **kwargs)

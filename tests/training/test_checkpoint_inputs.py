"""Checkpoints that do not fit: one-line errors; temporary files of killed saves are cleaned up."""

from __future__ import annotations

import pytest
import torch

from pamc_torchrl.modules import PoseController, PoseControllerConfig
from pamc_torchrl.training import CheckpointError, export_pose_controller, load_pose_controller
from pamc_torchrl.training.checkpoint import load_checkpoint, remove_stale_temp_files, save_checkpoint
from pamc_torchrl.training.phase2 import export_vision_system, load_vision_system
from pamc_torchrl.modules import LearnedSwitcher
from pamc_torchrl.modules.vision import VisionController, VisionControllerConfig

SMALL = PoseControllerConfig(embed_size=8, hidden_size=8, head_size=8)


def test_pose_weights_of_another_architecture_are_one_line(tmp_path):
    path = tmp_path / "pose.pt"
    export_pose_controller(path, PoseController(PoseControllerConfig(embed_size=8, hidden_size=16, head_size=8)),
                           config={}, summary={})
    data = load_checkpoint(path)
    data["model_config"]["hidden_size"] = 8  # the header now lies about the weights
    save_checkpoint(path, {k: v for k, v in data.items() if k not in ("format", "version", "kind")},
                    kind=data["kind"])
    with pytest.raises(CheckpointError) as info:
        load_pose_controller(path)
    message = str(info.value)
    assert "\n" not in message and len(message) < 700, message
    assert message.startswith(f"the weights in {str(path)!r} do not fit the pose controller: ")
    assert "of another shape (" in message and "in the file vs" in message and "more)" in message


def _vision_file(tmp_path, head: str):
    config = VisionControllerConfig(image_size=(16, 16), head=head)
    vision = VisionController(config)
    path = tmp_path / f"vision_{head}.pt"
    export_vision_system(path, vision, LearnedSwitcher(feature_size=config.hidden_size), config={}, summary={})
    return path


def test_an_ablation_is_not_taken_for_the_full_systems_vision_controller(tmp_path):
    path = _vision_file(tmp_path, "mv")
    with pytest.raises(CheckpointError, match=r"holds a vision controller with head='mv', not head='own' \(an "
                                              r"ablation; evaluate it with policy=mv\)"):
        load_vision_system(path, head="own")
    vision, _, _ = load_vision_system(path, head="mv")
    assert vision.config.head == "mv"
    assert load_vision_system(path)[0].config.head == "mv"  # head=None accepts any


def test_a_pose_file_is_not_a_vision_system(tmp_path):
    path = tmp_path / "pose.pt"
    export_pose_controller(path, PoseController(SMALL), config={}, summary={})
    with pytest.raises(CheckpointError, match="holds a 'pose_controller', not a 'vision_system'"):
        load_vision_system(path)


def test_killed_saves_leave_no_temp_files_after_the_next_save(tmp_path):
    path = tmp_path / "run" / "checkpoint.pt"
    path.parent.mkdir()
    stale = [path.parent / f".checkpoint.pt.{i}abc.tmp" for i in range(3)]
    for f in stale:
        f.write_bytes(b"half a checkpoint")
    other = path.parent / ".best.pt.x.tmp"  # another file's temp: not ours to remove
    other.write_bytes(b"x")
    save_checkpoint(path, {"model_config": {}, "model": {"w": torch.zeros(1)}}, kind="test")
    assert not any(f.exists() for f in stale) and other.exists() and path.is_file()
    assert remove_stale_temp_files(path) == []

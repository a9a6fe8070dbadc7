"""Checkpoints: atomic writes, clear errors for corrupt and mismatched files, round trips."""

from __future__ import annotations

import os

import pytest
import torch

from pamc_torchrl.modules import PoseController, PoseControllerConfig
from pamc_torchrl.training import (
    CheckpointError,
    TrainingState,
    export_pose_controller,
    load_checkpoint,
    load_pose_controller,
    resume_training,
    save_checkpoint,
    save_training_checkpoint,
)

SMALL = PoseControllerConfig(embed_size=8, hidden_size=8, head_size=8)


def _trained(tmp_path):
    torch.manual_seed(0)
    controller = PoseController(SMALL)
    optimizer = torch.optim.Adam(controller.parameters(), lr=1e-3)
    controller.module.policy_head[-1].bias.data += 1.0
    out = controller(_td())
    (out.get(("agents", "pose_logits")).sum() + out.get(("agents", "pose_state_value")).sum()).backward()
    optimizer.step()
    path = tmp_path / "run" / "checkpoint.pt"
    state = TrainingState(iteration=7, frames=700, wall_time_s=12.5, best_eval_error_deg=3.0)
    save_training_checkpoint(path, controller=controller, optimizer=optimizer, state=state,
                             config={"seed": 0}, generators={"torch": torch.get_rng_state()})
    return controller, optimizer, path


def _td():
    from tensordict import TensorDict

    from pamc_torchrl.envs import keys

    return TensorDict({keys.GROUP: TensorDict({"pose": torch.ones(2, 3, 6), "switch_label": torch.ones(2, 3, 1)},
                                              [2, 3])}, [2])


def test_training_checkpoint_round_trip(tmp_path):
    controller, optimizer, path = _trained(tmp_path)
    fresh = PoseController(SMALL)
    fresh_optimizer = torch.optim.Adam(fresh.parameters(), lr=1e-3)
    state, data = resume_training(path, controller=fresh, optimizer=fresh_optimizer)
    assert (state.iteration, state.frames, state.wall_time_s) == (7, 700, 12.5)
    assert data["config"] == {"seed": 0}
    for a, b in zip(controller.parameters(), fresh.parameters()):
        assert torch.equal(a, b)
    assert fresh_optimizer.state_dict()["state"][0]["step"] == 1
    # no temporary files are left next to the checkpoint
    assert sorted(os.listdir(path.parent)) == ["checkpoint.pt"]


def test_exported_model_loads_with_its_own_architecture(tmp_path):
    controller, _, _ = _trained(tmp_path)
    path = export_pose_controller(tmp_path / "pose.pt", controller, config={"lr": 1e-3}, summary={"frames": 700})
    loaded, data = load_pose_controller(path)
    assert loaded.config == SMALL and data["summary"] == {"frames": 700}
    torch.testing.assert_close(loaded(_td()).get(("agents", "pose_logits")),
                               controller(_td()).get(("agents", "pose_logits")))
    with pytest.raises(CheckpointError, match="without optimiser state"):
        resume_training(path, controller=PoseController(SMALL),
                        optimizer=torch.optim.Adam(PoseController(SMALL).parameters()))


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty"])
def test_corrupt_checkpoint_is_a_clear_error(tmp_path, damage):
    _, _, path = _trained(tmp_path)
    raw = path.read_bytes()
    path.write_bytes({"truncate": raw[: len(raw) // 2], "garbage": b"not a checkpoint" * 10, "empty": b""}[damage])
    with pytest.raises(CheckpointError, match="corrupt or truncated"):
        load_pose_controller(path)


def test_mismatched_checkpoints_are_clear_errors(tmp_path):
    _, _, path = _trained(tmp_path)
    other = PoseController(SMALL, hidden_size=16)
    with pytest.raises(CheckpointError, match=r"hidden_size: checkpoint=8, requested=16"):
        resume_training(path, controller=other, optimizer=torch.optim.Adam(other.parameters()))
    with pytest.raises(CheckpointError, match="hidden_size"):
        load_pose_controller(path, expected=PoseControllerConfig(hidden_size=16))
    vision = save_checkpoint(tmp_path / "vision.pt", {"model_config": {}, "model": {}}, kind="vision_controller")
    with pytest.raises(CheckpointError, match="holds a 'vision_controller', not a 'pose_controller'"):
        load_pose_controller(vision)
    torch.save({"weights": torch.ones(3)}, tmp_path / "foreign.pt")
    with pytest.raises(CheckpointError, match="not a pamc-torchrl checkpoint"):
        load_checkpoint(tmp_path / "foreign.pt")
    with pytest.raises(CheckpointError, match="does not exist"):
        load_checkpoint(tmp_path / "missing.pt")
    data = torch.load(path, weights_only=True)
    data["model"]["module.gru.weight_hh_l0"] = torch.zeros(5, 5)
    torch.save(data, tmp_path / "bad_weights.pt")
    with pytest.raises(CheckpointError, match="do not fit"):
        load_pose_controller(tmp_path / "bad_weights.pt")


def test_a_failed_write_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    _, _, path = _trained(tmp_path)
    before = path.read_bytes()

    def broken_save(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(torch, "save", broken_save)
    with pytest.raises(OSError, match="disk full"):
        save_checkpoint(path, {"model_config": {}, "model": {}}, kind="pose_controller")
    assert path.read_bytes() == before
    assert sorted(os.listdir(path.parent)) == ["checkpoint.pt"]

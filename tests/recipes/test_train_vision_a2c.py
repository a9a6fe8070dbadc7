"""The A2C part of recipes/train_vision.py on a tiny SAPIEN env, from a vision-system file: the critic warm-up moves
the value head and nothing else; the joint updates take the start policy as their KL reference (0 at the first
update), decay the regulariser's weight as set, and a resumed run reads the reference back from its checkpoint."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest
import torch

from pamc_torchrl.modules import LearnedSwitcher, PoseController, VisionController
from pamc_torchrl.training import export_pose_controller, read_csv_log
from pamc_torchrl.training.phase2 import export_vision_system
from pamc_torchrl.training.vision_config import train_vision_config
from recipe_loading import load_recipe

pytestmark = pytest.mark.skipif(importlib.util.find_spec("sapien") is None, reason="needs sapien")

NUM_ENVS, ROLLOUT_STEPS = 2, 4
FRAMES_PER_ITERATION = NUM_ENVS * ROLLOUT_STEPS
MODEL = {"image_size": [32, 32], "channels": [4, 4], "kernel_sizes": [3, 3], "strides": [2, 1], "pools": [2, 2],
         "feature_size": 16, "hidden_size": 16}


def a2c_config(tmp_path: Path, *, total_frames: int, warmup_frames: int, resume: bool = False, lr: float = 1e-4,
               threshold: float = 0.5, **a2c):
    """A2C only (no DAgger), from a tiny vision-system file, one process (the run is a function of its seed);
    ``threshold``: the switcher's (near 0: the vision side drives every camera-step)."""
    pose_path, init_path = tmp_path / "pose.pt", tmp_path / "init.pt"
    if not pose_path.exists():
        torch.manual_seed(0)
        export_pose_controller(pose_path, PoseController(embed_size=8, hidden_size=8, head_size=8), config={},
                               summary={})
        vision = VisionController(**{k: tuple(v) if isinstance(v, list) else v for k, v in MODEL.items()})
        export_vision_system(init_path, vision, LearnedSwitcher(feature_size=16, hidden_sizes=(16,)), config={},
                             summary={})
    return train_vision_config({
        "output_dir": str(tmp_path / "run"), "resume": resume, "progress": False, "pose_checkpoint": str(pose_path),
        "init_checkpoint": str(init_path),
        "env": {"num_envs": NUM_ENVS, "num_cameras": 2, "resolution": [32, 32], "max_steps": 6,
                "early_termination": False},
        "model": MODEL, "switcher": {"hidden_sizes": [16], "threshold": threshold},
        "dagger": {"frames": 0},
        "a2c": {"critic_warmup_frames": warmup_frames, **a2c},
        "optim": {"lr": lr, "lr_final_fraction": 1.0},
        "collector": {"rollout_steps": ROLLOUT_STEPS, "total_frames": total_frames, "backend": "single"},
        "eval": {"every_iters": 0, "scenarios": []},
        "checkpoint": {"every_iters": 1, "export_path": None},
    })


def _weights(path: Path) -> dict[str, torch.Tensor]:
    data = torch.load(path, weights_only=True)
    return {**{f"vision.{k}": v for k, v in data["model"].items()},
            **{f"switcher.{k}": v for k, v in data["switcher"].items()}}


def test_the_critic_warmup_changes_only_the_value_head(tmp_path):
    cfg = a2c_config(tmp_path, total_frames=2 * FRAMES_PER_ITERATION, warmup_frames=2 * FRAMES_PER_ITERATION)
    summary = load_recipe("train_vision").train(cfg)
    assert summary["iteration"] == 2
    before, after = _weights(tmp_path / "init.pt"), _weights(tmp_path / "run" / "checkpoint.pt")
    assert before.keys() == after.keys()
    changed = sorted(k for k in before if not torch.equal(before[k], after[k]))
    assert changed == ["vision.module.value_head.bias", "vision.module.value_head.weight"]
    log = read_csv_log(tmp_path / "run" / "metrics.csv")
    assert log["critic_warmup"] == [1.0, 1.0] and log["dagger_stage"] == [0.0, 0.0]
    assert log["lr"] == [cfg.a2c.critic_warmup_lr] * 2
    assert all(math.isfinite(v) and v > 0 for v in log["loss_critic"])
    assert all(math.isfinite(v) for v in log["loss_switcher"])  # logged beside it, not trained
    saved = torch.load(tmp_path / "run" / "checkpoint.pt", weights_only=True)
    assert "reference_model" not in saved


def test_joint_updates_pull_toward_the_policy_they_start_from_and_resume_with_it(tmp_path):
    """One warm-up update, then joint updates with the KL regulariser, weight 1 -> 0 over one update's frames (a
    large learning rate, so that each update moves the tiny policy measurably; every camera-step vision-driven, so
    that every batch counts)."""
    recipe = load_recipe("train_vision")
    settings = {"regularizer": "kl", "regularizer_coeff": 1.0, "regularizer_decay": "linear",
                "regularizer_decay_frames": FRAMES_PER_ITERATION, "lr": 0.01, "threshold": 1e-6}
    cfg = a2c_config(tmp_path, total_frames=3 * FRAMES_PER_ITERATION, warmup_frames=FRAMES_PER_ITERATION, **settings)
    assert recipe.train(cfg)["iteration"] == 3
    run = tmp_path / "run"
    log = read_csv_log(run / "metrics.csv")
    assert log["critic_warmup"] == [1.0, 0.0, 0.0] and log["masked_fraction"] == [1.0, 1.0, 1.0]
    assert math.isnan(log["regularizer_coeff"][0]) and log["regularizer_coeff"][1:] == [1.0, 0.0]
    assert log["reference_kl"][1] == pytest.approx(0.0, abs=1e-6)  # the reference is the policy at that update
    assert log["reference_kl"][2] > 1e-5  # the first joint update moved the policy
    assert log["reference_agreement"][1] == 1.0
    # the reference is the warm-up's policy: the start file's weights except the value head
    saved = torch.load(run / "checkpoint.pt", weights_only=True)
    start = torch.load(tmp_path / "init.pt", weights_only=True)["model"]
    for key, value in saved["reference_model"].items():
        assert torch.equal(value, start[key]) != key.startswith("module.value_head."), key
    assert not torch.equal(saved["model"]["module.policy_head.weight"], start["module.policy_head.weight"])

    resumed = a2c_config(tmp_path, total_frames=4 * FRAMES_PER_ITERATION, warmup_frames=FRAMES_PER_ITERATION,
                         resume=True, **settings)
    assert recipe.train(resumed)["iteration"] == 4
    again = torch.load(run / "checkpoint.pt", weights_only=True)
    for key, value in saved["reference_model"].items():  # read back, not retaken from the resumed weights
        assert torch.equal(again["reference_model"][key], value), key
    assert read_csv_log(run / "metrics.csv")["reference_kl"][3] > 1e-5


def test_the_imitation_regularizer_is_daggers_term_on_the_vision_driven_camera_steps(tmp_path):
    cfg = a2c_config(tmp_path, total_frames=FRAMES_PER_ITERATION, warmup_frames=0, regularizer="imitation",
                     regularizer_coeff=0.5, regularizer_decay="constant")
    assert load_recipe("train_vision").train(cfg)["iteration"] == 1
    log = read_csv_log(tmp_path / "run" / "metrics.csv")
    assert log["regularizer_coeff"] == [0.5] and log["critic_warmup"] == [0.0]
    assert math.isfinite(log["loss_imitation"][0]) and 0.0 <= log["imitation_accuracy"][0] <= 1.0
    assert math.isnan(log["reference_kl"][0])  # no reference policy with this regulariser

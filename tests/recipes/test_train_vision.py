"""A 2-iteration phase-2 run on a tiny SAPIEN env writes a checkpoint that resumes."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
import torch

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import PoseController
from pamc_torchrl.training import export_pose_controller, read_csv_log
from pamc_torchrl.training.phase2 import load_vision_system
from pamc_torchrl.training.vision_config import train_vision_config
from recipe_loading import load_recipe

pytestmark = pytest.mark.skipif(importlib.util.find_spec("sapien") is None, reason="needs sapien")

NUM_ENVS, ROLLOUT_STEPS = 2, 4
FRAMES_PER_ITERATION = NUM_ENVS * ROLLOUT_STEPS


def tiny_config(tmp_path: Path, total_frames: int, resume: bool = False, dagger_frames: int = 8):
    pose_path = tmp_path / "pose.pt"
    if not pose_path.exists():
        torch.manual_seed(0)
        export_pose_controller(pose_path, PoseController(embed_size=8, hidden_size=8, head_size=8), config={},
                               summary={})
    return train_vision_config({
        "output_dir": str(tmp_path / "run"), "resume": resume, "progress": False, "pose_checkpoint": str(pose_path),
        "env": {"num_envs": NUM_ENVS, "num_cameras": 2, "resolution": [32, 32], "max_steps": 6,
                "early_termination": False, "aim_kick_probability": 0.5},
        "model": {"image_size": [32, 32], "channels": [4, 4], "kernel_sizes": [3, 3], "strides": [2, 1],
                  "pools": [2, 2], "feature_size": 16, "hidden_size": 16},
        "switcher": {"hidden_sizes": [16]},
        "dagger": {"frames": dagger_frames, "replay_batches": 2, "updates_per_iteration": 2},
        "collector": {"rollout_steps": ROLLOUT_STEPS, "total_frames": total_frames},
        "eval": {"every_iters": 0, "scenarios": ["garden"], "episodes": 1, "max_steps": 3, "num_cameras": 2},
        "checkpoint": {"every_iters": 1, "export_path": str(tmp_path / "export" / "vision_controller.pt")},
    })


def test_two_iterations_write_a_checkpoint_that_resumes(tmp_path):
    recipe = load_recipe("train_vision")
    # iteration 1: DAgger (8 frames), iteration 2: A2C
    summary = recipe.train(tiny_config(tmp_path, total_frames=2 * FRAMES_PER_ITERATION))
    assert summary["iteration"] == 2 and summary["frames"] == 2 * FRAMES_PER_ITERATION
    run = tmp_path / "run"
    for name in ("checkpoint.pt", "metrics.csv", "summary.json", "train_curve.png", "best.pt"):
        assert (run / name).is_file(), name
    log = read_csv_log(run / "metrics.csv")
    assert log["iteration"] == [1.0, 2.0]
    assert log["dagger_stage"] == [1.0, 0.0]
    assert log["beta"][0] == 1.0
    assert 0.0 <= log["eval_garden_switcher_accuracy"][-1] <= 1.0

    vision, switcher, data = load_vision_system(tmp_path / "export" / "vision_controller.pt")
    assert vision.config.hidden_size == 16 and switcher.feature_size == 16
    assert data["summary"]["frames"] == 2 * FRAMES_PER_ITERATION
    saved = torch.load(run / "checkpoint.pt", weights_only=True)
    weight = saved["model"]["module.policy_head.weight"]

    resumed = recipe.train(tiny_config(tmp_path, total_frames=3 * FRAMES_PER_ITERATION, resume=True))
    assert resumed["iteration"] == 3 and resumed["frames"] == 3 * FRAMES_PER_ITERATION
    log = read_csv_log(run / "metrics.csv")
    assert log["iteration"] == [1.0, 2.0, 3.0]
    after = torch.load(run / "checkpoint.pt", weights_only=True)
    assert after["state"]["iteration"] == 3
    assert not torch.equal(after["model"]["module.policy_head.weight"], weight)  # it trained on
    assert json.loads((run / "summary.json").read_text())["iteration"] == 3
    assert keys.VISION_STATE_VALUE  # the value key the A2C stage trained


def test_training_env_settings_reach_the_world(tmp_path):
    recipe = load_recipe("train_vision")
    world = recipe.training_world_config(tiny_config(tmp_path, total_frames=8))
    assert world.aim_kick_probability == 0.5 and world.aim_kick_deg == (30.0, 90.0)
    with pytest.raises(ValueError, match="aim_kick_probability"):
        recipe.training_world_config(train_vision_config({"env": {"aim_kick_probability": 2.0}}))


def test_one_sapien_worker_on_a_local_ray_cluster(tmp_path):
    """collector.backend=ray: the SAPIEN env renders in a Ray worker (loopback-only local cluster)."""
    ray = pytest.importorskip("ray")
    cfg = tiny_config(tmp_path, total_frames=2 * FRAMES_PER_ITERATION)
    cfg.collector.backend, cfg.collector.num_workers, cfg.collector.ray_memory_gib = "ray", 1, 0.5
    try:
        summary = load_recipe("train_vision").train(cfg)
    finally:
        ray.shutdown()
    assert summary["iteration"] == 2 and summary["frames"] == 2 * FRAMES_PER_ITERATION
    log = read_csv_log(tmp_path / "run" / "metrics.csv")
    assert log["dagger_stage"] == [1.0, 0.0]


@pytest.mark.parametrize("head", ["mv", "sv_p"])
def test_an_ablation_head_trains_from_a_warm_started_encoder(tmp_path, head):
    """model.head=mv|sv_p with init_checkpoint: the CNN + LSTM start from the file, the head is new,
    vision drives every camera, and the export rebuilds the same architecture."""
    from pamc_torchrl.modules import LearnedSwitcher, VisionController
    from pamc_torchrl.training.phase2 import export_vision_system

    cfg = tiny_config(tmp_path, total_frames=FRAMES_PER_ITERATION, dagger_frames=FRAMES_PER_ITERATION)
    torch.manual_seed(1)
    source = VisionController(cfg.model)
    init = export_vision_system(tmp_path / "init.pt", source, LearnedSwitcher(feature_size=16, hidden_sizes=(16,)),
                                config={}, summary={})
    cfg.init_checkpoint, cfg.model.head = str(init), head
    summary = load_recipe("train_vision").train(cfg)
    assert summary["iteration"] == 1
    vision, _, _ = load_vision_system(tmp_path / "export" / "vision_controller.pt")
    assert vision.config.head == head and vision.module.ablation_head is not None
    log = read_csv_log(tmp_path / "run" / "metrics.csv")
    assert log["vision_fraction"] == [1.0]  # no switcher in the loop
    # one DAgger iteration moved the warm-started CNN only a little from the source
    first = "module.cnn.0.weight"
    assert torch.allclose(vision.state_dict()[first], source.state_dict()[first], atol=0.05)

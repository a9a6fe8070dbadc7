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


def tiny_config(tmp_path: Path, total_frames: int, resume: bool = False, dagger_frames: int = 8, **extra):
    pose_path = tmp_path / "pose.pt"
    if not pose_path.exists():
        torch.manual_seed(0)
        export_pose_controller(pose_path, PoseController(embed_size=8, hidden_size=8, head_size=8), config={},
                               summary={})
    return train_vision_config({**extra,
        "output_dir": str(tmp_path / "run"), "resume": resume, "progress": False, "pose_checkpoint": str(pose_path),
        "env": {"num_envs": NUM_ENVS, "num_cameras": 2, "resolution": [32, 32], "max_steps": 6,
                "early_termination": False, "aim_kick_probability": 0.5},
        "model": {"image_size": [32, 32], "channels": [4, 4], "kernel_sizes": [3, 3], "strides": [2, 1],
                  "pools": [2, 2], "feature_size": 16, "hidden_size": 16},
        "switcher": {"hidden_sizes": [16]},
        "dagger": {"frames": dagger_frames, "replay_batches": 2, "updates_per_iteration": 2},
        "collector": {"rollout_steps": ROLLOUT_STEPS, "total_frames": total_frames},
        "eval": {"every_iters": 0, "scenarios": ["random_room"], "episodes": 1, "max_steps": 3, "num_cameras": 2},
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
    assert 0.0 <= log["eval_random_room_switcher_accuracy"][-1] <= 1.0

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



@pytest.mark.parametrize("head, imitated", [("own", True), ("mv", False), ("sv_p", False)])
def test_imitation_covers_every_camera_step_for_the_ablations(head, imitated):
    """dagger.only_visible defaults by head: the ablations' vision side acts on hidden steps too, so
    `model.head=` alone runs an ablation through the schedule; an explicit value still wins."""
    assert train_vision_config({"model": {"head": head}}).dagger.only_visible is imitated
    assert train_vision_config({"model": {"head": head}, "dagger": {"only_visible": True}}).dagger.only_visible


TWO_STAGES = {"name": "tiny", "stages": [
    {"name": "imitate", "note": "DAgger", "settings": {"dagger": {"frames": 8}, "collector": {"total_frames": 8}}},
    {"name": "rl", "settings": {"dagger": {"frames": 0}, "collector": {"total_frames": 16},
                                "env": {"aim_kick_probability": 0.0}}},
]}


def test_a_schedule_runs_its_stages_in_order_and_resumes_after_a_crash(tmp_path):
    """schedule=...: stage 1 warm-starts from stage 0's final weights; a rerun skips finished stages and
    resumes an interrupted one from its checkpoint; one manifest, one combined log and curve."""
    import yaml

    recipe = load_recipe("train_vision")
    cfg = tiny_config(tmp_path, total_frames=8, schedule=TWO_STAGES)
    cfg.checkpoint.export_path = str(tmp_path / "shipped" / "vision.pt")
    manifest = recipe.train_schedule(cfg)
    run = tmp_path / "run"
    stage0, stage1 = run / "stages" / "00_imitate", run / "stages" / "01_rl"
    assert [s["name"] for s in manifest["stages"]] == ["imitate", "rl"]
    assert manifest["stages"][1]["init_checkpoint"] == str(stage0 / "final.pt")
    assert manifest["stages"][1]["seed"] == cfg.seed + 1 and manifest["frames"] == 8 + 16
    assert manifest["commit"]
    assert read_csv_log(stage0 / "metrics.csv")["dagger_stage"] == [1.0]
    assert read_csv_log(stage1 / "metrics.csv")["dagger_stage"] == [0.0, 0.0]
    combined = read_csv_log(run / "metrics.csv")
    assert combined["frames"] == [8.0, 16.0, 24.0] and combined["stage"] == [0.0, 1.0, 1.0]
    assert (run / "train_curve.png").is_file()
    shipped = yaml.safe_load((tmp_path / "shipped" / "vision.yaml").read_text())
    assert shipped == yaml.safe_load((run / "manifest.yaml").read_text())
    final = torch.load(tmp_path / "shipped" / "vision.pt", weights_only=True)["model"]
    assert torch.equal(final["module.policy_head.weight"],
                       torch.load(stage1 / "final.pt", weights_only=True)["model"]["module.policy_head.weight"])
    stage1_settings = yaml.safe_load((stage1 / "final.yaml").read_text())["settings"]
    assert stage1_settings["env"]["aim_kick_probability"] == 0.0 and stage1_settings["dagger"]["frames"] == 0

    # crash in stage 1 after its first iteration: drop its export and summary, keep its checkpoint
    (stage1 / "final.pt").unlink()
    (stage1 / "summary.json").unlink()
    stage0_mtime = (stage0 / "final.pt").stat().st_mtime_ns
    cfg.schedule.stages[1]["settings"]["collector"]["total_frames"] = 24  # the rerun goes one iteration further
    again = recipe.train_schedule(cfg)
    assert (stage0 / "final.pt").stat().st_mtime_ns == stage0_mtime  # done stages are not rerun
    assert again["stages"][1]["summary"]["iteration"] == 3
    assert read_csv_log(stage1 / "metrics.csv")["iteration"] == [1.0, 2.0, 3.0]


def test_schedule_mistakes_are_one_line_errors(tmp_path):
    from pamc_torchrl.validation import InputError

    with pytest.raises(InputError, match=r"schedule stage names must be unique; repeated: \['a'\]"):
        train_vision_config({"schedule": {"stages": [{"name": "a"}, {"name": "a"}]}})
    with pytest.raises(InputError, match=r"schedule.stages\[0\] has unknown keys \['frames'\]"):
        train_vision_config({"schedule": {"stages": [{"name": "a", "frames": 3}]}})
    recipe = load_recipe("train_vision")
    cfg = tiny_config(tmp_path, total_frames=8, schedule={"stages": [{"name": "a", "settings": {"dager": {}}}]})
    with pytest.raises(InputError, match="schedule stage setting dager is not a setting of this recipe"):
        recipe.train_schedule(cfg)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_device_cuda_trains_on_the_gpu(tmp_path):
    """device=cuda: models, losses, the DAgger replay and the collected batches live on the GPU."""
    cfg = tiny_config(tmp_path, total_frames=2 * FRAMES_PER_ITERATION, device="cuda")
    summary = load_recipe("train_vision").train(cfg)
    assert summary["iteration"] == 2
    saved = torch.load(tmp_path / "run" / "checkpoint.pt", weights_only=True, map_location="cpu")
    assert saved["state"]["frames"] == 2 * FRAMES_PER_ITERATION


def test_the_same_settings_and_seed_give_the_same_weights(tmp_path):
    """With a synchronous collector (single process here) a run is a function of its settings and seed."""
    recipe = load_recipe("train_vision")
    weights = []
    for name in ("a", "b"):
        cfg = tiny_config(tmp_path, total_frames=2 * FRAMES_PER_ITERATION)
        cfg.output_dir = str(tmp_path / name)
        cfg.checkpoint.export_path = None
        recipe.train(cfg)
        weights.append(torch.load(tmp_path / name / "checkpoint.pt", weights_only=True)["model"])
    assert weights[0].keys() == weights[1].keys()
    for key in weights[0]:
        assert torch.equal(weights[0][key], weights[1][key]), key


def test_dagger_photometric_augments_the_envs_hwc_views_and_changes_what_is_learned(tmp_path):
    """dagger.photometric permutes the collected (worlds, time, cameras, H, W, 3) views to the augment's
    channels-first layout and back: one DAgger iteration runs, and its weights differ from those without it."""
    recipe = load_recipe("train_vision")
    weights = {}
    for strength in (0.0, 0.5):
        cfg = tiny_config(tmp_path, total_frames=FRAMES_PER_ITERATION)
        cfg.output_dir, cfg.checkpoint.export_path = str(tmp_path / f"run_{strength}"), None
        cfg.dagger.photometric = strength
        assert recipe.train(cfg)["iteration"] == 1
        weights[strength] = torch.load(tmp_path / f"run_{strength}" / "checkpoint.pt", weights_only=True)["model"]
    assert not torch.equal(weights[0.0]["module.cnn.0.weight"], weights[0.5]["module.cnn.0.weight"])

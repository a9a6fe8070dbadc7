"""recipes/train_all.py (`make train`): stages in order, skipped when done, a failure named, the committed plan valid."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from recipe_loading import load_recipe

from pamc_torchrl.training import train_pose_config
from pamc_torchrl.training.cli import check_overrides
from pamc_torchrl.training.switcher_training import train_switcher_config
from pamc_torchrl.training.vision_config import train_vision_config

REPO = Path(__file__).resolve().parents[2]
CONF = REPO / "recipes" / "conf"
TINY_POSE = ["progress=false", "env.num_envs=4", "env.num_cameras=3", "env.max_steps=8", "model.embed_size=8",
             "model.hidden_size=8", "model.head_size=8", "model.num_points=2", "collector.rollout_steps=5",
             "collector.total_frames=20", "eval.every_iters=0", "eval.episodes=2", "eval.max_steps=4",
             "eval.num_cameras=3", "output_dir={out}/pose", "checkpoint.export_path={out}/pose.pt"]


@pytest.fixture(scope="module")
def recipe():
    return load_recipe("train_all")


def config(recipe, out: Path, args: list[str]):
    return recipe.train_all_config({"output_dir": str(out), "stages": [
        {"name": "pose", "recipe": "train_pose", "args": args, "export": "pose.pt", "took_s": 1.0}]})


def test_a_stage_runs_once_and_is_skipped_when_done(recipe, tmp_path):
    cfg = config(recipe, tmp_path, TINY_POSE)
    manifest = recipe.train_all(cfg)
    stage = manifest["stages"][0]
    assert stage["status"] == "done" and (tmp_path / "pose.pt").exists() and len(stage["sha256"]) == 64
    assert stage["command"].startswith(str(REPO / "recipes" / "train_pose.py"))
    assert f"checkpoint.export_path={tmp_path}/pose.pt" in stage["command"]
    written = (tmp_path / "pose.pt").stat().st_mtime_ns
    again = recipe.train_all(cfg)
    assert again["stages"][0] == stage and (tmp_path / "pose.pt").stat().st_mtime_ns == written
    assert yaml.safe_load((tmp_path / "manifest.yaml").read_text())["stages"][0]["status"] == "done"


def test_a_failing_stage_is_named_with_its_log(recipe, tmp_path):
    cfg = config(recipe, tmp_path, [*TINY_POSE, "collector.total_frames=-3"])
    with pytest.raises(RuntimeError, match=r"stage pose failed \(exit 2.*train_all.log"):
        recipe.train_all(cfg)
    assert yaml.safe_load((tmp_path / "manifest.yaml").read_text())["stages"][0]["status"].startswith("failed")
    assert "collector.total_frames" in (tmp_path / "pose" / "train_all.log").read_text()


def test_bad_plans_are_refused(recipe):
    with pytest.raises(ValueError, match="recipe='train_everything'"):
        recipe.train_all_config({"stages": [{"name": "x", "recipe": "train_everything", "args": [], "export": "x"}]})
    with pytest.raises(ValueError, match="'nope' is not a stage"):
        recipe.train_all_config({"only": ["nope"]})


def test_every_committed_stage_is_a_valid_command_of_its_recipe(recipe, tmp_path):
    """The plan of `make train`: each stage's overrides pass its recipe's schema; every input an earlier stage makes."""
    cfg = recipe.train_all_config(yaml.safe_load((CONF / "train_all.yaml").read_text()) | {"output_dir": str(tmp_path)})
    schemas = {"train_pose": train_pose_config, "train_vision": train_vision_config,
               "train_switcher": train_switcher_config}
    made: set[str] = set()
    for stage in cfg.stages:
        args = [a.replace("{out}", str(tmp_path)) for a in stage.args]
        inputs = [Path(a.split("=", 1)[1].strip("[]")) for a in args
                  if a.split("=", 1)[0] in ("pose_checkpoint", "vision_checkpoint", "combine_with")]
        assert all(str(p) in made for p in inputs), (stage.name, inputs)  # made by an earlier stage of this run
        for p in inputs:
            p.touch()
        check_overrides(CONF, stage.recipe, args, schema=schemas[stage.recipe])
        made.add(str(tmp_path / stage.export))
    assert {s.ships_as for s in cfg.stages} >= {"checkpoints/pose_controller.pt", "checkpoints/vision_controller.pt",
                                                 "checkpoints/switcher.pt", "checkpoints/ablation_mv.pt",
                                                 "checkpoints/ablation_sv_p.pt"}

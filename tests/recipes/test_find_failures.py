"""recipes/find_failures.py: the shipped system on fresh worlds, the atlas files, resuming, a user's map swept."""

from __future__ import annotations

import csv
import json

import pytest
from recipe_loading import load_recipe

from pamc_torchrl.training.config import EvaluateConfig
from pamc_torchrl.validation import InputError

pytest.importorskip("sapien")

STEPS = 12


@pytest.fixture(scope="module")
def recipe():
    return load_recipe("find_failures")


@pytest.fixture(scope="module")
def atlas(recipe, tmp_path_factory):
    out = tmp_path_factory.mktemp("atlas")
    cfg = recipe.find_failures_config({"generators": ["office"], "worlds": 2, "batch_worlds": 2, "max_steps": STEPS,
                                       "frame_every": 4, "worst": 1, "output_dir": str(out), "progress": False})
    return cfg, recipe.find_failures(cfg), out


def test_the_atlas_files_are_written(atlas):
    cfg, summary, out = atlas
    for name in ("records.csv", "summary.json", "atlas.md", "factor_curves.png", "factor_histograms.png", "gap.png",
                 "worst_worlds.png"):
        assert (out / name).stat().st_size > 0, name
    rows = list(csv.DictReader(open(out / "records.csv")))
    assert len(rows) == 2 and {r["generator"] for r in rows} == {"office"}
    assert {"pose_env_mean_error_deg", "camera_height_m", "hits_<20%", "few_seeing_longest"} <= set(rows[0])
    assert summary["office"]["worlds"] == 2
    assert 0.0 <= summary["office"]["gate_recall"] <= 1.0
    assert "| office | 2 |" in (out / "atlas.md").read_text()


def test_its_ours_is_evaluate_py_ours(atlas):
    """The finder runs the same system as ``recipes/evaluate.py policy=ours`` on the same worlds."""
    cfg, summary, out = atlas
    evaluate = load_recipe("evaluate").evaluate
    result = evaluate(EvaluateConfig(policy="ours", env="sapien", scenario="office", episodes=2, seed=cfg.seed,
                                     max_steps=STEPS, early_termination=False, output_dir=str(out / "evaluate")))
    assert summary["office"]["mean_error_deg"] == pytest.approx(result["mean_error_deg"], abs=1e-9)
    assert summary["office"]["gate_recall"] == pytest.approx(result["gate"]["gate_recall"], abs=1e-6)  # float32 there


def test_a_second_run_reads_its_cached_batches(recipe, atlas):
    cfg, summary, out = atlas
    cached = next((out / "runs").glob("office_*.json"))
    before = cached.stat().st_mtime_ns
    again = recipe.find_failures(cfg)
    assert cached.stat().st_mtime_ns == before
    assert json.dumps(again["office"]) == json.dumps(summary["office"])  # NaN where a bin is empty


def test_a_users_map_is_swept_by_its_perturbations(recipe, tmp_path):
    cfg = recipe.find_failures_config({"scenario": "examples/maps/warehouse.yaml", "perturb": {"light_scale": [0.3]},
                                       "worlds": 2, "max_steps": 6, "pose_env": False, "worst": 0,
                                       "output_dir": str(tmp_path), "progress": False})
    summary = recipe.find_failures(cfg)
    assert {"warehouse", "warehouse~light_scale=0.3", "all"} == set(summary)
    records = json.loads(next((tmp_path / "runs").glob("warehouse~*.json")).read_text())["records"]
    assert records[0]["sun"] == pytest.approx(0.3 * json.loads(
        next(p for p in (tmp_path / "runs").glob("warehouse_s*.json")).read_text())["records"][0]["sun"])


@pytest.mark.parametrize("override,message", [
    ({"perturb": {"fog": [1.0]}, "scenario": "garden"}, "perturb.fog is not a perturbation"),
    ({"generators": ["no_such_map"]}, "no_such_map"),
    ({"scenario": "garden"}, "perturb=..., which is empty"),
    ({"worlds": 0}, "worlds"),
])
def test_bad_settings_name_the_field(recipe, override, message):
    with pytest.raises((InputError, ValueError), match=message):
        recipe.find_failures_config(override)

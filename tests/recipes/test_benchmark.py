"""recipes/benchmark.py runs end to end at a tiny size and writes well-formed JSON."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def test_pose_suite_writes_rows_with_ratios(tmp_path):
    out = tmp_path / "bench.json"
    subprocess.run([sys.executable, str(REPO / "recipes" / "benchmark.py"), "suites=[pose]", "repeats=1",
                    "pose.num_envs=[2,8]", "pose.compile_geometry=[false]", "pose.steps=3", f"output={out}", f"hydra.run.dir={tmp_path}"],
                   check=True, cwd=REPO, capture_output=True, timeout=300)
    result = json.loads(out.read_text())
    rows = result["rows"]
    assert [r["num_envs"] for r in rows] == [2, 8]
    for r in rows:
        assert r["env_camera_steps_per_s"] > 0 and r["raw_camera_steps_per_s"] > 0
        assert abs(r["env_over_raw"] - r["raw_ms_per_step"] / r["env_ms_per_step"]) < 1e-6
    assert result["config"]["keep_heap"] is True


def test_pose_suite_compiled_rows_carry_their_ratio_to_eager(tmp_path):
    out = tmp_path / "bench.json"
    subprocess.run([sys.executable, str(REPO / "recipes" / "benchmark.py"), "suites=[pose]", "repeats=1",
                    "pose.num_envs=[8]", "pose.steps=3", f"output={out}", f"hydra.run.dir={tmp_path}"],
                   check=True, cwd=REPO, capture_output=True, timeout=300)
    rows = json.loads(out.read_text())["rows"]
    assert [(r["num_envs"], r["compile_geometry"]) for r in rows] == [(8, False), (8, True)]
    assert "over_eager" not in rows[0]
    assert abs(rows[1]["over_eager"] - rows[1]["env_camera_steps_per_s"] / rows[0]["env_camera_steps_per_s"]) < 1e-9


def test_phase2_suite_times_the_baseline_and_the_async_loop_at_equal_learning(tmp_path):
    pytest.importorskip("sapien")
    sys.path.insert(0, str(REPO / "recipes"))
    from bench_phase2 import benchmark_phase2

    rows = benchmark_phase2(["baseline", "async"], iterations=3, warmup=1, repeats=1, num_envs=1, rollout_steps=2,
                            updates_per_iteration=2, resolution=(32, 32),
                            pose_checkpoint=str(REPO / "checkpoints" / "pose_controller.pt"), print_rows=False)
    assert [r["variant"] for r in rows] == ["baseline", "async"]
    assert rows[0]["over_baseline"] == 1.0
    assert rows[1]["over_baseline"] == rows[1]["world_steps_per_s"] / rows[0]["world_steps_per_s"]
    assert all(r["world_steps_per_s"] > 0 for r in rows)
    assert rows[0]["updates_per_world_step"] == rows[1]["updates_per_world_step"] == 1.0
    with pytest.raises(ValueError, match="unknown phase2 variants"):
        benchmark_phase2(["fastest"])


def test_crop_suite_times_the_crop_switcher_against_the_shipped_layout():
    pytest.importorskip("sapien")
    sys.path.insert(0, str(REPO / "recipes"))
    from bench_crop import benchmark_crop

    rows = benchmark_crop("random_room", num_envs=1, steps=3, repeats=1, resolution=(32, 32), print_rows=False)
    assert [r["variant"] for r in rows] == ["baseline", "crop", "crop_lean", "crop_still", "shipped", "five", "mask",
                                             "mask_min"]
    assert rows[0]["over_baseline"] == 1.0
    image_bytes = 2 * 2 * 3 * 32 * 32  # crop + view, of the step and of its "next", per camera
    stored = [r["rollout_bytes_per_world_step"] for r in rows]
    assert stored[1] - stored[0] == 2 * 3 * 32 * 32 * 4  # the crop, twice, for each of the 4 cameras
    kept_view = 2 * 3 * 32 * 32 * 4  # the shipped memory's MotionCue keeps each camera's last view (step and "next")
    assert stored[1] - stored[2] == image_bytes * 4 + kept_view
    assert stored[3] - stored[2] == 2 * 4 * 4  # StillViewGate keeps its images out: only its float frame count
    assert stored[4] == stored[5] == stored[3]  # ensembles store what one crop switcher does (the same keys)
    assert stored[6] == stored[7] == stored[3]  # mask switchers (one, or two by min): no crop rendered, the same keys
    assert rows[1]["over_baseline"] == pytest.approx(rows[1]["world_steps_per_s"] / rows[0]["world_steps_per_s"])
    assert all(r["world_steps_per_s"] > 0 for r in rows)

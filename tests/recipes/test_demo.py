"""`make demo` (recipes/demo.py) at a tiny size: every system it can pick runs and writes its artefacts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from recipe_loading import load_recipe

from pamc_torchrl.modules import LearnedSwitcher, PoseController
from pamc_torchrl.training import export_pose_controller
from pamc_torchrl.training.checkpoint import CheckpointError
from pamc_torchrl.viz import read_video_info, recording_contents, verify_recording

pytest.importorskip("pamc_torchrl.envs.sapien_env")
pytestmark = pytest.mark.sapien

REPO = Path(__file__).resolve().parents[2]
STEPS = 20
RESOLUTION = 48
NUM_CAMERAS = 4
FEW_CAMERAS = 2
"""The systems other than the default run with 2 cameras: SAPIEN's first picture of each camera is slow."""
TINY_HIDDEN = 32
"""Width of the untrained stand-in models: the test checks the wiring, not the weights."""


demo = load_recipe("demo")


def _run(tmp_path: Path, *overrides: str) -> tuple[dict, Path]:
    out = tmp_path / "out"
    with initialize_config_dir(config_dir=str(REPO / "recipes" / "conf"), version_base=None):
        cfg = compose("demo", overrides=[f"max_steps={STEPS}", f"resolution={RESOLUTION}", f"output_dir={out}",
                                         *overrides])
    return demo.run_demo(demo.demo_config(cfg)), out


def _check_artefacts(result: dict, out: Path, scenario: str = "garden", num_cameras: int = NUM_CAMERAS) -> None:
    rrd, mp4 = out / f"demo_{scenario}.rrd", out / f"demo_{scenario}.mp4"
    assert json.loads((out / "metrics.json").read_text())["camera_steps"] == STEPS * num_cameras
    assert result["camera_steps"] == STEPS * num_cameras
    assert 0.0 <= result["success_rate"] <= 1.0 and result["mean_error_deg"] >= 0.0
    verify_recording(rrd)
    contents = recording_contents(rrd)
    assert contents["/world/cameras/camera_0/image"].rows == STEPS
    assert contents[f"/plots/error_deg/camera_{num_cameras - 1}"].rows == STEPS
    info = read_video_info(mp4)
    assert info.frames == STEPS
    assert result["artefacts"]["video"]["frames"] == STEPS
    assert result["artefacts"]["recording"]["mb"] == pytest.approx(rrd.stat().st_size / 1e6)


def test_demo_default_system(tmp_path, capsys):
    """What `make demo` runs today (whatever is shipped in checkpoints/), at a tiny size."""
    result, out = _run(tmp_path)
    _check_artefacts(result, out)
    printed = capsys.readouterr().out
    assert "system: " in printed and "Mean Error (deg)" in printed and f"rerun {out / 'demo_garden.rrd'}" in printed
    assert result["system"] == demo.resolve_system(demo.DemoConfig())
    if result["system"] == "full":  # checkpoints/system.yaml's parts
        assert ("switcher (checkpoints/switcher.pt, exposed to mean 120 (gain <= 8)) with StillViewGate"
                in result["system_description"])
        assert "with LastSeenMemory" in result["system_description"]


def test_demo_phase1_system(tmp_path):
    pose_path = tmp_path / "pose.pt"
    export_pose_controller(pose_path, PoseController(hidden_size=TINY_HIDDEN, embed_size=TINY_HIDDEN,
                                                     head_size=TINY_HIDDEN), config={}, summary={})
    result, out = _run(tmp_path, "system=phase1", f"pose_checkpoint={pose_path}", "scenario=urban_city",
                       f"num_cameras={FEW_CAMERAS}")
    _check_artefacts(result, out, "urban_city", FEW_CAMERAS)
    shares = result["per_controller"]
    assert result["system"] == "phase1"
    assert sum(m["fraction_of_steps"] for m in shares.values()) == pytest.approx(1.0)


def test_demo_full_system_uses_a_vision_checkpoint_when_present(tmp_path):
    """Shipping checkpoints/vision_controller.pt switches `make demo` to the full system, no code change."""
    from pamc_torchrl.modules.vision import VisionController
    from pamc_torchrl.training.phase2 import export_vision_system

    pose_path, vision_path = tmp_path / "pose.pt", tmp_path / "vision.pt"
    export_pose_controller(pose_path, PoseController(hidden_size=TINY_HIDDEN, embed_size=TINY_HIDDEN,
                                                     head_size=TINY_HIDDEN), config={}, summary={})
    vision = VisionController(image_size=(RESOLUTION, RESOLUTION), feature_size=TINY_HIDDEN, hidden_size=TINY_HIDDEN)
    export_vision_system(vision_path, vision, LearnedSwitcher(feature_size=TINY_HIDDEN, hidden_sizes=(TINY_HIDDEN,)),
                         config={}, summary={})
    cfg = demo.DemoConfig(vision_checkpoint=str(vision_path), pose_checkpoint=str(pose_path))
    assert demo.resolve_system(cfg) == "full"
    result, out = _run(tmp_path, f"vision_checkpoint={vision_path}", f"pose_checkpoint={pose_path}",
                       f"num_cameras={FEW_CAMERAS}")
    _check_artefacts(result, out, num_cameras=FEW_CAMERAS)
    assert result["system"] == "full"
    assert "vision.pt's own" in result["system_description"]  # the shipped switcher belongs to another vision file
    assert 0.0 <= result["switcher_accuracy"] <= 1.0
    contents = recording_contents(out / "demo_garden.rrd")
    assert all(contents[f"/plots/switch_prob/camera_{i}"].rows == STEPS for i in range(FEW_CAMERAS))


def test_demo_rejects_unknown_system_and_missing_checkpoints(tmp_path):
    with pytest.raises(ValueError, match="system='nope' is not allowed: expected one of 'auto', 'full'"):
        demo.resolve_system(demo.DemoConfig(system="nope"))
    with pytest.raises(CheckpointError, match="needs"):
        demo.resolve_system(demo.DemoConfig(system="phase1", pose_checkpoint=str(tmp_path / "missing.pt")))

"""recipes/eval_vision.py: the phase-2 quality table runs recipes/evaluate.py per (policy, map)."""

from __future__ import annotations

from pathlib import Path

import pytest
from recipe_loading import load_recipe

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.sapien
def test_vision_table_runs_the_shipped_system_and_reports_the_switcher():
    module = load_recipe("eval_vision")
    results = module.vision_table(str(REPO / "checkpoints" / "vision_controller.pt"),
                                  str(REPO / "checkpoints" / "pose_controller.pt"), policies=("ours",),
                                  maps=("garden",), episodes=1, max_steps=5, workers=1,
                                  early_termination=False)  # the override evaluate.py accepts (garden never ends early)
    assert list(results) == ["ours/garden"]
    r = results["ours/garden"]
    assert 0.0 <= r["switcher_accuracy"] <= 1.0 and 0.0 <= r["success_rate"] <= 1.0
    assert set(r["per_controller"]) <= {"pose", "vision"} and len(r["per_camera"]["mean_error_deg"]) == 4

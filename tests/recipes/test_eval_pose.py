"""recipes/eval_pose.py: the phase-1 quality table (shipped pose controller vs the references)."""

from __future__ import annotations

from pathlib import Path

from recipe_loading import load_recipe

REPO = Path(__file__).resolve().parents[2]


def test_pose_table_rows_rank_the_shipped_controller_between_oracle_and_random():
    rows = load_recipe("eval_pose").pose_table(str(REPO / "checkpoints" / "pose_controller.pt"), cameras=(3,), maps=("garden",),
                                policies=("pose", "oracle", "random"), episodes=4, max_steps=60)
    assert [(r["n"], r["map"], r["policy"]) for r in rows] == [(3, "garden", p) for p in ("pose", "oracle", "random")]
    err = {r["policy"]: r["blind_err"] for r in rows}
    assert err["oracle"] < err["pose"] < err["random"]
    assert all(0.0 <= r["blind_sr"] <= 1.0 and r["all_err"] > 0 for r in rows)
    for r in rows:  # N=3: 1 or 2 cameras see; the pooled blind error lies between the groups' errors
        groups = r["blind_err_by_seeing"]
        assert set(groups) <= {"1", "2"} and groups
        assert min(groups.values()) - 1e-3 <= r["blind_err"] <= max(groups.values()) + 1e-3

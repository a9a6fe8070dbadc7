"""The code's docstrings and comments speak of releases and plain facts, and name files that exist."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SESSION = re.compile(r"\b[Ss]essions?[ -]?\d+")
"""A numbered work session ("session 24", "session-25"): history for docs/, not a fact of the code."""
CODE = sorted([*(REPO / "pamc_torchrl").rglob("*.py"), *(REPO / "recipes").rglob("*.py"),
               *(REPO / "recipes").rglob("*.yaml")])


@pytest.mark.parametrize("path", CODE, ids=lambda p: str(p.relative_to(REPO)))
def test_no_session_numbers_in_the_code(path):
    hits = [f"{path.relative_to(REPO)}:{i}: {line.strip()}"
            for i, line in enumerate(path.read_text().splitlines(), start=1) if SESSION.search(line)]
    assert not hits, "speak of releases instead (the release's switcher, an earlier release):\n" + "\n".join(hits)


def test_eval_vision_names_files_that_exist():
    """Its module docstring used to name checkpoints/vision_controller_eval.json, gone since a release moved it."""
    docstring = ast.get_docstring(ast.parse((REPO / "recipes" / "eval_vision.py").read_text()))
    named = set(re.findall(r"(?:checkpoints|docs|recipes)/[\w./-]+\.\w+", docstring))
    assert "docs/runs/previous_release/vision_controller_eval.json" in named
    assert [p for p in sorted(named) if not (REPO / p).is_file()] == []

"""The code's docstrings and comments, the docs and the records speak of releases and plain facts, and name files
that exist; no tracked file's path names a work session either."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SESSION = re.compile(r"\bsessions?[ -]?\d+"
                     r"|\b(?:this|that|these|those|previous|next|last|earlier|later|current|same|work)[ -]sessions?\b",
                     re.IGNORECASE)
"""A work session, numbered ("session 24", "sessions 19-23", "session-25") or pointed at ("this session", "the
previous session"): history, which CHANGELOG.md tells by release. The word alone is not matched, so a training
run's resumed sessions or a third-party library's session object may still be named."""
SKIPPED = (".git", ".venv", "runs", ".cache")
"""Folders that are not the repository's own text: git's store, the environment, local run outputs, caches."""


def _tracked() -> list[str]:
    """The repository's files, relative: git's index where there is one, else a walk that skips :data:`SKIPPED`."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
        return sorted(p for p in out.decode().split("\0") if p and (REPO / p).is_file())
    except (OSError, subprocess.CalledProcessError):
        return sorted(str(p.relative_to(REPO)) for p in REPO.rglob("*")
                      if p.is_file() and not set(p.relative_to(REPO).parts) & set(SKIPPED))


def _is_worded(rel: str) -> bool:
    """Whether the file is prose or a record whose words :data:`SESSION` checks."""
    path = Path(rel)
    top, suffix = path.parts[0], path.suffix
    if rel == "tests/test_code_wording.py":  # this file spells out what it refuses
        return False
    return (rel in ("README.md", "CHANGELOG.md")
            or (top in ("pamc_torchrl", "recipes") and suffix in (".py", ".yaml"))
            or (top == "docs" and suffix == ".md")
            or (top == "docs" and path.parts[1:2] == ("runs",) and suffix in (".py", ".yaml", ".yml", ".json"))
            or (top == "docs" and len(path.parts) == 2 and suffix in (".json", ".yaml"))
            or (top == "checkpoints" and suffix in (".yaml", ".yml"))
            or (top == "notebooks" and suffix in (".ipynb", ".py"))
            or top in ("examples", "scripts")
            or (top == "tests" and suffix == ".py"))


WORDED = [rel for rel in _tracked() if _is_worded(rel)]


def _session_hits(rel: str) -> list[str]:
    try:
        text = (REPO / rel).read_text()
    except UnicodeDecodeError:  # a binary file under examples/ or scripts/ has no prose
        return []
    return [f"{rel}:{i}: {line.strip()[:200]}" for i, line in enumerate(text.splitlines(), start=1)
            if SESSION.search(line)]


def test_the_check_covers_the_docs_and_the_records():
    for rel in ("README.md", "CHANGELOG.md", "docs/speed.md", "docs/runs/families/README.md",
                "docs/runs/families/mask_alone/release_0_8.yaml", "docs/runs/families/error_cost/error_cost.py",
                "docs/benchmark_switcher.json", "checkpoints/switcher.yaml", "recipes/evaluate.py"):
        assert rel in WORDED, rel
    assert any(rel.startswith("notebooks/") for rel in WORDED)
    assert any(rel.startswith("pamc_torchrl/") for rel in WORDED)


def test_the_pattern_finds_work_sessions_and_not_other_sessions():
    for line in ("session 24's release", "Sessions 19-23's switcher", "the session-19 rule", "## Session 12: more",
                 "one run at the start of this session", "the previous session found", "no other value is tried "
                 "this session", "in the last sessions"):
        assert SESSION.search(line), line
    for line in ("wall time summed over resumed sessions", "session_start = time.perf_counter()",
                 "a ray session", "requests.Session()", "an HTTP session per worker"):
        assert not SESSION.search(line), line


@pytest.mark.parametrize("rel", WORDED)
def test_no_work_sessions_in_the_code_or_the_docs(rel):
    hits = _session_hits(rel)
    assert not hits, "speak of releases instead (0.8's switcher, an earlier release, the study before):\n" + \
        "\n".join(hits)


def test_no_path_names_a_session():
    named = [rel for rel in _tracked() if "session" in rel.lower()]
    assert not named, "name the folder or file by its release (release_0_8.yaml) or by what it holds:\n" + \
        "\n".join(named)


def test_eval_vision_names_files_that_exist():
    """Its module docstring used to name checkpoints/vision_controller_eval.json, gone since a release moved it."""
    docstring = ast.get_docstring(ast.parse((REPO / "recipes" / "eval_vision.py").read_text()))
    named = set(re.findall(r"(?:checkpoints|docs|recipes)/[\w./-]+\.\w+", docstring))
    assert "docs/runs/previous_release/vision_controller_eval.json" in named
    assert [p for p in sorted(named) if not (REPO / p).is_file()] == []

"""The repository clones in seconds: weights live under checkpoints/ only, and the rest of the tracked files stay
small. A study folder (docs/runs/...) keeps its README and small figures and records; what its committed command
writes beyond that (weights, data chunks, long logs) is rebuilt, not committed."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LIMIT_BYTES = 15_000_000
"""The tracked files outside checkpoints/, together (``git ls-files`` sizes)."""
STUDY_FILE_BYTES = 2_000_000
"""One tracked file under docs/runs/."""
WEIGHT_SUFFIXES = (".pt", ".pth", ".ckpt", ".safetensors", ".onnx")


def _tracked() -> dict[str, int]:
    """Each tracked file that is in the work tree, by its path relative to the repository, and its size in bytes."""
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, check=True, capture_output=True).stdout
    sizes = {}
    for name in out.decode().split("\0"):
        path = REPO / name
        if name and path.is_file() and not path.is_symlink():
            sizes[name] = path.stat().st_size
    return sizes


def _largest(sizes: dict[str, int], n: int = 10) -> str:
    return "\n".join(f"  {size:>11,d}  {name}" for name, size in sorted(sizes.items(), key=lambda kv: -kv[1])[:n])


def test_tracked_files_outside_checkpoints_stay_under_15_mb():
    outside = {name: size for name, size in _tracked().items() if not name.startswith("checkpoints/")}
    total = sum(outside.values())
    assert total < LIMIT_BYTES, (f"the tracked files outside checkpoints/ hold {total:,d} bytes (the limit: "
                                 f"{LIMIT_BYTES:,d}); the largest:\n{_largest(outside)}")


def test_weights_are_tracked_under_checkpoints_only():
    # tests/ keeps small fixtures of its own (tests/world/data: recorded map layouts, not weights)
    stray = sorted(name for name in _tracked() if name.lower().endswith(WEIGHT_SUFFIXES)
                   and not name.startswith(("checkpoints/", "tests/")))
    assert stray == [], "weights belong under checkpoints/ (a study names the command that rebuilds its own):\n" + \
        "\n".join(stray)


def test_every_study_file_is_small_and_not_empty():
    study = {name: size for name, size in _tracked().items() if name.startswith("docs/runs/")}
    assert study, "no tracked file under docs/runs/"
    big = {name: size for name, size in study.items() if size > STUDY_FILE_BYTES}
    assert not big, f"files over {STUDY_FILE_BYTES:,d} bytes under docs/runs/:\n{_largest(big)}"
    empty = sorted(name for name, size in study.items() if size == 0)
    assert empty == [], "empty files under docs/runs/:\n" + "\n".join(empty)

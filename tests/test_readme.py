"""The README's code runs as written: every ``python`` block, in order, in one namespace (as a
reader pastes them one after the other)."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_its_examples():
    assert len(BLOCKS) >= 3


def test_every_python_block_runs():
    namespace: dict = {}
    for i, block in enumerate(BLOCKS):
        exec(compile(block, f"README.md python block {i}", "exec"), namespace)
    assert 0.0 < namespace["metrics"]["success_rate"] <= 1.0      # quickstart
    assert namespace["losses"]["loss_objective"].grad_fn is not None  # the phase-1 loss
    assert namespace["td"].shape == (8, 100)                        # your own map


def test_the_readme_stays_short():
    # Users read it top to bottom: history, speed tables and training logs belong in docs/*.md.
    assert README.stat().st_size <= 15_000

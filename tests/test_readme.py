"""The README's code that users copy runs as written."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _section(title: str) -> str:
    text = README.read_text()
    start = text.index(f"\n{title}\n")
    end = text.find("\n#", start + len(title) + 2)
    return text[start:end if end != -1 else None]


def test_your_own_map_snippet_runs():
    blocks = re.findall(r"```python\n(.*?)```", _section("### Your own map"), flags=re.S)
    assert blocks, "the section has a python block"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md (Your own map)", "exec"), namespace)
    assert namespace["td"].shape == (8, 100)

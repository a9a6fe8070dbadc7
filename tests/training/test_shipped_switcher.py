"""The shipped switcher file is what its committed command builds from committed files, byte for byte."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "checkpoints/switcher_ensemble.pt"


def test_the_shipped_switcher_rebuilds_byte_for_byte_from_its_members(tmp_path):
    manifest = yaml.safe_load((REPO / "checkpoints/switcher_ensemble.yaml").read_text())
    script, target = manifest["command"].split()[1:]
    assert target == "checkpoints/switcher_ensemble.pt"
    out = tmp_path / "switcher_ensemble.pt"
    subprocess.run([sys.executable, script, str(out)], cwd=REPO, check=True, capture_output=True)
    assert out.read_bytes() == SHIPPED.read_bytes()
    # every member the manifest names is a committed file
    for member in manifest["members"]:
        assert (REPO / member["file"].split()[0]).is_file(), member["file"]

"""scripts/apt_upgrades.awk: which packages `apt-get install -s` would upgrade, on canned apt outputs.

scripts/setup_vulkan.sh refuses to upgrade installed system packages unless told to; these
outputs are the three cases a fresh or a used Debian 12 machine produces.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

AWK = Path(__file__).resolve().parents[2] / "scripts" / "apt_upgrades.awk"

NEW_INSTALL = """\
Reading package lists...
Building dependency tree...
Reading state information...
libllvm15 is already the newest version (1:15.0.6-4+b1).
The following NEW packages will be installed:
  libvulkan1 patchelf
0 upgraded, 2 newly installed, 0 to remove and 171 not upgraded.
Inst libvulkan1 (1.3.239.0-1 Debian:12.15/oldstable [amd64])
Inst patchelf (0.14.3-1+b1 Debian:12.15/oldstable [amd64])
Conf libvulkan1 (1.3.239.0-1 Debian:12.15/oldstable [amd64])
Conf patchelf (0.14.3-1+b1 Debian:12.15/oldstable [amd64])
"""

UPGRADE = """\
The following NEW packages will be installed:
  libvulkan1
The following packages will be upgraded:
  libc6 libstdc++6
2 upgraded, 1 newly installed, 0 to remove and 169 not upgraded.
Inst libc6 [2.36-9+deb12u9] (2.36-9+deb12u13 Debian:12.15/oldstable [amd64]) []
Inst libstdc++6 [12.2.0-14] (12.2.0-14+deb12u1 Debian:12.15/oldstable [amd64])
Inst libvulkan1 (1.3.239.0-1 Debian:12.15/oldstable [amd64])
Conf libc6 (2.36-9+deb12u13 Debian:12.15/oldstable [amd64])
Conf libstdc++6 (12.2.0-14+deb12u1 Debian:12.15/oldstable [amd64])
Conf libvulkan1 (1.3.239.0-1 Debian:12.15/oldstable [amd64])
"""

ALREADY_INSTALLED = """\
Reading package lists...
libvulkan1 is already the newest version (1.3.239.0-1).
patchelf is already the newest version (0.14.3-1+b1).
0 upgraded, 0 newly installed, 0 to remove and 171 not upgraded.
"""


def upgrades(apt_output: str) -> list[str]:
    awk = shutil.which("awk")
    if awk is None:
        pytest.skip("no awk on this machine")
    done = subprocess.run([awk, "-f", str(AWK)], input=apt_output, capture_output=True, text=True, check=True)
    return done.stdout.split()


def test_new_installs_are_not_upgrades():
    # The "[amd64]" at the end of every Inst line once made each new install look like an upgrade.
    assert upgrades(NEW_INSTALL) == []


def test_upgrades_are_listed_by_name():
    assert upgrades(UPGRADE) == ["libc6", "libstdc++6"]


def test_nothing_to_install():
    assert upgrades(ALREADY_INSTALLED) == []


def test_ci_sets_no_variable_the_readme_does_not():
    ci = (AWK.parents[1] / ".ci" / "run").read_text()
    exported = [line.split()[1].split("=")[0] for line in ci.splitlines() if line.startswith("export ")]
    assert not [name for name in exported if name.startswith("PAMC_")], exported

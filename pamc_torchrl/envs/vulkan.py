"""Finding a Vulkan driver SAPIEN 3 can render with, and saying clearly when there is none.

On a machine without a GPU, ``make setup`` (``scripts/setup_vulkan.sh``) unpacks Mesa's
software driver (lavapipe) into ``<repo>/.cache/vulkan/`` and writes ``icd.json`` there.
A process only needs ``VK_ICD_FILENAMES`` pointing at that file to render, so
:func:`use_project_vulkan_driver` sets it before SAPIEN is imported, unless the user chose
a driver already (``VK_ICD_FILENAMES`` / ``VK_DRIVER_FILES`` set) or the file does not exist
(a machine whose own Vulkan driver works: the set-up script then leaves no ``icd.json``).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["PROJECT_ICD_PATH", "VulkanDeviceError", "use_project_vulkan_driver", "missing_device_message"]

PROJECT_ICD_PATH = Path(__file__).resolve().parents[2] / ".cache" / "vulkan" / "icd.json"
"""The software driver's manifest written by ``scripts/setup_vulkan.sh`` (editable installs)."""

_DRIVER_VARIABLES = ("VK_ICD_FILENAMES", "VK_DRIVER_FILES")
FIX_COMMAND = "make setup"


class VulkanDeviceError(RuntimeError):
    """SAPIEN found no Vulkan device it can render with."""


def use_project_vulkan_driver() -> bool:
    """Points the Vulkan loader at the project's software driver when nothing else is chosen.

    Returns:
        Whether ``VK_ICD_FILENAMES`` was set by this call.
    """
    if any(os.environ.get(name) for name in _DRIVER_VARIABLES) or not PROJECT_ICD_PATH.is_file():
        return False
    os.environ["VK_ICD_FILENAMES"] = str(PROJECT_ICD_PATH)
    return True


def missing_device_message(cause: BaseException | str) -> str:
    """One message saying what is missing and the command that fixes it."""
    chosen = {n: os.environ[n] for n in _DRIVER_VARIABLES if os.environ.get(n)}
    shown = ", ".join(f"{n}={v!r}" for n, v in chosen.items()) or "none set"
    if not PROJECT_ICD_PATH.is_file():
        driver = f"the project's software driver {PROJECT_ICD_PATH} is missing"
    elif any(v != str(PROJECT_ICD_PATH) for v in chosen.values()):
        driver = (f"the project's software driver {PROJECT_ICD_PATH} was not used because a driver variable "
                  f"points elsewhere (unset it to use the project's driver)")
    else:
        driver = f"the project's software driver {PROJECT_ICD_PATH} was used and gave no device"
    return (
        f"SAPIEN could not find a Vulkan rendering device ({cause}). SAPIEN 3 needs a Vulkan driver with "
        f"descriptorBindingPartiallyBound: a GPU driver, or Mesa >= 23 lavapipe on a CPU-only machine "
        f"(Debian 12's own Mesa 22 lavapipe lacks it). Vulkan driver variables: {shown}; {driver}. "
        f"Fix: run `{FIX_COMMAND}` in the repository root (it installs Mesa 25 lavapipe into .cache/vulkan/ "
        f"when no working driver is found), then start a new process."
    )

"""pamc-torchrl: Pose-Assisted Multi-Camera collaboration for active object tracking, on TorchRL.

``from pamc_torchrl import load_system``: the shipped system (or yours) from its system file
(:mod:`pamc_torchrl.training.system`); imported on first use, so ``import pamc_torchrl`` stays light.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

__all__ = ["load_system", "load_system_spec", "SystemSpec", "__version__"]


def __getattr__(name: str) -> Any:
    if name in ("load_system", "load_system_spec", "SystemSpec"):
        from pamc_torchrl.training import system

        return getattr(system, name)
    raise AttributeError(f"module 'pamc_torchrl' has no attribute {name!r}")

"""Imports a recipe script (``recipes/<name>.py``) as a module, for tests that call its functions."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

RECIPES = Path(__file__).resolve().parents[1] / "recipes"


def load_recipe(name: str) -> ModuleType:
    """Executes ``recipes/<name>.py`` afresh and returns it as the module ``<name>_recipe``.

    The module is registered in ``sys.modules`` before it runs: dataclasses look their module up
    while the file executes.
    """
    spec = importlib.util.spec_from_file_location(f"{name}_recipe", RECIPES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module

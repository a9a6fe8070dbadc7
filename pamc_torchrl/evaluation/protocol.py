"""The selection protocol: what may guide a choice, and what is only reported.

* **Test maps** (:data:`TEST_MAPS`): held out. ``make table`` evaluates them once per release;
  no checkpoint, stage, weight or threshold is chosen on them. The training recipes refuse them
  as evaluation maps (:func:`check_selection_maps`), since their periodic evaluation picks
  ``best.pt``.
* **Validation** (:data:`VALIDATION_SCENARIOS`, :data:`VALIDATION_SEED`): randomised maps drawn
  from a seed that training never uses (training worlds are drawn from ``seed + iteration``),
  with episodes that run on after the target is lost. Every choice is made here.

Your own test maps: add their names with :func:`add_test_maps` (e.g. in the module you pass
as ``scenario_modules``), and the recipes refuse them too.
"""

from __future__ import annotations

from collections.abc import Iterable

from pamc_torchrl.validation import InvalidValueError

__all__ = ["TEST_MAPS", "VALIDATION_SCENARIOS", "VALIDATION_SEED", "add_test_maps", "check_selection_maps"]

TEST_MAPS: set[str] = {"garden", "urban_city", "parking_deck", "atrium"}
"""Held-out maps: reported by ``make table``, never used for a choice."""
VALIDATION_SCENARIOS: tuple[str, ...] = ("random_room",)
"""The maps the training recipes evaluate on by default."""
VALIDATION_SEED: int = 1_000_000
"""Seed of the validation worlds; far from the training seeds (``seed + iteration``)."""


def add_test_maps(names: Iterable[str]) -> None:
    """Marks more maps as held-out test maps."""
    TEST_MAPS.update(names)


def check_selection_maps(field: str, scenarios: Iterable[str]) -> None:
    """Refuses held-out test maps where a recipe would choose on them.

    Raises:
        InvalidValueError: one of ``scenarios`` is in :data:`TEST_MAPS`.
    """
    held_out = [s for s in scenarios if s in TEST_MAPS]
    if held_out:
        raise InvalidValueError(
            f"{field}={list(scenarios)} is not allowed: {', '.join(held_out)} "
            f"{'is a held-out test map' if len(held_out) == 1 else 'are held-out test maps'}; the periodic "
            f"evaluation picks best.pt, so it runs on validation maps only (e.g. {list(VALIDATION_SCENARIOS)}, "
            f"seed {VALIDATION_SEED}; or the 'courtyard' family). Report test maps with make table or "
            "recipes/evaluate.py")

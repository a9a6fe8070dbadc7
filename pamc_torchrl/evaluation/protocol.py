"""The selection protocol: what may guide a choice, and what is only reported.

* **Test maps** (:data:`TEST_MAPS`): held out. ``make table`` evaluates them once per release;
  no checkpoint, stage, weight or threshold is chosen on them. The training recipes refuse them
  as evaluation maps (:func:`check_selection_maps`), since their periodic evaluation picks
  ``best.pt``.
* **Validation** (:data:`VALIDATION_SCENARIOS`, :data:`VALIDATION_SEED`): randomised maps drawn
  from a seed that training never uses (training worlds are drawn from ``seed + iteration``),
  with episodes that run on after the target is lost: ``random_room``, the three map families
  training draws (``hall``, ``square``, ``street``) and three families training never draws
  (``courtyard``, ``corridor``, ``market``: the stand-ins for maps nobody has seen). Every choice
  is made here; ``make table`` reports these apart from the test maps.
* **Release bars** (:data:`ACCEPTANCE`, :func:`acceptance_checks`): what the full system must
  reach on every map, test and validation alike; ``make table`` prints them per map.

Your own test maps: add their names with :func:`add_test_maps` (e.g. in the module you pass
as ``scenario_modules``), and the recipes refuse them too.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from pamc_torchrl.validation import InvalidValueError
from pamc_torchrl.world.generators import HELD_OUT

__all__ = ["ACCEPTANCE", "TEST_MAPS", "TEST_GENERATORS", "VALIDATION_SCENARIOS", "VALIDATION_SEED", "acceptance_checks", "add_test_maps",
           "check_selection_maps"]

TEST_MAPS: set[str] = {"garden", "urban_city", "parking_deck", "atrium"}
"""Held-out maps: reported by ``make table``, never used for a choice."""
TEST_GENERATORS: frozenset[str] = frozenset(HELD_OUT)
"""Held-out world generators (:data:`~pamc_torchrl.world.generators.HELD_OUT`): the fresh-draw test block and the
failure finder draw them, no training mix does, and no choice may be made on them."""
VALIDATION_SCENARIOS: tuple[str, ...] = ("random_room", "hall", "square", "street", "courtyard", "corridor", "market")
"""The validation set. The training recipes' periodic evaluation uses the first (one map keeps it cheap)."""
VALIDATION_SEED: int = 1_000_000
"""Seed of the validation worlds; far from the training seeds (``seed + iteration``)."""


def add_test_maps(names: Iterable[str]) -> None:
    """Marks more maps as held-out test maps."""
    TEST_MAPS.update(names)


def check_selection_maps(field: str, scenarios: Iterable[str]) -> None:
    """Refuses held-out test maps where a recipe would choose on them.

    Raises:
        InvalidValueError: one of ``scenarios`` is in :data:`TEST_MAPS` or :data:`TEST_GENERATORS`.
    """
    held_out = [s for s in scenarios if s in TEST_MAPS or s in TEST_GENERATORS]
    if held_out:
        raise InvalidValueError(
            f"{field}={list(scenarios)} is not allowed: {', '.join(held_out)} "
            f"{_held_out_words(held_out)}; the periodic "
            f"evaluation picks best.pt, so it runs on validation maps only (e.g. {list(VALIDATION_SCENARIOS)}, "
            f"seed {VALIDATION_SEED}). Report test maps with make table or "
            "recipes/evaluate.py")


def _held_out_words(names: list[str]) -> str:
    kinds = {n in TEST_MAPS for n in names}
    one, many = (("test map", "test maps") if kinds == {True} else ("test generator", "test generators")
                 if kinds == {False} else ("test map or generator", "test maps or generators"))
    return f"is a held-out {one}" if len(names) == 1 else f"are held-out {many}"


ACCEPTANCE: dict[str, float] = {
    "max_mean_error_deg": 4.0,
    "min_success_rate": 0.95,
    "max_error_vs_gt_gate": 1.5,
    "min_switcher_specificity": 0.90,
}
"""The full system's bars on every map: Mean Error at most 4 deg, Success Rate at least 95 %, Mean
Error within 1.5x that of the same system with the ground-truth gate, never worse than SV on
either metric, and a switcher that answers "hidden" on at least 90 % of the hidden camera-steps (the labels that
drove the cameras: after the still-view gate, which is part of the shipped switcher)."""


def acceptance_checks(ours: Mapping[str, Any], sv: Mapping[str, Any] | None = None,
                      gt_gate: Mapping[str, Any] | None = None) -> dict[str, bool | None]:
    """Which :data:`ACCEPTANCE` bars one map's evaluation of the full system meets.

    Args:
        ours: the full system's ``metrics.json`` dict (``mean_error_deg``, ``success_rate`` and
            ``gate.gate_specificity``, the labels that drove the cameras, or where it has none
            ``switcher.switcher_specificity``).
        sv: SV's on the same map, or ``None``.
        gt_gate: the ground-truth-gate row's on the same map, or ``None``.

    Returns:
        ``{bar: passed}``; ``None`` where the row it compares with is missing (or no hidden step).

    Examples:
        >>> ours = {"mean_error_deg": 2.0, "success_rate": 0.99, "switcher": {"switcher_specificity": 0.8}}
        >>> acceptance_checks(ours, sv={"mean_error_deg": 9.0, "success_rate": 0.8}, gt_gate=None)
        {'mean_error': True, 'success_rate': True, 'vs_gt_gate': None, 'vs_sv': True, 'specificity': False}
        >>> acceptance_checks({**ours, "gate": {"gate_specificity": 0.93}})["specificity"]  # the labels that drove
        True
    """
    bars = ACCEPTANCE
    err, rate = float(ours["mean_error_deg"]), float(ours["success_rate"])
    specificity = (ours.get("gate") or {}).get("gate_specificity",
                                                (ours.get("switcher") or {}).get("switcher_specificity"))
    return {
        "mean_error": err <= bars["max_mean_error_deg"],
        "success_rate": rate >= bars["min_success_rate"],
        "vs_gt_gate": None if gt_gate is None else err <= bars["max_error_vs_gt_gate"] * float(gt_gate["mean_error_deg"]),
        "vs_sv": None if sv is None else (err <= float(sv["mean_error_deg"]) and rate >= float(sv["success_rate"])),
        "specificity": None if specificity is None or specificity != specificity
        else float(specificity) >= bars["min_switcher_specificity"],
    }

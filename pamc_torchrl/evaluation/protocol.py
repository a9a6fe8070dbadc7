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

__all__ = ["ACCEPTANCE", "FRESH_DRAW", "FRESH_DRAW_SEED_BASE", "TEST_MAPS", "TEST_GENERATORS", "VALIDATION_SCENARIOS",
           "fresh_draw_seed", "fresh_draw_checks", "VALIDATION_SEED", "acceptance_checks", "add_test_maps",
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


FRESH_DRAW_SEED_BASE: int = 3_000_000
"""Fresh-draw test seeds start here: far above the training seeds and the validation seeds."""


def fresh_draw_seed(commit: str) -> int:
    """The fresh-draw test block's seed for a release: derived from its commit, so every release meets new worlds.

    Args:
        commit: the release commit's hash (hex, at least 8 characters).

    Examples:
        >>> fresh_draw_seed("f003f31c0ffee")
        3790684
    """
    if not isinstance(commit, str) or len(commit) < 8 or any(c not in "0123456789abcdefABCDEF" for c in commit):
        raise InvalidValueError(f"commit={commit!r} must be a git commit hash (at least 8 hex digits)")
    return FRESH_DRAW_SEED_BASE + int(commit[:8], 16) % 1_000_000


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


FRESH_DRAW: dict[str, float] = {
    "max_mean_error_deg": 3.0,
    "max_generator_error_deg": 4.0,
    "min_generator_success_rate": 0.95,
    "max_p90_world_error_deg": 6.0,
    "max_vs_pose_env": 2.0,
    "max_error_vs_gt_gate": 1.5,
    "min_gate_recall": 0.90,
    "min_gate_specificity": 0.90,
}
"""The fresh-draw block's bars: over all its worlds a Mean Error of at most 3 deg and a 90th-percentile world of at
most 6 deg; on each held-out generator at most 4 deg and at least 95 % Success, better than SV on both, within 1.5x
the GT gate and 2x the pose env's ``pose + memory`` row on the same worlds, and gate recall and specificity of at
least 0.90 (recall counts as much as specificity: a bar on one alone invites trading the other away)."""


def fresh_draw_checks(summary: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, bool | None]]:
    """Which :data:`FRESH_DRAW` bars the fresh-draw block meets, per generator and for ``"all"``.

    Args:
        summary: :func:`~pamc_torchrl.evaluation.atlas.summarize` of the block's records (per generator, and
            ``"all"``), with the SV, GT-gate and pose-env figures where they were run.

    Returns:
        ``{generator: {bar: passed}}``; a bar is ``None`` where its reference was not run.

    Examples:
        >>> s = {"office": {"mean_error_deg": 2.5, "success_rate": 0.99, "gate_recall": 0.93, "gate_specificity": 0.95,
        ...                 "sv_mean_error_deg": 9.0, "sv_success_rate": 0.7, "p90_world_error_deg": 4.0}}
        >>> fresh_draw_checks(s)["office"]["mean_error"], fresh_draw_checks(s)["office"]["vs_gt_gate"]
        (True, None)
    """
    bars = FRESH_DRAW
    out: dict[str, dict[str, bool | None]] = {}
    for name, s in summary.items():
        err, rate = float(s["mean_error_deg"]), float(s["success_rate"])
        ref = lambda k: s.get(k) if s.get(k) == s.get(k) else None  # noqa: E731  (missing or NaN: not run)
        sv_err, sv_rate, gt, pose = (ref("sv_mean_error_deg"), ref("sv_success_rate"), ref("gt_gate_mean_error_deg"),
                                     ref("pose_env_mean_error_deg"))
        checks: dict[str, bool | None] = {
            "mean_error": err <= (bars["max_mean_error_deg"] if name == "all" else bars["max_generator_error_deg"]),
            "success_rate": rate >= bars["min_generator_success_rate"],
            "vs_sv": None if sv_err is None or sv_rate is None else err <= sv_err and rate >= sv_rate,
            "vs_gt_gate": None if gt is None else err <= bars["max_error_vs_gt_gate"] * gt,
            "vs_pose_env": None if pose is None else err <= bars["max_vs_pose_env"] * pose,
            "gate_recall": None if ref("gate_recall") is None else s["gate_recall"] >= bars["min_gate_recall"],
            "gate_specificity": None if ref("gate_specificity") is None
            else s["gate_specificity"] >= bars["min_gate_specificity"],
        }
        if name == "all":
            checks["p90_world"] = float(s["p90_world_error_deg"]) <= bars["max_p90_world_error_deg"]
        out[name] = checks
    return out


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

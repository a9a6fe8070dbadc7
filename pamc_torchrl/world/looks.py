"""How a map looks: obstacle and ground kinds (open registries), texture patterns, light schedules.

A :class:`~pamc_torchrl.world.Layout` stores each obstacle's kind as an index into
:data:`OBSTACLE_KINDS` and the ground's as an index into :data:`GROUND_KINDS`; the SAPIEN
renderer dresses every kind from its entry here, so a new kind (a shelf, a kiosk, a fountain)
needs one :func:`register_obstacle_kind` call and no edit of the renderer.

Kind ids are positions in registration order: register your kinds at import time of the
module that defines your maps, and pass that module to the recipes
(``scenario_modules=[my_pkg.maps]``) so that every process registers them in the same order.

Examples:
    >>> kind = register_obstacle_kind(ObstacleKind("kiosk", pattern="stripes", tile_m=(0.5, 0.8)), replace=True)
    >>> OBSTACLE_KINDS[KIND["kiosk"]]
    'kiosk'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pamc_torchrl.validation import InvalidValueError

__all__ = [
    "TEXTURE_PATTERNS", "ObstacleKind", "GroundKind", "LightSchedule",
    "OBSTACLE_KINDS", "KIND", "GROUND_KINDS", "register_obstacle_kind", "register_ground_kind",
    "obstacle_kind", "ground_kind",
]

#: Procedural texture patterns a layout may name (``Layout.*_texture`` index this tuple).
TEXTURE_PATTERNS: tuple[str, ...] = ("plain", "noise", "stripes", "checker", "dots", "grid")

_RENDER_PATTERNS = (*TEXTURE_PATTERNS, "windows", "car")
"""Patterns :func:`~pamc_torchrl.envs.textures.texture_image` draws (the last two only as a kind's own look)."""


@dataclass(frozen=True)
class ObstacleKind:
    """An obstacle kind and its default look.

    Attributes:
        name: the kind's name (what maps write in ``kind:``).
        pattern: texture pattern every obstacle of this kind wears (``"windows"`` for
            buildings, ``"car"``...); ``None`` uses each obstacle's own ``texture``.
        tile_m: ``(low, high)`` range the texture's repeat length is drawn from, in metres;
            ``None`` stretches one image over each face.
        glow_top: draw a bright sphere in the top of a cylinder of this kind (street lamps).
        description: one line for docs.
    """

    name: str
    pattern: str | None = None
    tile_m: tuple[float, float] | None = (0.6, 2.0)
    glow_top: bool = False
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidValueError(f"ObstacleKind name={self.name!r} must be a non-empty string")
        if self.pattern is not None and self.pattern not in _RENDER_PATTERNS:
            raise InvalidValueError(f"ObstacleKind {self.name!r}: pattern={self.pattern!r} is not allowed: expected "
                                    f"None or one of {', '.join(map(repr, _RENDER_PATTERNS))}")
        if self.tile_m is not None and not (len(self.tile_m) == 2 and 0 < self.tile_m[0] <= self.tile_m[1]):
            raise InvalidValueError(f"ObstacleKind {self.name!r}: tile_m={self.tile_m!r} must be (low, high) "
                                    "with 0 < low <= high, or None")


@dataclass(frozen=True)
class GroundKind:
    """A ground (and wall) surface kind.

    Attributes:
        name: the kind's name (``ground_kind:`` of a map).
        tile_m: ``(low, high)`` range of the texture's repeat length in metres.
        second_color: the pattern's contrast colour (``None``: the texture's default).
    """

    name: str
    tile_m: tuple[float, float] = (1.0, 3.0)
    second_color: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class LightSchedule:
    """A deterministic change of the sun's (and sky's) intensity over an episode.

    Attributes:
        dip: fraction the intensity loses at the darkest point (0: constant light).
        period_s: simulated seconds of one bright-dark-bright cycle.
    """

    dip: float = 0.0
    period_s: float = 30.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.dip < 1.0:
            raise InvalidValueError(f"LightSchedule dip={self.dip!r} is not allowed: expected a number in [0, 1)")
        if not self.period_s > 0:
            raise InvalidValueError(f"LightSchedule period_s={self.period_s!r} is not allowed: expected a number > 0")

    def factor(self, time_s: float) -> float:
        """Intensity multiplier at ``time_s`` seconds into the episode (1 at the start)."""
        return 1.0 - self.dip * 0.5 * (1.0 - math.cos(2.0 * math.pi * time_s / self.period_s))


class _KindRegistry:
    """Kinds by name, with ids in registration order (what a Layout stores)."""

    def __init__(self, what: str, field: str, adder: str) -> None:
        self.what, self.field, self.adder = what, field, adder
        self.names: list[str] = []
        self.ids: dict[str, int] = {}
        self.kinds: dict[str, ObstacleKind | GroundKind] = {}

    def register(self, kind, replace: bool):
        if kind.name in self.kinds and not replace:
            raise InvalidValueError(f"{self.what} {kind.name!r} is already registered; pass replace=True to change it")
        if kind.name not in self.kinds:
            self.ids[kind.name] = len(self.names)
            self.names.append(kind.name)
        self.kinds[kind.name] = kind
        return kind

    def get(self, name_or_id: str | int):
        name = self.names[name_or_id] if isinstance(name_or_id, int) else name_or_id
        try:
            return self.kinds[name]
        except KeyError:
            raise InvalidValueError(f"{self.field}={name!r} is not a registered {self.what}; registered: "
                                    f"{', '.join(self.names)} (add one with {self.adder})") from None


_OBSTACLES = _KindRegistry("obstacle kind", "kind", "register_obstacle_kind")
_GROUNDS = _KindRegistry("ground kind", "ground_kind", "register_ground_kind")

OBSTACLE_KINDS: list[str] = _OBSTACLES.names
"""Registered obstacle kind names; a kind's id is its position here (read it, do not edit it)."""
KIND: dict[str, int] = _OBSTACLES.ids
"""Obstacle kind name -> id."""
GROUND_KINDS: list[str] = _GROUNDS.names
"""Registered ground kind names; ``Layout.ground_kind`` indexes this list."""


def register_obstacle_kind(kind: ObstacleKind, *, replace: bool = False) -> ObstacleKind:
    """Adds an obstacle kind (``replace=True`` changes the look of an existing one, keeping its id).

    Raises:
        ValueError: the name is taken and ``replace`` is false.
    """
    return _OBSTACLES.register(kind, replace)


def register_ground_kind(kind: GroundKind, *, replace: bool = False) -> GroundKind:
    """Adds a ground kind (``replace=True`` changes an existing one, keeping its id)."""
    return _GROUNDS.register(kind, replace)


def obstacle_kind(name_or_id: str | int) -> ObstacleKind:
    """The registered kind of a name or id, with an error listing the registered names."""
    return _OBSTACLES.get(name_or_id)


def ground_kind(name_or_id: str | int) -> GroundKind:
    """The registered ground kind of a name or id."""
    return _GROUNDS.get(name_or_id)


# The built-in kinds, in the order of the ids the shipped layouts use.
for _kind in (
    ObstacleKind("block", tile_m=(0.6, 2.0), description="a box of any size (random_room)"),
    ObstacleKind("pillar", tile_m=(0.4, 1.5), description="a cylinder, from thin pole to column (random_room)"),
    ObstacleKind("stone", tile_m=(0.9, 1.3)),
    ObstacleKind("fence", tile_m=(0.4, 0.6)),
    ObstacleKind("trunk", tile_m=(0.3, 0.5)),
    ObstacleKind("canopy", tile_m=(0.9, 1.3), description="a tree's crown; the person walks under it"),
    ObstacleKind("bush", tile_m=(0.6, 0.9)),
    ObstacleKind("building", pattern="windows", tile_m=(3.0, 3.0)),
    ObstacleKind("bench", tile_m=(0.3, 0.5)),
    ObstacleKind("lamp", pattern="plain", tile_m=(1.0, 1.0), glow_top=True),
    ObstacleKind("car", pattern="car", tile_m=None),
    ObstacleKind("planter", tile_m=(0.5, 0.8)),
    ObstacleKind("rack", pattern="stripes", tile_m=(0.5, 1.0), description="a long warehouse rack (hall)"),
    ObstacleKind("stall", tile_m=(0.4, 0.8), description="market stall or kiosk"),
    ObstacleKind("mannequin", pattern="plain", tile_m=None,
                 description="a person-sized, person-coloured figure: a distractor"),
    ObstacleKind("statue", tile_m=(0.3, 0.6), description="a statue on its plinth"),
    ObstacleKind("bollard", pattern="plain", tile_m=None, description="a short post"),
    ObstacleKind("sign", tile_m=(0.3, 0.6), description="a sign board or a poster pillar"),
    # Kinds of the wide generators (pamc_torchrl/world/generators.py); appended, so earlier ids stay.
    ObstacleKind("ceiling", pattern="grid", tile_m=(0.6, 1.2),
                 description="a ceiling or canopy slab over the walkable area; the person walks under it"),
    ObstacleKind("partition", tile_m=(0.4, 1.0), description="an office partition or screen, 1.2-1.6 m"),
    ObstacleKind("counter", tile_m=(0.4, 1.0), description="a shop counter or reception desk"),
    ObstacleKind("desk", tile_m=(0.3, 0.6), description="a desk or table"),
    ObstacleKind("container", pattern="stripes", tile_m=(0.3, 0.5), description="a shipping container stack"),
    ObstacleKind("train", pattern="windows", tile_m=(2.0, 3.0), description="a stopped train along a platform"),
    ObstacleKind("hedge", tile_m=(0.5, 0.8), description="a hedge, knee to chest height"),
    ObstacleKind("column", tile_m=(0.4, 1.2), description="a column of a row (platform, car park, arcade)"),
):
    register_obstacle_kind(_kind)
for _ground in (GroundKind("room", (1.0, 3.0)), GroundKind("grass", (1.5, 2.5)),
                GroundKind("street", (3.0, 5.0), second_color=(0.44, 0.44, 0.45))):
    register_ground_kind(_ground)
del _kind, _ground

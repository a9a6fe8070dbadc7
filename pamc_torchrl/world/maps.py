"""Bring your own map: a declarative description of a fixed site, in Python or in a YAML/JSON file.

A :class:`MapSpec` lists what a camera network's site has: the walkable area, walls, boxes and
cylinders (each with a kind and a look), the route the person walks, the camera mounts and
the light. :meth:`MapSpec.register` makes it a scenario that both envs, every recipe and the
shipped policy use by name; ``garden`` and ``urban_city`` are built this way
(:mod:`pamc_torchrl.world.fixed_maps`).

Examples:
    >>> hall = MapSpec(
    ...     name="doc_hall", bounds_m=(-8.0, 8.0, -5.0, 5.0), wall_height_m=4.0, ground_kind="room",
    ...     route=((-6.0, -3.0), (6.0, -3.0), (6.0, 3.0), (-6.0, 3.0)),
    ...     cameras=CameraRing(height_m=3.0),
    ...     boxes=(Box(0.0, 0.0, (3.0, 0.3, 1.5), kind="block", color=(0.6, 0.4, 0.2)),))
    >>> scenario = hall.register(replace=True)
    >>> check_scenario(scenario)
    []
    >>> from pamc_torchrl.envs import PoseTrackingEnv
    >>> PoseTrackingEnv("doc_hall", num_envs=2).rollout(3).shape
    torch.Size([2, 3])

    The same map as a file (``examples/maps/hall.yaml``) is evaluated with
    ``python recipes/evaluate.py scenario=examples/maps/hall.yaml``.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import math
import os
import sys
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

import torch

from pamc_torchrl.validation import InvalidTypeError, InvalidValueError
from pamc_torchrl.world.looks import (
    GROUND_KINDS,
    KIND,
    OBSTACLE_KINDS,
    TEXTURE_PATTERNS,
    LightSchedule,
    ObstacleKind,
    ground_kind,
    obstacle_kind,
    register_obstacle_kind,
)
from pamc_torchrl.world.scenarios import (
    SCENARIOS,
    Layout,
    Scenario,
    footprint_clear,
    perimeter_points,
    register_scenario,
)

__all__ = [
    "Box", "Cylinder", "CameraMount", "CameraRing", "Light", "Person", "MapSpec",
    "load_map", "register_map_file", "check_scenario", "import_scenario_modules",
    "MAP_FILE_SUFFIXES", "get_scenario", "resolve_scenario",
]

Color = tuple[float, float, float]


def _numbers(where: str, value: Any, count: int) -> tuple[float, ...]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != count \
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
        raise InvalidValueError(f"{where}={value!r} is not allowed: expected {count} numbers")
    return tuple(float(v) for v in value)


def _color(where: str, value: Any) -> Color:
    rgb = _numbers(where, value, 3)
    if not all(0.0 <= c <= 1.0 for c in rgb):
        raise InvalidValueError(f"{where}={value!r} is not allowed: expected an RGB colour, 3 numbers in [0, 1]")
    return rgb  # type: ignore[return-value]


def _number(where: str, value: Any, minimum: float | None = None) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise InvalidValueError(f"{where}={value!r} is not allowed: expected a number")
    if minimum is not None and value < minimum:
        raise InvalidValueError(f"{where}={value!r} is not allowed: expected a number >= {minimum}")
    return float(value)


def _pattern(where: str, value: Any) -> str:
    if value not in TEXTURE_PATTERNS:
        raise InvalidValueError(f"{where}={value!r} is not allowed: expected one of "
                                f"{', '.join(map(repr, TEXTURE_PATTERNS))}")
    return value


def _kind(where: str, value: Any) -> str:
    if value not in KIND:
        raise InvalidValueError(f"{where}={value!r} is not a registered obstacle kind; registered: "
                                f"{', '.join(OBSTACLE_KINDS)} (add one with register_obstacle_kind, or under "
                                "'kinds:' in a map file)")
    return value


def _seed(where: str, value: Any) -> int | None:
    if value is None:
        return None
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < 2**63:
        raise InvalidValueError(f"{where}={value!r} is not allowed: expected an integer in [0, 2**63) or None")
    return value


@dataclass(frozen=True)
class Box:
    """A box standing on the ground (or raised by ``z_bottom_m``), turned by ``yaw_rad``.

    Attributes:
        x_m, y_m: centre of the footprint.
        half_size_m: half extents along its own x, y and the vertical.
        yaw_rad: rotation about the vertical axis.
        kind: a registered obstacle kind (:data:`~pamc_torchrl.world.looks.OBSTACLE_KINDS`).
        color: RGB in [0, 1].
        texture: one of :data:`~pamc_torchrl.world.looks.TEXTURE_PATTERNS` (a kind with its own
            pattern, such as ``building``, ignores it).
        texture_seed: seed of this box's texture image (``None``: drawn from the map's seed).
        z_bottom_m: height of the box's bottom face.
    """

    x_m: float
    y_m: float
    half_size_m: tuple[float, float, float]
    yaw_rad: float = 0.0
    kind: str = "block"
    color: Color = (0.5, 0.5, 0.5)
    texture: str = "plain"
    texture_seed: int | None = None
    z_bottom_m: float = 0.0

    def validate(self, where: str) -> None:
        _number(f"{where}.x_m", self.x_m), _number(f"{where}.y_m", self.y_m)
        half = _numbers(f"{where}.half_size_m", self.half_size_m, 3)
        if min(half) <= 0:
            raise InvalidValueError(f"{where}.half_size_m={list(self.half_size_m)} is not allowed: expected 3 "
                                    "numbers > 0")
        _number(f"{where}.yaw_rad", self.yaw_rad), _kind(f"{where}.kind", self.kind)
        _color(f"{where}.color", self.color), _pattern(f"{where}.texture", self.texture)
        _seed(f"{where}.texture_seed", self.texture_seed), _number(f"{where}.z_bottom_m", self.z_bottom_m)


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder from ``z_bottom_m`` to ``z_top_m`` (a trunk, a canopy, a pole, a column).

    Attributes:
        x_m, y_m: axis position.
        radius_m: radius.
        z_top_m: top.
        z_bottom_m: bottom (a canopy starts above the person's head: the person walks under it).
        kind, color, texture, texture_seed: as for :class:`Box`.
    """

    x_m: float
    y_m: float
    radius_m: float
    z_top_m: float
    z_bottom_m: float = 0.0
    kind: str = "pillar"
    color: Color = (0.5, 0.5, 0.5)
    texture: str = "plain"
    texture_seed: int | None = None

    def validate(self, where: str) -> None:
        _number(f"{where}.x_m", self.x_m), _number(f"{where}.y_m", self.y_m)
        if _number(f"{where}.radius_m", self.radius_m) <= 0:
            raise InvalidValueError(f"{where}.radius_m={self.radius_m!r} is not allowed: expected a number > 0")
        if _number(f"{where}.z_top_m", self.z_top_m) <= _number(f"{where}.z_bottom_m", self.z_bottom_m):
            raise InvalidValueError(f"{where}: z_top_m={self.z_top_m!r} must be above z_bottom_m={self.z_bottom_m!r}")
        _kind(f"{where}.kind", self.kind), _color(f"{where}.color", self.color)
        _pattern(f"{where}.texture", self.texture), _seed(f"{where}.texture_seed", self.texture_seed)


@dataclass(frozen=True)
class CameraMount:
    """One camera's mount, given by hand.

    Attributes:
        x_m, y_m, height_m: the camera's position.
        pitch_deg, yaw_deg: where it looks when an episode starts; ``None`` (both): at the person,
            with the world's initial error (``WorldConfig.init_*_noise_deg``).
    """

    x_m: float
    y_m: float
    height_m: float
    pitch_deg: float | None = None
    yaw_deg: float | None = None

    def validate(self, where: str) -> None:
        _number(f"{where}.x_m", self.x_m), _number(f"{where}.y_m", self.y_m)
        if _number(f"{where}.height_m", self.height_m) <= 0:
            raise InvalidValueError(f"{where}.height_m={self.height_m!r} is not allowed: expected a number > 0")
        if (self.pitch_deg is None) != (self.yaw_deg is None):
            raise InvalidValueError(f"{where}: give both pitch_deg and yaw_deg, or neither (aim at the person)")
        if self.pitch_deg is not None:
            _number(f"{where}.pitch_deg", self.pitch_deg), _number(f"{where}.yaw_deg", self.yaw_deg)


@dataclass(frozen=True)
class CameraRing:
    """Any number of cameras spread evenly along the border of the walkable area, all at one height.

    Attributes:
        height_m: mount height.
        inset_m: distance inside the border.
        phase: where along the perimeter the first camera sits (a fraction of one lap, plus half a
            camera's share), counter-clockwise from the ``(x_min, y_min)`` corner.
    """

    height_m: float = 3.0
    inset_m: float = 0.5
    phase: float = 0.0

    def validate(self, where: str) -> None:
        if _number(f"{where}.height_m", self.height_m) <= 0:
            raise InvalidValueError(f"{where}.height_m={self.height_m!r} is not allowed: expected a number > 0")
        _number(f"{where}.inset_m", self.inset_m, minimum=0.0), _number(f"{where}.phase", self.phase)

    def positions(self, bounds_m: tuple[float, float, float, float], num_cameras: int) -> torch.Tensor:
        """``(N, 3)`` mounts for ``num_cameras`` cameras."""
        b = torch.tensor([bounds_m], dtype=torch.float32)
        frac = (torch.arange(num_cameras, dtype=torch.float32)[None] + 0.5) / num_cameras + self.phase
        xy = perimeter_points(b, frac, self.inset_m)[0]
        return torch.cat([xy, torch.full((num_cameras, 1), self.height_m)], dim=-1)


@dataclass(frozen=True)
class Light:
    """The sun and the sky.

    Attributes:
        direction: the direction sunlight travels (pointing down: negative z).
        color: RGB intensity of the sun (values above 1 are brighter).
        ambient: RGB intensity of the ambient light.
        schedule: how the intensity changes over an episode (``None``: constant).
    """

    direction: tuple[float, float, float] = (0.45, 0.25, -0.86)
    color: tuple[float, float, float] = (3.0, 3.0, 2.9)
    ambient: tuple[float, float, float] = (0.3, 0.3, 0.32)
    schedule: LightSchedule | None = None

    def validate(self, where: str) -> None:
        if _numbers(f"{where}.direction", self.direction, 3)[2] >= 0:
            raise InvalidValueError(f"{where}.direction={list(self.direction)} is not allowed: sunlight travels "
                                    "down, so its z must be < 0")
        if min(_numbers(f"{where}.color", self.color, 3)) < 0 or min(_numbers(f"{where}.ambient", self.ambient, 3)) < 0:
            raise InvalidValueError(f"{where}: light intensities must be >= 0")


@dataclass(frozen=True)
class Person:
    """The person the cameras follow.

    Attributes:
        shirt_color, trousers_color: RGB in [0, 1].
        height_m: standing height.
    """

    shirt_color: Color = (0.8, 0.15, 0.1)
    trousers_color: Color = (0.15, 0.15, 0.35)
    height_m: float = 1.75

    def validate(self, where: str) -> None:
        _color(f"{where}.shirt_color", self.shirt_color), _color(f"{where}.trousers_color", self.trousers_color)
        if not 0.5 <= _number(f"{where}.height_m", self.height_m) <= 2.5:
            raise InvalidValueError(f"{where}.height_m={self.height_m!r} is not allowed: expected a number in "
                                    "[0.5, 2.5]")


@dataclass(frozen=True)
class MapSpec:
    """A fixed map: where everything is and how it looks.

    Attributes:
        name: the scenario name it registers under.
        bounds_m: walkable area ``(x_min, x_max, y_min, y_max)``; walls stand outside it.
        route: the closed loop the person walks (at least two points, inside ``bounds_m``);
            each episode starts at a random point along it.
        cameras: a :class:`CameraRing` (any number of cameras) or one :class:`CameraMount` per
            camera (the env's ``num_cameras`` must then equal their count).
        boxes: box obstacles.
        cylinders: cylinder obstacles.
        wall_height_m: height of the walls around the bounds (0: open ground under the sky).
        ground_kind: a registered ground kind (``grass``, ``street``, ``room``...).
        ground_color: RGB of the ground.
        ground_texture: texture pattern of the ground.
        wall_color: RGB of the walls, and of the sky of an open map.
        wall_texture: texture pattern of the walls.
        light: sun, sky and their change over time.
        person: the person's look.
        texture_seed: seed of the texture images (``None``: from ``name``, so that two maps
            with the same ground kind still look different).
        description: one line for docs and error messages.
        route_clearance_m: the clearance the route keeps from obstacle footprints (checked by
            :func:`check_scenario`; the random waypoints of ``random_room`` keep 0.5 m).
    """

    name: str
    bounds_m: tuple[float, float, float, float]
    route: tuple[tuple[float, float], ...]
    cameras: CameraRing | tuple[CameraMount, ...] = field(default_factory=CameraRing)
    boxes: tuple[Box, ...] = ()
    cylinders: tuple[Cylinder, ...] = ()
    wall_height_m: float = 0.0
    ground_kind: str = "grass"
    ground_color: Color = (0.3, 0.5, 0.25)
    ground_texture: str = "noise"
    wall_color: Color = (0.55, 0.7, 0.9)
    wall_texture: str = "plain"
    light: Light = field(default_factory=Light)
    person: Person = field(default_factory=Person)
    texture_seed: int | None = None
    description: str = ""
    route_clearance_m: float = 0.5

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raises ``ValueError`` naming the first field that is not allowed."""
        if not isinstance(self.name, str) or not self.name:
            raise InvalidValueError(f"name={self.name!r} is not allowed: expected a non-empty string")
        x0, x1, y0, y1 = _numbers("bounds_m", self.bounds_m, 4)
        if not (x0 < x1 and y0 < y1):
            raise InvalidValueError(f"bounds_m={list(self.bounds_m)} is not allowed: expected (x_min, x_max, "
                                    "y_min, y_max) with x_min < x_max and y_min < y_max")
        if isinstance(self.route, (str, bytes)) or len(self.route) < 2:
            raise InvalidValueError(f"route={self.route!r} is not allowed: expected at least two (x, y) points")
        for k, point in enumerate(self.route):
            x, y = _numbers(f"route[{k}]", point, 2)
            if not (x0 <= x <= x1 and y0 <= y <= y1):
                raise InvalidValueError(f"route[{k}]={list(point)} is outside bounds_m={list(self.bounds_m)}")
        if isinstance(self.cameras, CameraRing):
            self.cameras.validate("cameras")
        elif isinstance(self.cameras, (tuple, list)) and len(self.cameras) >= 2 \
                and all(isinstance(c, CameraMount) for c in self.cameras):
            for i, mount in enumerate(self.cameras):
                mount.validate(f"cameras[{i}]")
        else:
            raise InvalidValueError(f"cameras={self.cameras!r} is not allowed: expected a CameraRing or two or "
                                    "more CameraMounts")
        for i, box in enumerate(self.boxes):
            if not isinstance(box, Box):
                raise InvalidTypeError(f"boxes[{i}]={box!r} is not a Box")
            box.validate(f"boxes[{i}]")
        for i, cylinder in enumerate(self.cylinders):
            if not isinstance(cylinder, Cylinder):
                raise InvalidTypeError(f"cylinders[{i}]={cylinder!r} is not a Cylinder")
            cylinder.validate(f"cylinders[{i}]")
        _number("wall_height_m", self.wall_height_m, minimum=0.0)
        ground_kind(self.ground_kind)
        _color("ground_color", self.ground_color), _pattern("ground_texture", self.ground_texture)
        _color("wall_color", self.wall_color), _pattern("wall_texture", self.wall_texture)
        self.light.validate("light"), self.person.validate("person"), _seed("texture_seed", self.texture_seed)
        _number("route_clearance_m", self.route_clearance_m, minimum=0.0)

    # ------------------------------------------------------------------ as a scenario

    @property
    def camera_counts(self) -> tuple[int, ...] | None:
        """The camera counts this map supports (``None``: any, for a :class:`CameraRing`)."""
        return None if isinstance(self.cameras, CameraRing) else (len(self.cameras),)

    def layout(self, num_envs: int, num_cameras: int, device: torch.device | str = "cpu") -> Layout:
        """The map as a batched :class:`~pamc_torchrl.world.Layout` (the same in every world)."""
        counts = self.camera_counts
        if counts is not None and num_cameras not in counts:
            raise InvalidValueError(f"num_cameras={num_cameras} is not allowed on map {self.name!r}: it has "
                                    f"{counts[0]} camera mounts (use num_cameras={counts[0]}, or a CameraRing)")
        device = torch.device(device)
        B = num_envs

        def rows(values, dtype=torch.float32):
            t = torch.as_tensor(values, dtype=dtype, device=device)
            return t.expand(B, *t.shape).clone()

        def seeds(items):
            return rows([-1 if o.texture_seed is None else o.texture_seed for o in items], torch.long)

        tex = TEXTURE_PATTERNS.index
        boxes, cyls = self.boxes, self.cylinders
        if isinstance(self.cameras, CameraRing):
            cameras = self.cameras.positions(self.bounds_m, num_cameras)
            aim = torch.zeros(num_cameras, 2)
            given = [False] * num_cameras
        else:
            cameras = torch.tensor([(c.x_m, c.y_m, c.height_m) for c in self.cameras], dtype=torch.float32)
            aim = torch.tensor([(0.0, 0.0) if c.pitch_deg is None else (c.pitch_deg, c.yaw_deg)
                                for c in self.cameras], dtype=torch.float32)
            given = [c.pitch_deg is not None for c in self.cameras]
        direction = self.light.direction
        seed = zlib.crc32(self.name.encode()) if self.texture_seed is None else self.texture_seed
        return Layout(
            bounds_xy_m=rows(self.bounds_m),
            wall_height_m=rows(self.wall_height_m),
            camera_position_m=rows(cameras.tolist()),
            camera_aim_deg=rows(aim.tolist()),
            camera_aim_given=rows(given, torch.bool),
            box_center_m=rows([(b.x_m, b.y_m, b.z_bottom_m + b.half_size_m[2]) for b in boxes]).reshape(B, -1, 3),
            box_half_size_m=rows([b.half_size_m for b in boxes]).reshape(B, -1, 3),
            box_yaw_rad=rows([b.yaw_rad for b in boxes]),
            box_kind=rows([KIND[b.kind] for b in boxes], torch.long),
            box_valid=rows([True] * len(boxes), torch.bool),
            cyl_center_m=rows([(c.x_m, c.y_m) for c in cyls]).reshape(B, -1, 2),
            cyl_radius_m=rows([c.radius_m for c in cyls]),
            cyl_z_range_m=rows([(c.z_bottom_m, c.z_top_m) for c in cyls]).reshape(B, -1, 2),
            cyl_kind=rows([KIND[c.kind] for c in cyls], torch.long),
            cyl_valid=rows([True] * len(cyls), torch.bool),
            route_xy_m=rows(self.route),
            ground_kind=rows(GROUND_KINDS.index(self.ground_kind), torch.long),
            ground_color=rows(self.ground_color),
            ground_texture=rows(tex(self.ground_texture), torch.long),
            wall_color=rows(self.wall_color),
            wall_texture=rows(tex(self.wall_texture), torch.long),
            box_color=rows([b.color for b in boxes]).reshape(B, -1, 3),
            box_texture=rows([tex(b.texture) for b in boxes], torch.long),
            cyl_color=rows([c.color for c in cyls]).reshape(B, -1, 3),
            cyl_texture=rows([tex(c.texture) for c in cyls], torch.long),
            texture_seed=rows(seed, torch.long),
            box_texture_seed=seeds(boxes),
            cyl_texture_seed=seeds(cyls),
            light_direction=rows(direction) / math.dist(direction, (0, 0, 0)),
            light_color=rows(self.light.color),
            ambient_light=rows(self.light.ambient),
            target_color=rows((self.person.shirt_color, self.person.trousers_color)),
            target_height_m=rows(self.person.height_m),
            batch_size=[B],
            device=device,
        )

    def _sample(self, num_envs: int, num_cameras: int, gen: torch.Generator, device: torch.device) -> Layout:
        del gen  # a fixed map does not change between episodes
        return self.layout(num_envs, num_cameras, device)

    def scenario(self) -> Scenario:
        """The :class:`~pamc_torchrl.world.Scenario` of this map (not registered)."""
        return Scenario(self.name, False, self._sample, self.description, light_schedule=self.light.schedule,
                        route_clearance_m=self.route_clearance_m, num_cameras=self.camera_counts)

    def register(self, *, replace: bool = False) -> Scenario:
        """Registers the map as a scenario under :attr:`name` (``replace``: see ``register_scenario``)."""
        return register_scenario(self.scenario(), replace=replace)

    # ------------------------------------------------------------------ as data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str = "map") -> MapSpec:
        """A map from plain data (what a YAML/JSON map file holds), validated field by field.

        New obstacle kinds the map uses may be declared under ``kinds:`` (fields of
        :class:`~pamc_torchrl.world.looks.ObstacleKind`); cameras are ``{ring: {...}}`` or a list
        of mounts; the light's ``schedule`` is ``{dip, period_s}``.

        Raises:
            ValueError: one line naming ``source`` and the field (``hall.yaml: boxes[2].kind=...``).
        """
        try:
            return _map_from_dict(data)
        except (InvalidValueError, InvalidTypeError) as error:
            raise type(error)(f"{source}: {error}") from None

    def to_dict(self) -> dict[str, Any]:
        """Plain data that :meth:`from_dict` reads back (for writing a map file)."""
        from dataclasses import asdict

        def plain(value: Any) -> Any:  # JSON / YAML-safe: tuples become lists
            if isinstance(value, dict):
                return {k: plain(v) for k, v in value.items()}
            if isinstance(value, (list, tuple)):
                return [plain(v) for v in value]
            return value

        data = asdict(self)
        data["cameras"] = ({"ring": asdict(self.cameras)} if isinstance(self.cameras, CameraRing)
                           else [asdict(c) for c in self.cameras])
        used = sorted({o.kind for o in (*self.boxes, *self.cylinders)} - set(_BUILT_IN_KINDS))
        if used:  # the kinds the map needs beyond the built-in ones travel with it
            data = {"kinds": [asdict(obstacle_kind(name)) for name in used], **data}
        return plain(data)


def _build(cls: type, data: Any, where: str, nested: Mapping[str, Any] | None = None) -> Any:
    """``cls(**data)`` with errors for unknown and missing fields (``nested``: field -> builder)."""
    if not isinstance(data, Mapping):
        raise InvalidTypeError(f"{where}={data!r} is not allowed: expected a mapping of {cls.__name__} fields")
    names = [f.name for f in fields(cls)]
    unknown = [k for k in data if k not in names]
    if unknown:
        raise InvalidValueError(f"{where}.{unknown[0]} is not a field of {cls.__name__}; fields: {', '.join(names)}")
    required = [f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING]
    missing = [name for name in required if name not in data]
    if missing:
        raise InvalidValueError(f"{where} lacks {missing[0]} (required fields of {cls.__name__}: {', '.join(required)})")
    kwargs = {}
    for key, value in data.items():
        if nested and key in nested:
            value = nested[key](value, f"{where}.{key}" if where else key)
        elif isinstance(value, list):
            value = tuple(tuple(v) if isinstance(v, list) else v for v in value)
        kwargs[key] = value
    return cls(**kwargs)


def _list_of(cls: type):
    def build(value: Any, where: str) -> tuple:
        if not isinstance(value, (list, tuple)):
            raise InvalidTypeError(f"{where}={value!r} is not allowed: expected a list")
        return tuple(_build(cls, item, f"{where}[{i}]") for i, item in enumerate(value))
    return build


def _cameras(value: Any, where: str) -> CameraRing | tuple[CameraMount, ...]:
    if isinstance(value, Mapping):
        if set(value) != {"ring"}:
            raise InvalidValueError(f"{where} is not allowed: expected {{ring: {{height_m, inset_m, phase}}}} or a "
                                    "list of mounts {x_m, y_m, height_m[, pitch_deg, yaw_deg]}")
        return _build(CameraRing, value["ring"], f"{where}.ring")
    return _list_of(CameraMount)(value, where)


def _light(value: Any, where: str) -> Light:
    return _build(Light, value, where, {"schedule": lambda v, w: None if v is None else _build(LightSchedule, v, w)})


def _map_from_dict(data: Mapping[str, Any]) -> MapSpec:
    if not isinstance(data, Mapping):
        raise InvalidTypeError(f"a map is a mapping of MapSpec fields, got {type(data).__name__}")
    data = dict(data)
    for i, kind in enumerate(data.pop("kinds", None) or []):
        spec = _build(ObstacleKind, kind, f"kinds[{i}]")
        if spec.name in KIND and obstacle_kind(spec.name) != spec:
            raise InvalidValueError(f"kinds[{i}]: obstacle kind {spec.name!r} is already registered with another "
                                    f"look ({obstacle_kind(spec.name)}); rename it")
        if spec.name not in KIND:
            register_obstacle_kind(spec)
    return _build(MapSpec, data, "", {
        "cameras": _cameras, "boxes": _list_of(Box), "cylinders": _list_of(Cylinder), "light": _light,
        "person": lambda v, w: _build(Person, v, w),
        "route": lambda v, w: tuple(tuple(p) if isinstance(p, (list, tuple)) else p for p in v)
        if isinstance(v, (list, tuple)) else v,
    })


def load_map(path: str | os.PathLike) -> MapSpec:
    """Reads a map file (``.yaml`` / ``.yml`` / ``.json``): see :meth:`MapSpec.from_dict` for its fields.

    Raises:
        ValueError: the file is missing or unreadable, or a field is not allowed (the message
            names the file and the field).
    """
    path = Path(path)
    if not path.is_file():
        raise InvalidValueError(f"map file {str(path)!r} does not exist")
    try:
        text = path.read_text()
        if path.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            import yaml

            data = yaml.safe_load(text)
    except Exception as error:  # noqa: BLE001  (yaml and json raise many kinds)
        raise InvalidValueError(f"map file {str(path)!r} is not valid {path.suffix[1:].upper()}: "
                                f"{str(error).splitlines()[0]}") from None
    return MapSpec.from_dict(data, source=str(path))


def register_map_file(path: str | os.PathLike) -> Scenario:
    """Loads a map file and registers it under the path as given (and under its own ``name``).

    A second call with the same path returns the registered scenario. ``scenario=my_map.yaml``
    in any recipe goes through here, in every process the recipe starts.

    Raises:
        ValueError: see :func:`load_map`; also when the map's ``name`` is a scenario that was not
            loaded from a file (a map file cannot replace ``garden``).
    """
    key = str(path)
    if key in SCENARIOS:
        return SCENARIOS[key]
    spec = load_map(path)
    existing = SCENARIOS.get(spec.name)
    if existing is not None and spec.name not in _FILE_SCENARIOS:
        raise InvalidValueError(f"map file {key!r} is named {spec.name!r}, which is already a registered scenario; "
                                "give the map another name")
    scenario = spec.register(replace=True)
    SCENARIOS[key] = scenario
    _FILE_SCENARIOS.add(spec.name)
    return scenario


_FILE_SCENARIOS: set[str] = set()
_BUILT_IN_KINDS = tuple(OBSTACLE_KINDS)
"""The kinds registered by pamc_torchrl itself (a map file need not declare them)."""


# --------------------------------------------------------------------------- checks


def _segment_points(a: torch.Tensor, b: torch.Tensor, step_m: float = 0.02) -> torch.Tensor:
    n = max(2, int(math.ceil(float((b - a).norm()) / step_m)) + 1)
    t = torch.linspace(0.0, 1.0, n)[:, None]
    return (a[None] + t * (b - a)[None])[None]


def _route_clearance(layout: Layout, points: torch.Tensor) -> float:
    """The smallest distance (to 1 cm, from below) from route points of world 0 to an obstacle footprint."""
    one = layout[:1]
    lo, hi = 0.0, 5.0
    if not footprint_clear(one, points, 0.0).all():
        return 0.0
    while hi - lo > 0.01:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if footprint_clear(one, points, mid).all() else (lo, mid)
    return lo


def _inside_obstacle(layout: Layout, point: torch.Tensor) -> str | None:
    """The first obstacle of world 0 whose volume holds ``point`` (``(3,)``), as ``"box 3 (stone)"``."""
    x, y, z = (float(v) for v in point)
    for j in torch.nonzero(layout.box_valid[0]).flatten().tolist():
        cx, cy, cz = layout.box_center_m[0, j].tolist()
        hx, hy, hz = layout.box_half_size_m[0, j].tolist()
        yaw = float(layout.box_yaw_rad[0, j])
        rx, ry = x - cx, y - cy
        u, v = math.cos(yaw) * rx + math.sin(yaw) * ry, math.cos(yaw) * ry - math.sin(yaw) * rx
        if abs(u) <= hx and abs(v) <= hy and abs(z - cz) <= hz:
            return f"box {j} ({OBSTACLE_KINDS[int(layout.box_kind[0, j])]})"
    for j in torch.nonzero(layout.cyl_valid[0]).flatten().tolist():
        cx, cy = layout.cyl_center_m[0, j].tolist()
        z0, z1 = layout.cyl_z_range_m[0, j].tolist()
        if math.hypot(x - cx, y - cy) <= float(layout.cyl_radius_m[0, j]) and z0 <= z <= z1:
            return f"cylinder {j} ({OBSTACLE_KINDS[int(layout.cyl_kind[0, j])]})"
    return None


MAP_FILE_SUFFIXES: tuple[str, ...] = (".yaml", ".yml", ".json")
"""A ``scenario=`` ending in one of these is a map file (:func:`load_map`)."""


def get_scenario(name: str) -> Scenario:
    """Looks a scenario up by name, or loads a map file (``.yaml``, ``.yml``, ``.json``), with a clear
    error listing the valid names.

    A map file is read with :func:`load_map` and registered under the
    file's path (and its own ``name``), so every process that gets the path gets the same map.
    """
    if isinstance(name, str) and name not in SCENARIOS and name.lower().endswith(MAP_FILE_SUFFIXES):
        return register_map_file(name)
    try:
        return SCENARIOS[name]
    except (KeyError, TypeError):  # TypeError: an unhashable name
        raise InvalidValueError(
            f"scenario={name!r} is not a known scenario; valid scenarios: {sorted(SCENARIOS)}"
        ) from None


def resolve_scenario(scenario: str | Scenario) -> Scenario:
    """A :class:`Scenario` from a registered name or a :class:`Scenario` itself.

    Raises:
        TypeError: ``scenario`` is neither (``None``, a number...).
        ValueError: the name is not registered; the message lists the valid names.
    """
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, str):
        return get_scenario(scenario)
    raise InvalidTypeError(f"scenario={scenario!r} is not allowed: expected a registered scenario name "
                    f"({', '.join(sorted(SCENARIOS))}) or a Scenario")


def check_scenario(scenario: Scenario | str, *, num_cameras: int | None = None, seeds: Sequence[int] = (0, 1, 2)
                   ) -> list[str]:
    """What is wrong with a map: an empty list when nothing is.

    Checks that the route keeps the scenario's ``route_clearance_m`` from every obstacle footprint
    (obstacles starting above 2 m, such as canopies, do not count) and that no camera mount is
    inside an obstacle. Randomised scenarios are checked on the layouts of ``seeds``.

    Args:
        scenario: a scenario or its name.
        num_cameras: cameras to place (default: the map's own count, else 4).
        seeds: generator seeds of the layouts checked.
    """
    scenario = resolve_scenario(scenario)
    n = num_cameras or (scenario.num_cameras[0] if scenario.num_cameras else 4)
    problems: list[str] = []
    for seed in seeds if scenario.training else seeds[:1]:
        layout = scenario.sample(1, n, torch.Generator().manual_seed(int(seed)), torch.device("cpu"))
        where = f"{scenario.name}" + (f" (seed {seed})" if scenario.training else "")
        route = layout.route_xy_m[0]
        for k in range(route.shape[0]):
            points = _segment_points(route[k], route[(k + 1) % route.shape[0]])
            if not footprint_clear(layout[:1], points, scenario.route_clearance_m).all():
                clearance = _route_clearance(layout, points)
                problems.append(f"{where}: route segment {k} {route[k].tolist()} -> "
                                f"{route[(k + 1) % route.shape[0]].tolist()} passes {clearance:.2f} m from an "
                                f"obstacle (route_clearance_m={scenario.route_clearance_m})")
        for i, mount in enumerate(layout.camera_position_m[0]):
            inside = _inside_obstacle(layout, mount)
            if inside is not None:
                problems.append(f"{where}: camera {i} at {[round(v, 2) for v in mount.tolist()]} is inside {inside}")
    return problems


# --------------------------------------------------------------------------- user modules


def import_scenario_modules(modules: Sequence[str]) -> list[str]:
    """Imports the modules that register a user's maps and kinds (``scenario_modules=[...]`` of the recipes).

    Each entry is a module name (``my_pkg.maps``, importable from the working directory or the
    environment) or a path to a ``.py`` file. Importing twice is harmless: modules are cached.

    Returns:
        The entries imported.

    Raises:
        ValueError: an entry cannot be imported (the message names it and the cause).
    """
    if isinstance(modules, str):
        modules = [modules]
    cwd = os.getcwd()
    if cwd not in sys.path:
        sys.path.append(cwd)  # a user's package beside the command line's working directory
    for entry in modules:
        if not isinstance(entry, str) or not entry:
            raise InvalidValueError(f"scenario_modules entry {entry!r} is not allowed: expected a module name or a "
                                    ".py path")
        try:
            if entry.endswith(".py"):
                path = Path(entry).resolve()
                name = f"_pamc_scenarios_{zlib.crc32(str(path).encode()):08x}"
                if name not in sys.modules:
                    spec = importlib.util.spec_from_file_location(name, path)
                    if spec is None or not path.is_file():
                        raise FileNotFoundError(f"no file {entry}")
                    module = importlib.util.module_from_spec(spec)
                    sys.modules[name] = module
                    try:
                        spec.loader.exec_module(module)
                    except BaseException:
                        del sys.modules[name]
                        raise
            else:
                importlib.import_module(entry)
        except Exception as error:  # noqa: BLE001  (whatever the user's module raises)
            raise InvalidValueError(f"scenario_modules: cannot import {entry!r} ({type(error).__name__}: "
                                    f"{str(error).splitlines()[0] if str(error) else ''})") from error
    return list(modules)

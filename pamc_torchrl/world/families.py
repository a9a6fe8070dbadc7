"""Procedural map families: archetypes a deployed camera network meets, drawn from a seed.

Each family is a :class:`FamilySpec` of ranges (area, walls, camera heights, groups of boxes and
cylinders of given kinds, sizes and palettes, light) and one sampler turns it into a
:class:`~pamc_torchrl.world.Layout` per world, fresh every episode like ``random_room``. The
families are registered as training scenarios:

==================  ==========================================================================
``hall``            indoor hall / warehouse: walls 5-10 m, long and tall shelves, columns
``square``          open square or park: no walls, stalls, statues and person-sized mannequins
                    in person colours, bollards, lamps, far buildings at the edge
``street``          street grid: building blocks 4-20 m tall, parked cars, lamps, signs
``courtyard``       a courtyard between facades 6-14 m: trees, benches, planters, mannequins
``corridor``        an indoor corridor or concourse 5-10 m wide and 3-5 m high: pillars,
                    partitions, benches, signs; cameras at 2-4.5 m
``market``          an open-air market: rows of bright stalls, a crowd of 4-12 person-coloured
                    figures, bollards, signs, buildings at the edge
``room``            a small room, shop or lobby 8-18 m by 7-14 m, walls 3-5 m, cameras at 2-4.5 m:
                    desks, shelves, counters, columns, mannequins; the person passes close to
                    the cameras, so it often fills a large part of the image
``families``        each world one of ``hall``, ``square``, ``street`` (uniformly): the training mix
``families_room``   each world one of ``hall``, ``square``, ``street``, ``room`` (uniformly): the
                    training mix with close-range cameras (:data:`CLOSE_RANGE_TRAINING_FAMILIES`)
==================  ==========================================================================

``courtyard``, ``corridor`` and ``market`` are drawn by no training mix: they are the archetypes
the validation set holds out (:data:`HELD_OUT_FAMILIES`). ``room`` is drawn only by
``families_room``; the shipped controllers were trained on ``families``, and so was one of the
shipped switcher's crop members (the other on ``families_room``).
Every family has 3-6 camera mounts at 2-10 m and accepts any camera count ``N >= 2``.

Examples:
    >>> import torch
    >>> from pamc_torchrl.world import get_scenario
    >>> layout = get_scenario("hall").sample(2, 4, torch.Generator().manual_seed(0), torch.device("cpu"))
    >>> layout.batch_size, layout.camera_position_m.shape
    (torch.Size([2]), torch.Size([2, 4, 3]))
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import partial
from dataclasses import dataclass

import torch

from pamc_torchrl.validation import InvalidValueError
from pamc_torchrl.world.looks import GROUND_KINDS, KIND, TEXTURE_PATTERNS
from pamc_torchrl.world.scenarios import (
    _FAR_BELOW_M,
    Layout,
    Scenario,
    _log_rand,
    _rand,
    footprint_clear,
    perimeter_points,
    register_scenario,
)

__all__ = ["BoxGroup", "CylinderGroup", "FamilySpec", "FAMILIES", "TRAINING_FAMILIES", "HELD_OUT_FAMILIES",
           "CLOSE_RANGE_TRAINING_FAMILIES", "sample_family", "sample_mixture"]

Range = tuple[float, float]
_BACKDROP_GAP_M = 1.0
"""Gap between the bounds (where cameras stand) and a backdrop box."""

PALETTES: dict[str, Range] = {"wide": (0.05, 0.95), "person": (0.0, 1.0), "muted": (0.25, 0.65),
                              "dark": (0.05, 0.35), "bright": (0.55, 0.95)}
"""Uniform RGB ranges; ``person`` is the target's own clothing distribution (distractors)."""

@dataclass(frozen=True)
class BoxGroup:
    """A group of boxes of one kind.

    Attributes:
        kind: obstacle kind name.
        count: ``(low, high)`` inclusive number of boxes per world.
        half_xy_m: half extents along the box's two horizontal axes (log-uniform each).
        half_z_m: half height (log-uniform); the box stands on the ground unless ``lift_m``.
        palette: key of :data:`PALETTES`.
        axis_aligned: yaw in {0, 90} deg (shelves, buildings, cars along streets) rather than any.
        lift_m: height of the box's bottom above the ground.
        at_edge: a backdrop just beyond the bounds, behind the camera mounts (the buildings
            around a square).
        rows: repetitive structure: the boxes of a world are one size and one colour, stand on a
            regular grid of rows across the area and share one orientation (racks, parked cars,
            containers, desks), so a camera may look along a row of identical objects.
    """

    kind: str
    count: tuple[int, int]
    half_xy_m: tuple[Range, Range]
    half_z_m: Range
    palette: str = "wide"
    axis_aligned: bool = False
    lift_m: float = 0.0
    at_edge: bool = False
    rows: bool = False


@dataclass(frozen=True)
class CylinderGroup:
    """A group of vertical cylinders of one kind (``bottom_m`` to ``top_m``).

    ``rows``: the cylinders of a world are one size and one colour on a regular grid (a row of
    columns or pillars), as for :class:`BoxGroup`.
    """

    kind: str
    count: tuple[int, int]
    radius_m: Range
    top_m: Range
    palette: str = "wide"
    bottom_m: Range = (0.0, 0.0)
    rows: bool = False


@dataclass(frozen=True)
class FamilySpec:
    """The ranges of one map family (see the module docstring).

    Attributes:
        name: scenario name.
        description: one line for docs.
        size_m: ranges of the walkable area's length and width (log-uniform).
        wall_probability: share of worlds with enclosing walls.
        wall_height_m: their height.
        camera_height_m: camera mounts (below the walls where there are walls).
        boxes, cylinders: the obstacle groups.
        ground: ground kind name.
        light: ``(low, high)`` sun intensity; ambient is drawn in ``ambient``.
        clearance_m: obstacles keep this far inside the bounds (cameras stand on the bounds).
        ceiling_probability: share of worlds with a ceiling or canopy (a ``ceiling`` slab above
            the walkable area; the person walks under it, the cameras hang below it).
        ceiling_height_m: height of its underside.
        ceiling_cover: share of the area's width it spans (``(1, 1)``: a full ceiling; less: a
            canopy strip along the long side, as over a platform).
        interior_mount_probability: share of cameras mounted inside the area (on a pole, a pillar
            or a column, clear of obstacles) rather than on the bounds; such a camera may look
            along a row in both directions.
        person_height_m: range of the person's height.
        low_contrast_probability: share of worlds whose person wears the colours of the floor or
            the walls (within ``0.08`` per channel).
        sun_elevation_deg: range of the sun's elevation above the horizon (azimuth uniform);
            ``None``: the direction of the built-in families (about 45-72 deg).
    """

    name: str
    description: str
    size_m: tuple[Range, Range]
    wall_probability: float
    wall_height_m: Range
    camera_height_m: Range
    boxes: tuple[BoxGroup, ...] = ()
    cylinders: tuple[CylinderGroup, ...] = ()
    ground: str = "room"
    light: Range = (0.6, 3.0)
    ambient: Range = (0.1, 0.6)
    clearance_m: float = 1.5
    ceiling_probability: float = 0.0
    ceiling_height_m: Range = (2.4, 3.2)
    ceiling_cover: Range = (1.0, 1.0)
    interior_mount_probability: float = 0.0
    person_height_m: Range = (1.55, 1.95)
    low_contrast_probability: float = 0.0
    sun_elevation_deg: Range | None = None

    def __post_init__(self) -> None:
        for name in ("wall_probability", "ceiling_probability", "interior_mount_probability",
                     "low_contrast_probability"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise InvalidValueError(f"family {self.name!r}: {name}={getattr(self, name)!r} must be in [0, 1]")
        for name in ("size_m", "wall_height_m", "camera_height_m", "light", "ambient", "ceiling_height_m",
                     "ceiling_cover", "person_height_m", "sun_elevation_deg"):
            value = getattr(self, name)
            ranges = value if name == "size_m" else (() if value is None else (value,))
            for low, high in ranges:
                if not low <= high:
                    raise InvalidValueError(f"family {self.name!r}: {name}={value!r}: each range must be (low, high) "
                                            "with low <= high")
        if self.ceiling_probability > 0 and self.ceiling_height_m[0] < 2.2:
            raise InvalidValueError(f"family {self.name!r}: ceiling_height_m={self.ceiling_height_m!r}: the person "
                                    "walks under the ceiling, so it must be >= 2.2 m")
        if not 0.0 < self.ceiling_cover[0] <= self.ceiling_cover[1] <= 1.0:
            raise InvalidValueError(f"family {self.name!r}: ceiling_cover={self.ceiling_cover!r} must be (low, high) "
                                    "with 0 < low <= high <= 1")
        for group in (*self.boxes, *self.cylinders):
            if group.kind not in KIND:
                raise InvalidValueError(f"family {self.name!r}: kind={group.kind!r} is not a registered obstacle kind")
            if group.palette not in PALETTES:
                raise InvalidValueError(f"family {self.name!r}: palette={group.palette!r}; valid: {list(PALETTES)}")
            if not 0 <= group.count[0] <= group.count[1]:
                raise InvalidValueError(f"family {self.name!r}: count={group.count} must be 0 <= low <= high")
        if self.ground not in GROUND_KINDS:
            raise InvalidValueError(f"family {self.name!r}: ground={self.ground!r} is not a registered ground kind")

    @property
    def max_boxes(self) -> int:
        return sum(g.count[1] for g in self.boxes) + (self.ceiling_probability > 0)

    @property
    def max_cylinders(self) -> int:
        return sum(g.count[1] for g in self.cylinders)


def _counted(gen: torch.Generator, count: tuple[int, int], slots: int, batch: int, device) -> torch.Tensor:
    """``(B, slots)`` bool: the first ``n ~ U{count}`` slots of each world are used."""
    n = torch.randint(count[0], count[1] + 1, (batch, 1), generator=gen, device=device)
    return torch.arange(slots, device=device)[None] < n


def _positions(gen: torch.Generator, bounds: torch.Tensor, shape: tuple[int, int], inset_m: float,
               at_edge: bool, device) -> torch.Tensor:
    """``(B, M, 2)`` uniform points inside the bounds (``at_edge``: on them)."""
    if at_edge:
        frac = torch.rand(shape, generator=gen, device=device)
        return perimeter_points(bounds, frac, inset_m=inset_m)
    u = torch.rand((*shape, 2), generator=gen, device=device)
    lo, hi = bounds[:, None, [0, 2]] + inset_m, bounds[:, None, [1, 3]] - inset_m
    return lo + u * (hi - lo)


def sample_family(spec: FamilySpec, num_envs: int, num_cameras: int, gen: torch.Generator,
                  device: torch.device, *, slots: tuple[int, int] | None = None) -> Layout:
    """``num_envs`` worlds of one family.

    Args:
        spec: the family.
        num_envs, num_cameras: batch and cameras per world.
        gen: random generator.
        device: torch device.
        slots: ``(boxes, cylinders)`` slot counts (``None``: the family's maxima); a mixture pads
            every family to the same.
    """
    B, N = num_envs, num_cameras
    mb, mc = slots or (spec.max_boxes, spec.max_cylinders)
    size_x = _log_rand(gen, (B,), *spec.size_m[0], device)
    size_y = _log_rand(gen, (B,), *spec.size_m[1], device)
    bounds = torch.stack([-size_x / 2, size_x / 2, -size_y / 2, size_y / 2], dim=-1)
    walled = torch.rand((B,), generator=gen, device=device) < spec.wall_probability
    wall_height = torch.where(walled, _rand(gen, (B,), *spec.wall_height_m, device), torch.zeros(B, device=device))

    frac = (torch.arange(N, device=device)[None] + _rand(gen, (B, N), 0.15, 0.85, device)) / N
    cam_xy = perimeter_points(bounds, frac + _rand(gen, (B, 1), 0.0, 1.0, device), inset_m=0.3)
    low, high = spec.camera_height_m
    cam_top = torch.where(walled, wall_height - 0.5, torch.full_like(wall_height, high)).clamp(max=high)
    ceiling = None
    if spec.ceiling_probability > 0:  # drawn only by families with ceilings: the others' streams stay as they were
        has_ceiling = torch.rand((B,), generator=gen, device=device) < spec.ceiling_probability
        ceiling_h = _rand(gen, (B,), *spec.ceiling_height_m, device)
        cover = _rand(gen, (B,), *spec.ceiling_cover, device)
        offset = _rand(gen, (B,), -1.0, 1.0, device)
        ceiling = (has_ceiling, ceiling_h, cover, offset)
        wall_height = torch.where(walled & has_ceiling, ceiling_h + _WALL_ABOVE_CEILING_M, wall_height)
        cam_top = torch.where(has_ceiling, (ceiling_h - _BELOW_CEILING_M).clamp(max=high), cam_top)
    cam_z = low + _rand(gen, (B, N, 1), 0.0, 1.0, device) * (cam_top[:, None, None] - low).clamp_min(0.0)
    if ceiling is not None:  # below the ceiling, even where the mounts' range starts above it
        cam_z = torch.where(has_ceiling[:, None, None], torch.minimum(cam_z, cam_top[:, None, None]), cam_z)
    cameras = torch.cat([cam_xy, cam_z], dim=-1)

    def colours(palette: str, shape) -> torch.Tensor:
        return _rand(gen, (*shape, 3), *PALETTES[palette], device)

    box = {k: [] for k in ("center", "half", "yaw", "kind", "valid", "color")}
    for g in spec.boxes:
        m = g.count[1]
        valid = _counted(gen, g.count, m, B, device)
        each = (B, 1) if g.rows else (B, m)  # rows: one size, one colour, one orientation per world
        half = torch.stack([_log_rand(gen, each, *g.half_xy_m[0], device),
                            _log_rand(gen, each, *g.half_xy_m[1], device),
                            _log_rand(gen, each, *g.half_z_m, device)], dim=-1).expand(B, m, 3)
        yaw = (torch.randint(0, 2, each, generator=gen, device=device) * (math.pi / 2) if g.axis_aligned or g.rows
               else _rand(gen, each, 0.0, math.pi, device)).expand(B, m)
        if g.rows:
            c, s_ = yaw.cos().abs(), yaw.sin().abs()
            extent = torch.stack([c * half[..., 0] + s_ * half[..., 1], s_ * half[..., 0] + c * half[..., 1]], -1)
            lo = bounds[:, None, [0, 2]] + spec.clearance_m + extent
            hi = bounds[:, None, [1, 3]] - spec.clearance_m - extent
            along_x = yaw[:, :1] < 0.25 * math.pi  # the box's long side (half_xy_m[0]) runs along x
            xy = _grid_positions(lo[:, 0], hi[:, 0], valid.sum(-1), m, 2 * half[:, 0, 0] + _ROW_GAP_M, along_x)
        elif g.at_edge:
            xy = _positions(gen, bounds, (B, m), 0.0, True, device)
        else:  # the whole footprint stays clearance_m inside the bounds (a long shelf too)
            c, s_ = yaw.cos().abs(), yaw.sin().abs()
            extent = torch.stack([c * half[..., 0] + s_ * half[..., 1], s_ * half[..., 0] + c * half[..., 1]], -1)
            lo = bounds[:, None, [0, 2]] + spec.clearance_m + extent
            hi = bounds[:, None, [1, 3]] - spec.clearance_m - extent
            u = torch.rand((B, m, 2), generator=gen, device=device)
            xy = torch.where(hi > lo, lo + u * (hi - lo), (lo + hi) / 2)
        if g.at_edge:  # a backdrop beyond the bounds (and the cameras on them), its long side along the edge
            centre = bounds.view(B, 1, 2, 2).mean(-1)
            on_x_edge = (xy[..., 1] - bounds[:, None, 2]).abs().minimum((xy[..., 1] - bounds[:, None, 3]).abs()) \
                < (xy[..., 0] - bounds[:, None, 0]).abs().minimum((xy[..., 0] - bounds[:, None, 1]).abs())
            yaw = torch.where(on_x_edge, 0.0, math.pi / 2)
            outward = torch.where(on_x_edge[..., None], torch.tensor([0.0, 1.0], device=device),
                                  torch.tensor([1.0, 0.0], device=device)) * (xy - centre).sign()
            xy = xy + outward * (half[..., 1:2] + _BACKDROP_GAP_M)
        box["center"].append(torch.cat([xy, half[..., 2:3] + g.lift_m], dim=-1))
        box["half"].append(half)
        box["yaw"].append(yaw)
        box["kind"].append(torch.full((B, m), KIND[g.kind], dtype=torch.long, device=device))
        box["valid"].append(valid)
        box["color"].append(colours(g.palette, each).expand(B, m, 3))
    cyl = {k: [] for k in ("center", "radius", "z", "kind", "valid", "color")}
    for g in spec.cylinders:
        m = g.count[1]
        valid = _counted(gen, g.count, m, B, device)
        each = (B, 1) if g.rows else (B, m)
        bottom = _rand(gen, each, *g.bottom_m, device).expand(B, m)
        top = torch.maximum(_rand(gen, each, *g.top_m, device), bottom[:, :1] + 0.2).expand(B, m)
        if g.rows:
            inset = bounds[:, [0, 2]] + spec.clearance_m, bounds[:, [1, 3]] - spec.clearance_m
            along_x = (bounds[:, 1] - bounds[:, 0] >= bounds[:, 3] - bounds[:, 2])[:, None]
            count = valid.sum(-1)
            spacing = (inset[1] - inset[0]).max(-1).values / count.clamp_min(1).sqrt().ceil().clamp_min(1)
            cyl["center"].append(_grid_positions(inset[0], inset[1], count, m, spacing, along_x))
        else:
            cyl["center"].append(_positions(gen, bounds, (B, m), spec.clearance_m, False, device))
        cyl["radius"].append(_log_rand(gen, each, *g.radius_m, device).expand(B, m))
        cyl["z"].append(torch.stack([bottom, top], dim=-1))
        cyl["kind"].append(torch.full((B, m), KIND[g.kind], dtype=torch.long, device=device))
        cyl["valid"].append(valid)
        cyl["color"].append(colours(g.palette, each).expand(B, m, 3))
    if ceiling is not None:  # one slab over the area (or a canopy strip along its long side), the last box slot
        has_ceiling, ceiling_h, cover, offset = ceiling
        size = torch.stack([size_x, size_y], -1)
        long_x = size_x >= size_y
        long_side, short_side = size.max(-1).values, size.min(-1).values
        across = cover * short_side / 2 + _CEILING_MARGIN_M * (cover >= 1.0)
        shift = offset * (short_side / 2 - cover * short_side / 2)
        half_long = long_side / 2 + _CEILING_MARGIN_M
        half = torch.stack([torch.where(long_x, half_long, across), torch.where(long_x, across, half_long),
                            torch.full_like(across, _CEILING_HALF_M)], -1)
        centre = torch.stack([torch.where(long_x, 0.0, shift), torch.where(long_x, shift, 0.0),
                              ceiling_h + _CEILING_HALF_M], -1)
        box["center"].append(centre[:, None])
        box["half"].append(half[:, None])
        box["yaw"].append(torch.zeros(B, 1, device=device))
        box["kind"].append(torch.full((B, 1), KIND["ceiling"], dtype=torch.long, device=device))
        box["valid"].append(has_ceiling[:, None])
        box["color"].append(colours("muted", (B, 1)))

    def stacked(parts: list[torch.Tensor], slots_: int, fill, tail: tuple[int, ...], dtype=torch.float32):
        out = torch.cat(parts, dim=1) if parts else torch.zeros((B, 0, *tail), dtype=dtype, device=device)
        pad = slots_ - out.shape[1]
        if pad < 0:
            raise ValueError(f"family {spec.name!r} needs {out.shape[1]} slots, {slots_} given")
        return torch.cat([out, torch.full((B, pad, *tail), fill, dtype=out.dtype, device=device)], dim=1)

    box_valid = stacked(box["valid"], mb, False, (), torch.bool)
    box_center = torch.where(box_valid[..., None], stacked(box["center"], mb, 0.0, (3,)), _FAR_BELOW_M)
    box_half = torch.where(box_valid[..., None], stacked(box["half"], mb, 0.0, (3,)), 0.0)
    cyl_valid = stacked(cyl["valid"], mc, False, (), torch.bool)
    cyl_center = torch.where(cyl_valid[..., None], stacked(cyl["center"], mc, 0.0, (2,)), _FAR_BELOW_M)
    cyl_radius = torch.where(cyl_valid, stacked(cyl["radius"], mc, 0.0, ()), 0.0)
    cyl_z = torch.where(cyl_valid[..., None], stacked(cyl["z"], mc, 0.0, (2,)), _FAR_BELOW_M)

    n_tex = len(TEXTURE_PATTERNS)
    sun = torch.stack([_rand(gen, (B,), -1.0, 1.0, device), _rand(gen, (B,), -1.0, 1.0, device),
                       _rand(gen, (B,), -3.0, -1.0, device)], dim=-1)
    layout = Layout(
        bounds_xy_m=bounds, wall_height_m=wall_height, camera_position_m=cameras,
        camera_aim_deg=torch.zeros(B, N, 2, device=device),
        camera_aim_given=torch.zeros(B, N, dtype=torch.bool, device=device),
        box_center_m=box_center, box_half_size_m=box_half, box_yaw_rad=stacked(box["yaw"], mb, 0.0, ()),
        box_kind=stacked(box["kind"], mb, 0, (), torch.long), box_valid=box_valid,
        cyl_center_m=cyl_center, cyl_radius_m=cyl_radius, cyl_z_range_m=cyl_z,
        cyl_kind=stacked(cyl["kind"], mc, 0, (), torch.long), cyl_valid=cyl_valid,
        route_xy_m=torch.zeros(B, 0, 2, device=device),
        ground_kind=torch.full((B,), GROUND_KINDS.index(spec.ground), dtype=torch.long, device=device),
        ground_color=_rand(gen, (B, 3), 0.15, 0.9, device),
        ground_texture=torch.randint(0, n_tex, (B,), generator=gen, device=device),
        wall_color=_rand(gen, (B, 3), 0.15, 0.9, device),
        wall_texture=torch.randint(0, n_tex, (B,), generator=gen, device=device),
        box_color=stacked(box["color"], mb, 0.5, (3,)),
        box_texture=torch.randint(0, n_tex, (B, mb), generator=gen, device=device),
        cyl_color=stacked(cyl["color"], mc, 0.5, (3,)),
        cyl_texture=torch.randint(0, n_tex, (B, mc), generator=gen, device=device),
        texture_seed=torch.randint(0, 2**31 - 1, (B,), generator=gen, device=device),
        box_texture_seed=torch.full((B, mb), -1, dtype=torch.long, device=device),
        cyl_texture_seed=torch.full((B, mc), -1, dtype=torch.long, device=device),
        light_direction=sun / sun.norm(dim=-1, keepdim=True),
        light_color=_rand(gen, (B, 1), *spec.light, device) * _rand(gen, (B, 3), 0.7, 1.0, device),
        ambient_light=_rand(gen, (B, 1), *spec.ambient, device).expand(B, 3).clone(),
        target_color=_rand(gen, (B, 2, 3), 0.0, 1.0, device),
        target_height_m=_rand(gen, (B,), *spec.person_height_m, device),
        batch_size=[B], device=device,
    )
    # The wide generators' extra draws come last, so the families without them keep their streams.
    if spec.low_contrast_probability > 0:
        layout.target_color = _low_contrast_clothes(layout, spec.low_contrast_probability, walled, gen)
    if spec.sun_elevation_deg is not None:
        elevation = torch.deg2rad(_rand(gen, (B,), *spec.sun_elevation_deg, device))
        azimuth = _rand(gen, (B,), 0.0, 2 * math.pi, device)
        layout.light_direction = torch.stack([elevation.cos() * azimuth.cos(), elevation.cos() * azimuth.sin(),
                                              -elevation.sin()], -1)
    if spec.interior_mount_probability > 0:
        layout.camera_position_m = _interior_mounts(layout, spec.interior_mount_probability, ceiling is not None, gen)
    return layout


_ROW_GAP_M = 1.6
"""Aisle between neighbouring boxes of a row, along the row."""
_CEILING_HALF_M = 0.1
"""Half thickness of a ceiling slab."""
_BELOW_CEILING_M = 0.15
"""Cameras hang at least this far below a ceiling."""
_WALL_ABOVE_CEILING_M = 0.35
"""Walls reach this far above a ceiling's underside, so a camera below the ceiling is 0.5 m below the wall top
as everywhere else."""
_CEILING_MARGIN_M = 0.5
"""A full ceiling reaches this far past the bounds (no gap above the camera mounts)."""
_LOW_CONTRAST_JITTER = 0.08
"""Low-contrast clothes are the floor's or the walls' colour within this much per channel."""
_MOUNT_CANDIDATES = 12
"""Interior mount points tried per camera (the first one clear of obstacles is taken)."""
_MOUNT_CLEARANCE_M = 0.6
"""An interior mount keeps this far from obstacle footprints."""


def _grid_positions(lo: torch.Tensor, hi: torch.Tensor, count: torch.Tensor, slots: int, spacing: torch.Tensor,
                    along_x: torch.Tensor) -> torch.Tensor:
    """``(B, slots, 2)`` centres of ``count`` objects on a grid of rows filling ``[lo, hi]`` (``(B, 2)`` each).

    Rows run along x where ``along_x`` (``(B, 1)``), else along y; a row holds as many objects as
    ``spacing`` (``(B,)``, centre to centre along the row) allows, the rows share the other side evenly.
    Slots past ``count`` get positions too (they are invalid and never shown).
    """
    lo_a, hi_a = torch.where(along_x, lo[:, :1], lo[:, 1:]), torch.where(along_x, hi[:, :1], hi[:, 1:])
    lo_c, hi_c = torch.where(along_x, lo[:, 1:], lo[:, :1]), torch.where(along_x, hi[:, 1:], hi[:, :1])
    length = (hi_a - lo_a).clamp_min(0.0)  # (B, 1)
    per_row = (length[:, 0] / spacing.clamp_min(1e-3)).floor().clamp(1, slots)
    per_row = torch.minimum(per_row, count.clamp_min(1).to(per_row.dtype))[:, None]  # (B, 1)
    rows = (count.clamp_min(1)[:, None] / per_row).ceil()
    j = torch.arange(slots, device=lo.device, dtype=per_row.dtype)[None]
    col, row = j % per_row, (j // per_row).clamp(max=rows - 1)
    a = lo_a + (col + 0.5) / per_row * length
    c = lo_c + (row + 0.5) / rows * (hi_c - lo_c).clamp_min(0.0)
    a = torch.where(hi_a > lo_a, a, (lo_a + hi_a) / 2)
    c = torch.where(hi_c > lo_c, c, (lo_c + hi_c) / 2)
    return torch.where(along_x[..., None], torch.stack([a, c], -1), torch.stack([c, a], -1))


def _low_contrast_clothes(layout: Layout, probability: float, walled: torch.Tensor,
                          gen: torch.Generator) -> torch.Tensor:
    """``(B, 2, 3)`` clothes: in a ``probability`` share of worlds, shirt and trousers each the floor's or
    (where there are walls) the walls' colour, within :data:`_LOW_CONTRAST_JITTER`."""
    B, device = layout.batch_size[0], layout.target_color.device
    chosen = torch.rand((B,), generator=gen, device=device) < probability
    use_wall = (torch.rand((B, 2, 1), generator=gen, device=device) < 0.5) & walled[:, None, None]
    reference = torch.where(use_wall, layout.wall_color[:, None], layout.ground_color[:, None])
    jitter = _rand(gen, (B, 2, 3), -_LOW_CONTRAST_JITTER, _LOW_CONTRAST_JITTER, device)
    return torch.where(chosen[:, None, None], (reference + jitter).clamp(0.0, 1.0), layout.target_color)


def _interior_mounts(layout: Layout, probability: float, has_ceiling_slot: bool, gen: torch.Generator) -> torch.Tensor:
    """``(B, N, 3)`` mounts: a ``probability`` share of cameras moved from the bounds to a point inside the
    area (a pole or a column) clear of every obstacle's footprint, tall or lifted ones too (a ceiling
    slab excepted), at the same height; a camera with no clear point among :data:`_MOUNT_CANDIDATES` stays."""
    position = layout.camera_position_m
    B, N, _ = position.shape
    device = position.device
    moved = torch.rand((B, N), generator=gen, device=device) < probability
    bounds = layout.bounds_xy_m
    u = torch.rand((B, N * _MOUNT_CANDIDATES, 2), generator=gen, device=device)
    inset = 1.0
    lo, hi = bounds[:, None, [0, 2]] + inset, bounds[:, None, [1, 3]] - inset
    candidates = lo + u * (hi - lo).clamp_min(0.0)
    probe = layout
    if has_ceiling_slot:  # the slab covers everything above the mounts: it is not in the way of a pole
        probe = layout.clone()
        probe.box_center_m[:, -1] = _FAR_BELOW_M
    clear = footprint_clear(probe, candidates, _MOUNT_CLEARANCE_M, max_height_m=math.inf)
    clear = clear.view(B, N, _MOUNT_CANDIDATES)
    first = clear.float().argmax(-1, keepdim=True)  # (B, N, 1)
    xy = candidates.view(B, N, _MOUNT_CANDIDATES, 2).gather(2, first[..., None].expand(B, N, 1, 2))[:, :, 0]
    use = (moved & clear.any(-1))[..., None]
    return torch.cat([torch.where(use, xy, position[..., :2]), position[..., 2:]], -1)


MANNEQUINS = CylinderGroup("mannequin", (0, 6), radius_m=(0.18, 0.3), top_m=(1.5, 1.9), palette="person")
"""Person-sized, person-coloured figures: what a switcher must not take for the target."""

FAMILIES: dict[str, FamilySpec] = {spec.name: spec for spec in (
    FamilySpec("hall", "indoor hall / warehouse: walls 5-10 m, long tall shelves and columns",
               size_m=((20.0, 45.0), (14.0, 32.0)), wall_probability=1.0, wall_height_m=(5.0, 10.0),
               camera_height_m=(2.5, 9.0),
               boxes=(BoxGroup("rack", (2, 6), half_xy_m=((2.0, 8.0), (0.3, 0.7)), half_z_m=(0.9, 2.2),
                               palette="muted", axis_aligned=True),
                      BoxGroup("block", (0, 4), half_xy_m=((0.3, 1.0), (0.3, 1.0)), half_z_m=(0.3, 0.9))),
               cylinders=(CylinderGroup("pillar", (0, 6), radius_m=(0.15, 0.5), top_m=(5.0, 10.0), palette="muted"),
                          MANNEQUINS),
               ground="room", light=(0.4, 2.0), ambient=(0.2, 0.6)),
    FamilySpec("square", "open square or park: stalls, statues, mannequins, bollards, lamps; buildings at the edge",
               size_m=((24.0, 50.0), (20.0, 45.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(3.0, 10.0),
               boxes=(BoxGroup("stall", (1, 5), half_xy_m=((0.6, 1.6), (0.5, 1.2)), half_z_m=(0.9, 1.4),
                               palette="bright"),
                      BoxGroup("building", (0, 4), half_xy_m=((4.0, 10.0), (2.0, 4.0)), half_z_m=(3.0, 9.0),
                               at_edge=True, palette="muted")),
               cylinders=(CylinderGroup("statue", (0, 3), radius_m=(0.3, 0.8), top_m=(1.8, 3.5)),
                          CylinderGroup("bollard", (0, 8), radius_m=(0.08, 0.15), top_m=(0.6, 1.1), palette="dark"),
                          CylinderGroup("lamp", (0, 4), radius_m=(0.06, 0.12), top_m=(3.5, 6.0), palette="dark"),
                          MANNEQUINS),
               ground="grass", light=(0.8, 3.0)),
    FamilySpec("street", "street grid: building blocks 4-20 m tall, parked cars, lamps, signs",
               size_m=((30.0, 50.0), (30.0, 50.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(3.0, 10.0), clearance_m=3.0,
               boxes=(BoxGroup("building", (2, 4), half_xy_m=((3.0, 7.0), (3.0, 7.0)), half_z_m=(2.0, 10.0),
                               axis_aligned=True, palette="muted"),
                      BoxGroup("car", (1, 6), half_xy_m=((1.9, 2.3), (0.85, 1.0)), half_z_m=(0.65, 0.8),
                               axis_aligned=True)),
               cylinders=(CylinderGroup("lamp", (1, 5), radius_m=(0.06, 0.12), top_m=(4.0, 7.0), palette="dark"),
                          CylinderGroup("sign", (0, 3), radius_m=(0.3, 0.6), top_m=(2.0, 3.0), palette="bright"),
                          MANNEQUINS),
               ground="street"),
    FamilySpec("courtyard", "courtyard between facades 6-14 m: trees, benches, planters, mannequins",
               size_m=((16.0, 32.0), (14.0, 28.0)), wall_probability=1.0, wall_height_m=(6.0, 14.0),
               camera_height_m=(2.0, 10.0),
               boxes=(BoxGroup("bench", (0, 4), half_xy_m=((0.7, 1.0), (0.25, 0.35)), half_z_m=(0.22, 0.3)),
                      BoxGroup("planter", (0, 4), half_xy_m=((0.4, 1.2), (0.4, 1.2)), half_z_m=(0.3, 0.6))),
               cylinders=(CylinderGroup("trunk", (1, 4), radius_m=(0.12, 0.3), top_m=(2.5, 4.0)),
                          CylinderGroup("canopy", (1, 4), radius_m=(1.2, 2.5), top_m=(4.5, 7.0),
                                        bottom_m=(2.4, 3.0)),
                          MANNEQUINS),
               ground="grass"),
    FamilySpec("corridor", "indoor corridor or concourse 5-10 m wide, 3-5 m high: pillars, partitions, benches, signs",
               size_m=((30.0, 60.0), (5.0, 10.0)), wall_probability=1.0, wall_height_m=(3.0, 5.0),
               camera_height_m=(2.0, 4.5), clearance_m=1.0,
               boxes=(BoxGroup("block", (1, 5), half_xy_m=((0.4, 1.5), (0.15, 0.5)), half_z_m=(0.6, 1.3),
                               palette="muted", axis_aligned=True),
                      BoxGroup("bench", (0, 4), half_xy_m=((0.7, 1.0), (0.25, 0.35)), half_z_m=(0.22, 0.3),
                               axis_aligned=True)),
               cylinders=(CylinderGroup("pillar", (2, 8), radius_m=(0.15, 0.35), top_m=(4.0, 5.0), palette="muted"),
                          CylinderGroup("sign", (0, 3), radius_m=(0.3, 0.5), top_m=(1.8, 2.4), palette="bright"),
                          MANNEQUINS),
               ground="room", light=(0.3, 1.5), ambient=(0.15, 0.5)),
    FamilySpec("market", "open-air market: rows of stalls, a crowd of person-coloured figures, posts and signs",
               size_m=((18.0, 35.0), (16.0, 30.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
               camera_height_m=(3.0, 8.0),
               boxes=(BoxGroup("stall", (5, 12), half_xy_m=((0.6, 1.4), (0.5, 1.0)), half_z_m=(0.9, 1.4),
                               palette="bright", axis_aligned=True),
                      BoxGroup("building", (0, 4), half_xy_m=((4.0, 9.0), (2.0, 4.0)), half_z_m=(2.5, 7.0),
                               at_edge=True, palette="wide")),
               cylinders=(CylinderGroup("mannequin", (4, 12), radius_m=(0.18, 0.3), top_m=(1.5, 1.9),
                                        palette="person"),
                          CylinderGroup("bollard", (0, 6), radius_m=(0.08, 0.15), top_m=(0.6, 1.1), palette="dark"),
                          CylinderGroup("sign", (0, 4), radius_m=(0.2, 0.5), top_m=(2.0, 3.0), palette="bright")),
               ground="street", light=(0.6, 3.0)),
    FamilySpec("room", "small room, shop or lobby 8-18 m by 7-14 m, 3-5 m high: desks, shelves, counters, columns",
               size_m=((8.0, 18.0), (7.0, 14.0)), wall_probability=1.0, wall_height_m=(3.0, 5.0),
               camera_height_m=(2.0, 4.5), clearance_m=1.0,
               boxes=(BoxGroup("block", (1, 5), half_xy_m=((0.5, 1.0), (0.3, 0.6)), half_z_m=(0.35, 0.45),
                               axis_aligned=True),
                      BoxGroup("rack", (0, 3), half_xy_m=((0.8, 2.5), (0.25, 0.45)), half_z_m=(0.8, 1.1),
                               palette="wide", axis_aligned=True),
                      BoxGroup("stall", (0, 2), half_xy_m=((0.8, 1.5), (0.3, 0.5)), half_z_m=(0.5, 0.6),
                               palette="bright", axis_aligned=True)),
               cylinders=(CylinderGroup("pillar", (0, 3), radius_m=(0.15, 0.4), top_m=(3.0, 5.0), palette="muted"),
                          MANNEQUINS),
               ground="room", light=(0.3, 1.8), ambient=(0.15, 0.6)),
)}
"""Every family by name."""

TRAINING_FAMILIES: tuple[str, ...] = ("hall", "square", "street")
"""The families the ``families`` training mix draws."""
HELD_OUT_FAMILIES: tuple[str, ...] = ("courtyard", "corridor", "market")
"""Families no training mix draws (validation only): the stand-ins for maps nobody has seen."""
CLOSE_RANGE_TRAINING_FAMILIES: tuple[str, ...] = (*TRAINING_FAMILIES, "room")
"""The ``families_room`` mix: the training families and small rooms, where the cameras see the person close."""


def sample_mixture(names: Sequence[str], num_envs: int, num_cameras: int, gen: torch.Generator,
                   device: torch.device) -> Layout:
    """Each world one family of ``names`` (uniformly), padded to common obstacle slots."""
    specs = [FAMILIES[n] for n in names]
    slots = (max(s.max_boxes for s in specs), max(s.max_cylinders for s in specs))
    choice = torch.randint(0, len(specs), (num_envs,), generator=gen, device=device)
    layouts = [sample_family(s, num_envs, num_cameras, gen, device, slots=slots) for s in specs]
    return torch.stack(layouts, dim=0)[choice, torch.arange(num_envs, device=device)]


for _spec in FAMILIES.values():
    register_scenario(Scenario(_spec.name, True, partial(sample_family, _spec), _spec.description))
register_scenario(Scenario("families", True, partial(sample_mixture, TRAINING_FAMILIES),
                           "the training mix: each world a hall, a square or a street"))
register_scenario(Scenario("families_room", True, partial(sample_mixture, CLOSE_RANGE_TRAINING_FAMILIES),
                           "the training mix with close-range cameras: each world a hall, a square, a street or a room"))

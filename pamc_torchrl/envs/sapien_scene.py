"""The SAPIEN scene of one tracking world: built once, re-initialised per episode, posed per step.

ManiSkill's split: :meth:`TrackingScene.build` creates every entity once (cameras, light,
sky, ground, walls, a pool of obstacle entities, the person's body and legs);
:meth:`TrackingScene.initialize` re-shapes, re-places and re-dresses them from one world's
:class:`~pamc_torchrl.world.Layout` at every episode; :meth:`TrackingScene.update` poses the
cameras (pan, tilt, zoom) and the walking person at every step. No physics runs: every
entity is placed kinematically and ``scene.step()`` is never called.

The rendered obstacles are exactly the analytic shapes of :mod:`pamc_torchrl.world` (boxes
and vertical cylinders), so the rendered segmentation and the analytic occlusion describe
the same world; kinds (tree trunk, canopy, building, car, lamp...) are dressed with their
layout colour and a procedural texture (:mod:`pamc_torchrl.envs.textures`) repeating every
few metres.

Speed on lavapipe (software Vulkan) is set by draw calls (about 16 us each per camera) and
shaded fragments, so: obstacles that look alike (same kind, pattern and colour) are merged
into one mesh; the person is one material (a colour atlas) on three entities; meshes are
low-poly; entities are added near-to-far so that the depth test hides the sky. SAPIEN 3
cannot rescale an attached render shape, so render bodies are rebuilt at each
initialisation (a few milliseconds), and fixed maps whose layout did not change skip it.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import warnings
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pamc_torchrl.envs.textures import TEXTURE_SIZE_PX, texture_image
from pamc_torchrl.envs.vulkan import VulkanDeviceError, missing_device_message, use_project_vulkan_driver
from pamc_torchrl.world.looks import TEXTURE_PATTERNS, LightSchedule, ground_kind, obstacle_kind

use_project_vulkan_driver()  # before sapien creates its Vulkan instance

with warnings.catch_warnings():
    # sapien warns when it falls back to its bundled libvulkan; that fallback works.
    warnings.filterwarnings("ignore", message=".*libvulkan.*")
    import sapien  # noqa: E402
    import sapien.render as sr  # noqa: E402

__all__ = [
    "LightSchedule",
    "SapienRenderConfig",
    "TrackingScene",
    "LAYOUT_FIELDS",
    "camera_quaternion",
    "DERIVED_SHADERS",
    "derived_shader_dir",
]

# ----------------------------------------------------------------------------- constants

SKY_HALF_SIZE_M = 400.0
"""Half edge of the emissive box around every world that is the sky (or the room's ceiling)."""
OPEN_GROUND_MARGIN_M = 60.0
"""On open maps the ground reaches this far beyond the walkable bounds."""
GROUND_THICKNESS_M = 0.1
WALL_THICKNESS_M = 0.2
ROOM_SKY_DIMMING = 0.5
"""In a walled room the sky above the walls is the wall colour times this (a dim ceiling)."""
SHADOW_MARGIN_M = 2.0
"""The sun's shadow volume covers the whole ground plus this margin (ground outside it would
render as if in shadow)."""
CYLINDER_SEGMENTS = 16
"""Sides of obstacle cylinders. lavapipe's cost grows with triangles (SAPIEN's own sphere and
capsule have about 1,000 each), so every mesh here is low-poly."""
LIMB_SEGMENTS = 8
MIPMAP_LEVELS = 7
"""Mip levels of every surface texture (64 px down to 1 px): no shimmering on far ground."""
HEAD_RINGS, HEAD_SEGMENTS = 5, 8
LAMP_HEAD_EMISSION = (1.6, 1.4, 0.9)
SKIN_COLOR = (0.86, 0.67, 0.54)
HAIR_COLOR = (0.16, 0.11, 0.08)
SHOE_COLOR = (0.08, 0.08, 0.09)
ROUGHNESS = 0.9

REFERENCE_HEIGHT_M = 1.75
"""The person's parts below are for this height and scale with ``Layout.target_height_m``."""
HIP_HEIGHT_M = 0.88
HIP_HALF_SPACING_M = 0.10
LEG_RADIUS_M = 0.075
SHOE_HALF_SIZE_M = (0.13, 0.055, 0.04)
SHOE_FORWARD_M = 0.04
TORSO_Z_M = (0.84, 1.42)
TORSO_HALF_DEPTH_M = 0.11
TORSO_HALF_WIDTH_M = 0.19
SHOULDER_HEIGHT_M = 1.38
SHOULDER_HALF_SPACING_M = 0.245
ARM_RADIUS_M = 0.05
ARM_LENGTH_M = 0.58
HEAD_RADIUS_M = 0.11
HEAD_CENTER_Z_M = 1.615
HAIR_RADIUS_M = 0.115
HAIR_OFFSET_M = (-0.02, 0.0, 0.025)
"""The hair sphere sits slightly behind and above the head, so the face stays skin-coloured."""

LAYOUT_FIELDS: tuple[str, ...] = (
    "bounds_xy_m", "wall_height_m", "box_center_m", "box_half_size_m", "box_yaw_rad", "box_kind", "box_valid",
    "cyl_center_m", "cyl_radius_m", "cyl_z_range_m", "cyl_kind", "cyl_valid", "ground_kind", "ground_color",
    "ground_texture", "wall_color", "wall_texture", "box_color", "box_texture", "cyl_color", "cyl_texture",
    "texture_seed", "box_texture_seed", "cyl_texture_seed", "light_direction", "light_color", "ambient_light", "target_color", "target_height_m",
)
"""The :class:`~pamc_torchrl.world.Layout` fields a scene reads (one world, as numpy arrays)."""


_WALL_TILE_M = (1.0, 3.0)
# How each obstacle and ground kind is dressed (pattern, tile length, glowing top) is part of the
# kind's registration: pamc_torchrl.world.looks.



@dataclass
class SapienRenderConfig:
    """How the worlds are rendered.

    Attributes:
        shader: SAPIEN camera shader: ``"minimal"`` (fast rasteriser), ``"minimal_fast"``
            (the same pixels, about 25 % faster: :data:`DERIVED_SHADERS`), ``"default"``, or a
            shader directory.
        shadows: whether the sun casts shadows (a shadow map per world; the main cost).
        shadow_map_size_px: edge of the sun's shadow map.
        near_m, far_m: camera clipping distances.
        texture_size_px: edge of every procedural texture image.
        stride_m: distance the person walks per full gait cycle (two steps).
        leg_swing_deg: amplitude of the legs' swing about the hips when walking.
        light_schedule: change of the light over time; ``None`` takes the scenario's own
            (:attr:`~pamc_torchrl.world.Scenario.light_schedule`; constant light when it has none).
    """

    shader: str = "minimal"
    shadows: bool = False
    shadow_map_size_px: int = 512
    near_m: float = 0.05
    far_m: float = 1200.0
    texture_size_px: int = TEXTURE_SIZE_PX
    stride_m: float = 1.4
    leg_swing_deg: float = 25.0
    light_schedule: LightSchedule | None = None

    def __post_init__(self) -> None:
        for name in ("shadow_map_size_px", "near_m", "far_m", "texture_size_px", "stride_m"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}={getattr(self, name)} must be > 0")
        if self.far_m <= self.near_m:
            raise ValueError(f"far_m={self.far_m} must be > near_m={self.near_m}")

    @property
    def shader_dir(self) -> str:
        """The shader directory SAPIEN loads (see :data:`DERIVED_SHADERS` for ``minimal_fast``)."""
        if os.path.isdir(self.shader):
            return self.shader
        if self.shader in DERIVED_SHADERS:
            return derived_shader_dir(self.shader)
        path = os.path.join(_SAPIEN_SHADERS, self.shader)
        if not os.path.isdir(path):
            raise ValueError(f"shader={self.shader!r} is neither a SAPIEN shader name (e.g. 'minimal', 'default'), "
                             f"one of {sorted(DERIVED_SHADERS)}, nor a directory")
        return path


_SAPIEN_SHADERS = os.path.join(os.path.dirname(sapien.__file__), "vulkan_shader")
_COLOR_RAW_DEFAULT_FORMAT = "r32g32b32a32sfloat"

# SAPIEN's minimal shader lights every fragment with image-based lighting from the scene's
# environment map, then runs a full-screen composite pass that blends the environment map in
# as background. These scenes set no environment map (it is black) and their sky box covers
# every pixel, so both add exactly nothing: "minimal_fast" drops the lookups and the
# composite pass and writes the colour straight from the G-buffer pass as uint8 "ColorRaw".
# Same pixels (tested), about 25 % less rendering time on lavapipe.
_DROP = None
_FAST_EDITS: dict[str, tuple[tuple[str, str], ...] | None] = {
    "gbuffer.frag": ((
        "  vec3 wnormal = mat3(cameraBuffer.viewMatrixInverse) * normal;\n"
        "  color += diffuseIBL(diffuseAlbedo, wnormal);\n"
        "  color += specularIBL(fresnel, roughness,\n"
        "                       wnormal,\n"
        "                       mat3(cameraBuffer.viewMatrixInverse) * camDir);\n",
        "  // image-based lighting removed (pamc_torchrl: no environment map is set)\n"),),
    "composite0.frag": _DROP,
    "composite.vert": _DROP,
}
DERIVED_SHADERS: dict[str, tuple[str, dict[str, tuple[tuple[str, str], ...] | None]]] = {
    "minimal_fast": ("minimal", _FAST_EDITS),
}
"""Shaders derived at run time from the installed SAPIEN's own: ``name -> (base, edits per file)``
(``None`` drops the file)."""


def derived_shader_dir(name: str) -> str:
    """Writes (once) and returns the directory of a derived shader.

    The files are SAPIEN's, with exact text replacements, under
    ``$XDG_CACHE_HOME/pamc_torchrl/sapien-<version>/<name>-<checksum of the edits>/`` (default
    ``~/.cache``), next to a copy
    of SAPIEN's ``common`` includes. Each folder is written aside and renamed into place, so
    processes starting together never read a half-written shader. An installed SAPIEN whose
    shader text differs raises.
    """
    base, edits = DERIVED_SHADERS[name]
    folder = f"{name}-{zlib.crc32(repr(sorted(edits.items())).encode()):08x}"  # new edits: a new folder
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    root = os.path.join(cache, "pamc_torchrl", f"sapien-{sapien.__version__}")
    os.makedirs(root, exist_ok=True)

    def publish(folder: str, write) -> None:
        if os.path.isdir(os.path.join(root, folder)):
            return
        staging = tempfile.mkdtemp(prefix=f".{folder}-", dir=root)
        os.chmod(staging, 0o755)
        write(staging)
        try:
            os.rename(staging, os.path.join(root, folder))
        except OSError:  # another process published it first
            shutil.rmtree(staging, ignore_errors=True)

    def write_shader(staging: str) -> None:
        for file in os.listdir(os.path.join(_SAPIEN_SHADERS, base)):
            if file in edits and edits[file] is _DROP:
                continue
            with open(os.path.join(_SAPIEN_SHADERS, base, file)) as f:
                text = f.read()
            for old, new in edits.get(file) or ():
                if old not in text:
                    shutil.rmtree(staging, ignore_errors=True)
                    raise RuntimeError(f"shader {name!r}: SAPIEN {sapien.__version__}'s {base}/{file} no longer "
                                       f"holds the code it replaces; use shader={base!r}")
                text = text.replace(old, new)
            with open(os.path.join(staging, file), "w") as f:
                f.write(text)

    publish("common", lambda staging: shutil.copytree(os.path.join(_SAPIEN_SHADERS, "common"), staging,
                                                      dirs_exist_ok=True))
    publish(folder, write_shader)
    return os.path.join(root, folder)


# ----------------------------------------------------------------------------- geometry helpers


def _quat_z(angle_rad: float) -> list[float]:
    """Quaternion ``(w, x, y, z)`` of a rotation about the vertical axis."""
    return [math.cos(angle_rad / 2), 0.0, 0.0, math.sin(angle_rad / 2)]


def _quat_zy(yaw_rad: float, about_y_rad: float) -> list[float]:
    """``q_z(yaw) * q_y(about_y)``: a rotation about the local y axis, then turned to ``yaw``."""
    cz, sz = math.cos(yaw_rad / 2), math.sin(yaw_rad / 2)
    cy, sy = math.cos(about_y_rad / 2), math.sin(about_y_rad / 2)
    return [cz * cy, -sz * sy, cz * sy, sz * cy]


def camera_quaternion(pitch_deg: np.ndarray, yaw_deg: np.ndarray) -> np.ndarray:
    """SAPIEN orientation ``(w, x, y, z)`` of cameras with the world's pitch/yaw convention.

    A SAPIEN camera looks along its local +x with +y left and +z up, which is the world's
    camera frame (``forward, left, up``) of :mod:`pamc_torchrl.world.geometry`: the rotation
    is ``R_z(yaw) R_y(-pitch)`` (positive pitch looks up).

    Args:
        pitch_deg, yaw_deg: ``(...)`` arrays.

    Returns:
        ``(..., 4)`` unit quaternions.
    """
    half_pitch = np.deg2rad(pitch_deg) / 2
    half_yaw = np.deg2rad(yaw_deg) / 2
    cp, sp, cy, sy = np.cos(half_pitch), np.sin(half_pitch), np.cos(half_yaw), np.sin(half_yaw)
    return np.stack([cy * cp, sy * sp, -cy * sp, sy * cp], axis=-1)


_Mesh = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""``vertices (V, 3), triangles (T, 3), normals (V, 3), uvs (V, 2)``."""

_X, _Y, _Z = np.eye(3)


def _box_mesh(half_size: np.ndarray, tile_m: float | None, inward: bool = False, bottom: bool = True) -> _Mesh:
    """A box centred at the origin; texture repeats every ``tile_m`` metres (``None``: once per face).

    Side faces map the texture's rows to height, so facade textures stand upright.
    ``inward`` turns the faces inside (the sky box); ``bottom=False`` leaves the floor face out.
    """
    h = np.asarray(half_size, dtype=np.float64)
    verts, norms, uvs, tris = [], [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            if axis == 2 and sign < 0 and not bottom:
                continue
            n = np.zeros(3)
            n[axis] = sign
            # Tangents with t_u x t_v = n, so the corners below wind counter-clockwise outside.
            if axis == 2:
                t_u, t_v = (_X, _Y) if sign > 0 else (_Y, _X)
            else:
                t_u, t_v = np.cross(_Z, n), _Z
            hu, hv = abs(t_u @ h), abs(t_v @ h)
            base = len(verts)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = n * h[axis] + t_u * a * hu + t_v * b * hv
                verts.append(p)
                norms.append(-n if inward else n)
                if tile_m is None:
                    uvs.append(((a + 1) / 2, 1.0 - (b + 1) / 2))
                else:
                    uvs.append(((a * hu) / tile_m, -(b * hv + hv) / tile_m))
            tris += [(base, base + 2, base + 1), (base, base + 3, base + 2)] if inward else \
                [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return (np.asarray(verts, np.float32), np.asarray(tris, np.uint32), np.asarray(norms, np.float32),
            np.asarray(uvs, np.float32))


def _cylinder_mesh(radius: float, z_bottom: float, z_top: float, tile_m: float,
                   segments: int = CYLINDER_SEGMENTS) -> _Mesh:
    """A closed vertical cylinder around the local z axis from ``z_bottom`` to ``z_top``."""
    circumference = 2 * math.pi * radius
    tile_u = circumference / max(1, round(circumference / tile_m))  # whole tiles around: no seam
    theta = np.linspace(0.0, 2 * math.pi, segments + 1)
    c, s = np.cos(theta), np.sin(theta)
    ring = np.stack([radius * c, radius * s], axis=-1)
    k = np.arange(segments)
    # side: bottom ring 0..S, top ring S+1..2S+1
    side_v = np.concatenate([np.c_[ring, np.full(segments + 1, z_bottom)], np.c_[ring, np.full(segments + 1, z_top)]])
    side_n = np.concatenate([np.c_[c, s, np.zeros_like(c)]] * 2)
    u = radius * theta / tile_u
    side_uv = np.concatenate([np.c_[u, np.full_like(u, (z_top - z_bottom) / tile_m)], np.c_[u, np.zeros_like(u)]])
    top = segments + 1
    side_t = np.concatenate([np.c_[k, k + 1, top + k + 1], np.c_[k, top + k + 1, top + k]])
    verts, norms, uvs, tris = [side_v], [side_n], [side_uv], [side_t]
    offset = len(side_v)
    for z, up in ((z_top, 1.0), (z_bottom, -1.0)):
        cap_v = np.concatenate([[[0.0, 0.0, z]], np.c_[ring[:-1], np.full(segments, z)]])
        cap_uv = cap_v[:, :2] / tile_m
        nxt = (k + 1) % segments + 1
        cap_t = np.c_[np.zeros(segments, int), k + 1, nxt] if up > 0 else np.c_[np.zeros(segments, int), nxt, k + 1]
        verts.append(cap_v)
        norms.append(np.tile([0.0, 0.0, up], (segments + 1, 1)))
        uvs.append(cap_uv)
        tris.append(cap_t + offset)
        offset += segments + 1
    return (np.concatenate(verts).astype(np.float32), np.concatenate(tris).astype(np.uint32),
            np.concatenate(norms).astype(np.float32), np.concatenate(uvs).astype(np.float32))


def _sphere_mesh(radius: float, rings: int = HEAD_RINGS, segments: int = HEAD_SEGMENTS) -> _Mesh:
    """A low-poly UV sphere centred at the origin."""
    polar = np.linspace(0.0, math.pi, rings + 1)
    azimuth = np.linspace(0.0, 2 * math.pi, segments + 1)
    p, a = np.meshgrid(polar, azimuth, indexing="ij")  # (rings + 1, segments + 1)
    normals = np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1).reshape(-1, 3)
    uvs = np.stack([a / (2 * math.pi), p / math.pi], axis=-1).reshape(-1, 2)
    row = segments + 1
    r, k = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    i0 = (r * row + k).ravel()
    # counter-clockwise seen from outside (polar angle grows downwards, azimuth to the right)
    tris = np.concatenate([np.c_[i0, i0 + row, i0 + row + 1], np.c_[i0, i0 + row + 1, i0 + 1]])
    return ((normals * radius).astype(np.float32), tris.astype(np.uint32), normals.astype(np.float32),
            uvs.astype(np.float32))


def _placed(mesh: _Mesh, yaw_rad: float, offset) -> _Mesh:
    """The mesh turned by ``yaw_rad`` about the vertical axis, then moved by ``offset``."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], dtype=np.float32)
    return (mesh[0] @ rot.T + np.asarray(offset, np.float32), mesh[1], mesh[2] @ rot.T, mesh[3])


def _with_uv(mesh: _Mesh, uv: tuple[float, float]) -> _Mesh:
    """The mesh with every texture coordinate at ``uv`` (one cell of a colour atlas)."""
    return (mesh[0], mesh[1], mesh[2], np.tile(np.asarray(uv, np.float32), (len(mesh[0]), 1)))


def _merged(meshes: list[_Mesh]) -> _Mesh:
    """One mesh (one draw call) holding several."""
    offsets = np.cumsum([0] + [len(m[0]) for m in meshes[:-1]])
    return (np.concatenate([m[0] for m in meshes]), np.concatenate([m[1] + o for m, o in zip(meshes, offsets)]),
            np.concatenate([m[2] for m in meshes]), np.concatenate([m[3] for m in meshes]))


def _set_render_body(entity: sapien.Entity, meshes: list[tuple[_Mesh, object]]) -> None:
    """Replaces the entity's render body by one with a shape per ``(mesh, material)`` (none: invisible)."""
    old = entity.find_component_by_type(sr.RenderBodyComponent)
    if old is not None:
        entity.remove_component(old)
    if meshes:
        body = sr.RenderBodyComponent()
        for mesh, material in meshes:
            body.attach(sr.RenderShapeTriangleMesh(*mesh, material))
        entity.add_component(body)


def _rgba(rgb) -> list[float]:
    return [float(rgb[0]), float(rgb[1]), float(rgb[2]), 1.0]


def _color_picture(shader_dir: str) -> str:
    """``"Color"`` (the composite pass's output) or, for shaders without one, ``"ColorRaw"``."""
    return "Color" if any(f.startswith("composite") for f in os.listdir(shader_dir)) else "ColorRaw"


def _segmentation_picture(shader_dir: str) -> tuple[str, int]:
    """The picture and channel holding entity ids for a shader (read from its G-buffer outputs).

    The ``minimal`` shader writes ``PositionSegmentation`` (ids in channel 3); the others
    write ``Segmentation`` (channel 1 = entity id).
    """
    sources = "".join(open(os.path.join(shader_dir, f)).read() for f in sorted(os.listdir(shader_dir))
                      if f.endswith(".frag"))
    if "outSegmentation" in sources:
        return "Segmentation", 1
    if "outPositionSegmentation" in sources:
        return "PositionSegmentation", 3
    raise ValueError(f"shader directory {shader_dir!r} writes no segmentation picture")


_RENDER_ENGINE: list = []
"""Holds SAPIEN's render engine for the life of the process: when its last scene is gone SAPIEN
frees the engine with its compiled shaders, and the next scene would compile them again
(5-20 s on lavapipe)."""


def _keep_render_engine() -> None:
    """Creates the process's render engine once, turning "no Vulkan device" into one clear error."""
    if _RENDER_ENGINE:
        return
    try:
        _RENDER_ENGINE.append(sr.SapienRenderer())
    except RuntimeError as e:
        raise VulkanDeviceError(missing_device_message(e)) from None


# ----------------------------------------------------------------------------- the scene

_PERSON_PARTS: tuple[str, ...] = ("shirt", "trousers", "skin", "hair", "shoes")
"""Cells of the person's colour atlas: the whole body is one material, so few draw calls."""


def _atlas_uv(part: str) -> tuple[float, float]:
    return ((_PERSON_PARTS.index(part) + 0.5) / len(_PERSON_PARTS), 0.5)


@dataclass
class _Surface:
    """An entity with its own material and texture, re-shaped and re-dressed per episode."""

    entity: sapien.Entity
    material: object
    texture: object


@dataclass
class _Group:
    """Obstacles drawn as one mesh: same kind, pattern and colour share one texture."""

    pattern: str
    color: np.ndarray
    stream: int | tuple[int, ...]
    tile_range: tuple[float, float] | None
    members: list[tuple[str, int]] = field(default_factory=list)


@dataclass
class _Person:
    """The target: a body entity (torso, arms, head) and two legs swinging about the hips."""

    body: sapien.Entity
    legs: tuple[sapien.Entity, sapien.Entity]
    material: object
    atlas: object
    scale: float = 1.0
    phase_rad: float = 0.0

    @property
    def entities(self) -> list[sapien.Entity]:
        return [self.body, *self.legs]


class TrackingScene:
    """One world rendered by SAPIEN: ``num_cameras`` pan/tilt/zoom cameras and a walking person.

    Args:
        num_cameras: cameras in the world.
        resolution: ``(height, width)`` of every image in pixels.
        fov_h_deg, fov_v_deg: horizontal and vertical half field of view at zoom 1.
        config: rendering settings.
        light_schedule: the map's light change over time (``config.light_schedule`` wins;
            ``None``: constant light).
        crop_zoom: also render, for every camera, a co-mounted camera of the same resolution with
            ``crop_zoom`` times its focal length: the centre of its view at ``crop_zoom`` times the
            pixels (what :class:`~pamc_torchrl.modules.switchers.CropSwitcher` reads). ``None``: none.

    Raises:
        VulkanDeviceError: when SAPIEN finds no Vulkan device (with the command that fixes it).

    Examples:
        >>> scene = TrackingScene(4, (32, 32), 45.0, 30.0)  # doctest: +SKIP
        >>> scene.build(num_boxes=6, num_cylinders=4)  # doctest: +SKIP
        >>> scene.initialize(layout_of_one_world)  # doctest: +SKIP
        >>> scene.update(pose, target_xy, heading_rad, walked_m=0.0, time_s=0.0)  # doctest: +SKIP
        >>> scene.render(); fractions = scene.read(rgb)  # doctest: +SKIP
    """

    def __init__(self, num_cameras: int, resolution: tuple[int, int], fov_h_deg: float, fov_v_deg: float,
                 config: SapienRenderConfig | None = None, light_schedule: LightSchedule | None = None,
                 crop_zoom: float | None = None) -> None:
        self.config = config or SapienRenderConfig()
        if crop_zoom is not None and not (math.isfinite(crop_zoom) and crop_zoom >= 1.0):
            raise ValueError(f"crop_zoom={crop_zoom} must be a finite number >= 1 (or None: no crop cameras)")
        self.crop_zoom = None if crop_zoom is None else float(crop_zoom)
        self.height, self.width = (int(r) for r in resolution)
        if self.height < 1 or self.width < 1:
            raise ValueError(f"resolution={resolution} must be two positive pixel counts (height, width)")
        self.num_cameras = int(num_cameras)
        self._tan_h0 = math.tan(math.radians(fov_h_deg))
        self._tan_v0 = math.tan(math.radians(fov_v_deg))
        self.light_schedule = self.config.light_schedule or light_schedule or LightSchedule()
        shader_dir = self.config.shader_dir
        self._seg_picture, self._seg_channel = _segmentation_picture(shader_dir)
        self._color_picture = _color_picture(shader_dir)
        # Picture formats apply to cameras created afterwards: uint8 colour, 16-bit ids. A
        # composite pass reads ColorRaw, which keeps SAPIEN's float format then.
        sr.set_picture_format("Color", "r8g8b8a8unorm")
        sr.set_picture_format("ColorRaw", "r8g8b8a8unorm" if self._color_picture == "ColorRaw" else
                              _COLOR_RAW_DEFAULT_FORMAT)
        if self._seg_picture == "PositionSegmentation":
            sr.set_picture_format("PositionSegmentation", "r16g16b16a16sint")
        _keep_render_engine()
        self.scene = sapien.Scene()
        self.cameras = [self._add_camera(f"camera_{i}", shader_dir) for i in range(self.num_cameras)]
        self.crop_cameras = [] if self.crop_zoom is None else [
            self._add_camera(f"crop_camera_{i}", shader_dir) for i in range(self.num_cameras)]
        self._zoom = np.full(self.num_cameras, np.nan)
        self._built = False
        self._layout_key: bytes | None = None
        self._light_color = np.ones(3)
        self._sky_color = np.ones(3)

    def _add_camera(self, name: str, shader_dir: str):
        entity = sapien.Entity()
        entity.set_name(name)
        camera = sr.RenderCameraComponent(self.width, self.height, shader_dir)
        entity.add_component(camera)
        self.scene.add_entity(entity)
        return camera

    def _set_zoom(self, camera, zoom: float) -> None:
        """Pinhole focal lengths for ``zoom``: ``tan(half fov) = tan(half fov at zoom 1) / zoom`` per axis."""
        camera.set_perspective_parameters(self.config.near_m, self.config.far_m, self.width / 2 * zoom / self._tan_h0,
                                          self.height / 2 * zoom / self._tan_v0, self.width / 2, self.height / 2, 0.0)

    # ------------------------------------------------------------------ build (once)

    def _entity(self, name: str) -> sapien.Entity:
        entity = sapien.Entity()
        entity.set_name(name)
        self.scene.add_entity(entity)
        return entity

    def _surface(self, name: str, size: int | None = None) -> _Surface:
        size = size or self.config.texture_size_px
        texture = sr.RenderTexture2D(np.full((size, size, 4), 255, np.uint8), "R8G8B8A8Unorm")
        material = sr.RenderMaterial(base_color=[1.0, 1.0, 1.0, 1.0], roughness=ROUGHNESS)
        material.set_base_color_texture(texture)
        return _Surface(self._entity(name), material, texture)

    def _add_light(self, extent_m: float) -> None:
        """(Re)creates the sun; its shadow volume reaches ``extent_m`` around its position.

        SAPIEN reads a light's shadow settings only when the light joins the scene (and the
        component's default casts shadows with a 2048 px map: 10x slower on lavapipe), so a
        new shadow volume needs a new light.
        """
        old = getattr(self, "_light_entity", None)
        if old is not None:
            self.scene.remove_entity(old)
        self.light = sr.RenderDirectionalLightComponent()
        self.light.shadow = self.config.shadows
        if self.config.shadows:
            self.light.shadow_map_size = self.config.shadow_map_size_px
            self.light.shadow_half_size = extent_m
            self.light.shadow_near = -extent_m
            self.light.shadow_far = extent_m
        self._shadow_extent_m = extent_m
        self._light_entity = sapien.Entity()
        self._light_entity.set_name("sun")
        self._light_entity.add_component(self.light)
        self.scene.add_entity(self._light_entity)

    def build(self, num_boxes: int, num_cylinders: int) -> None:
        """Creates every entity of the world (once; :meth:`initialize` re-dresses them).

        Args:
            num_boxes, num_cylinders: obstacle slots of the scenario's layouts (``Mb``, ``Mc``).
        """
        cfg = self.config
        self._add_light(extent_m=0.0)
        # Entities are drawn in the order they are added: near, small things first and the
        # sky last lets the depth test skip hidden fragments (shading dominates on lavapipe).
        atlas = sr.RenderTexture2D(np.full((2, len(_PERSON_PARTS), 4), 255, np.uint8), "R8G8B8A8Unorm",
                                   filter_mode="nearest", address_mode="edge")
        material = sr.RenderMaterial(base_color=[1.0, 1.0, 1.0, 1.0], roughness=ROUGHNESS)
        material.set_base_color_texture(atlas)
        # The person's entities are added one after the other: consecutive segmentation ids.
        self.person = _Person(self._entity("person_body"),
                              (self._entity("person_leg_left"), self._entity("person_leg_right")), material, atlas)
        # One entity per obstacle slot: enough for every obstacle in its own group.
        self.obstacles = [self._surface(f"obstacle_{i}") for i in range(num_boxes + num_cylinders)]
        self.lamp_heads = self._entity("lamp_heads")
        self.lamp_material = sr.RenderMaterial(base_color=[0.9, 0.9, 0.8, 1.0],
                                               emission=[*LAMP_HEAD_EMISSION, 1.0])
        self.walls = self._surface("walls")
        self.ground = self._surface("ground")
        self.sky_material = sr.RenderMaterial(base_color=[0.0, 0.0, 0.0, 1.0])
        _set_render_body(self._entity("sky"), [
            (_box_mesh(np.full(3, SKY_HALF_SIZE_M), None, inward=True, bottom=False), self.sky_material)])
        ids = np.array(sorted(e.per_scene_id for e in self.person.entities))
        self.target_ids = ids
        self._target_id_range = (int(ids[0]), int(ids[-1])) if np.all(np.diff(ids) == 1) else None
        self._built = True

    @property
    def built(self) -> bool:
        return self._built

    # ------------------------------------------------------------------ initialize (per episode)

    def initialize(self, layout: dict[str, np.ndarray]) -> None:
        """Shapes, places and dresses every entity from one world's layout.

        Args:
            layout: one world's :data:`LAYOUT_FIELDS` as numpy arrays (no batch dimension).
        """
        if not self._built:
            raise RuntimeError("TrackingScene.initialize called before build()")
        self.person.phase_rad = 0.0
        key = b"".join(np.ascontiguousarray(layout[f]).tobytes() for f in LAYOUT_FIELDS)
        if key == self._layout_key:
            return  # a fixed map: nothing changed since the last episode
        self._layout_key = key
        seed = int(layout["texture_seed"])
        size = self.config.texture_size_px

        def dress(surface: _Surface, pattern: str, color, stream: int | tuple[int, ...], tile_range,
                  second_color=None) -> float | None:
            """Draws the surface's texture (one random stream per surface); returns its tile length.

            ``stream`` is the surface's stream of the world's seed, or ``(own_seed,)`` for an
            obstacle with its own texture seed."""
            gen = np.random.default_rng(list(stream) if isinstance(stream, tuple) else [seed, stream])
            # A new texture, not an upload into the old one: SAPIEN builds the mip levels
            # only when a texture is created.
            surface.texture = sr.RenderTexture2D(texture_image(pattern, color, gen, size, second_color),
                                                 "R8G8B8A8Unorm", mipmap_levels=MIPMAP_LEVELS)
            surface.material.set_base_color_texture(surface.texture)
            return None if tile_range is None else float(gen.uniform(*tile_range))

        # light and sky
        bounds = np.asarray(layout["bounds_xy_m"], np.float64)
        center = np.array([(bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2, 0.0])
        size_x, size_y = bounds[1] - bounds[0], bounds[3] - bounds[2]
        direction = np.asarray(layout["light_direction"], np.float64)
        wall_h = float(layout["wall_height_m"])
        margin = WALL_THICKNESS_M if wall_h > 0 else OPEN_GROUND_MARGIN_M
        if self.config.shadows:
            extent = math.hypot(size_x / 2 + margin, size_y / 2 + margin) + SHADOW_MARGIN_M
            if extent != self._shadow_extent_m:
                self._add_light(extent)
        self.light.set_entity_pose(sapien.Pose(center, sapien.math.shortest_rotation([1, 0, 0], direction)))
        self._light_color = np.asarray(layout["light_color"], np.float64)
        self.scene.set_ambient_light(np.asarray(layout["ambient_light"], np.float64).tolist())
        self._sky_color = np.asarray(layout["wall_color"], np.float64) * (ROOM_SKY_DIMMING if wall_h > 0 else 1.0)
        self.set_time(0.0)

        # ground: a slab whose top is z = 0
        ground = ground_kind(int(layout["ground_kind"]))
        half = np.array([size_x / 2 + margin, size_y / 2 + margin, GROUND_THICKNESS_M / 2])
        tile = dress(self.ground, TEXTURE_PATTERNS[int(layout["ground_texture"])], layout["ground_color"], 0,
                     ground.tile_m, ground.second_color)
        _set_render_body(self.ground.entity, [(_box_mesh(half, tile), self.ground.material)])
        self.ground.entity.set_pose(sapien.Pose([center[0], center[1], -GROUND_THICKNESS_M / 2]))

        # walls outside the walkable bounds (one mesh)
        walls = []
        if wall_h > 0:
            tile = dress(self.walls, TEXTURE_PATTERNS[int(layout["wall_texture"])], layout["wall_color"], 1,
                         _WALL_TILE_M)
            t = WALL_THICKNESS_M
            for (hx, hy), (x, y) in (((size_x / 2 + t, t / 2), (center[0], bounds[2] - t / 2)),
                                     ((size_x / 2 + t, t / 2), (center[0], bounds[3] + t / 2)),
                                     ((t / 2, size_y / 2 + t), (bounds[0] - t / 2, center[1])),
                                     ((t / 2, size_y / 2 + t), (bounds[1] + t / 2, center[1]))):
                walls.append(_placed(_box_mesh(np.array([hx, hy, wall_h / 2]), tile), 0.0, (x, y, wall_h / 2)))
        _set_render_body(self.walls.entity, [(_merged(walls), self.walls.material)] if walls else [])

        self._initialize_obstacles(layout, dress)
        self._build_person(float(layout["target_height_m"]), layout["target_color"])

    def _initialize_obstacles(self, layout: dict[str, np.ndarray], dress) -> None:
        """Groups the valid obstacles by look and gives each group one entity and one mesh."""
        groups: dict[tuple, _Group] = {}
        for prefix, stream0 in (("box", 100), ("cyl", 200)):
            for i in np.flatnonzero(layout[f"{prefix}_valid"]):
                kind = obstacle_kind(int(layout[f"{prefix}_kind"][i]))
                pattern = kind.pattern or TEXTURE_PATTERNS[int(layout[f"{prefix}_texture"][i])]
                color = np.asarray(layout[f"{prefix}_color"][i], np.float64)
                own_seed = int(layout[f"{prefix}_texture_seed"][i])
                stream = (own_seed,) if own_seed >= 0 else stream0 + int(i)
                key = (kind.name, pattern, color.round(4).tobytes(), own_seed)
                group = groups.setdefault(key, _Group(pattern, color, stream, kind.tile_m))
                group.members.append((prefix, int(i)))
        lamp_heads = []
        for surface, group in zip(self.obstacles, groups.values()):
            tile = dress(surface, group.pattern, group.color, group.stream, group.tile_range)
            meshes = []
            for prefix, i in group.members:
                if prefix == "box":
                    mesh = _box_mesh(layout["box_half_size_m"][i], tile)
                    meshes.append(_placed(mesh, float(layout["box_yaw_rad"][i]), layout["box_center_m"][i]))
                    continue
                radius = float(layout["cyl_radius_m"][i])
                z0, z1 = (float(z) for z in layout["cyl_z_range_m"][i])
                center = (*layout["cyl_center_m"][i], 0.0)
                meshes.append(_placed(_cylinder_mesh(radius, z0, z1, tile or 1.0), 0.0, center))
                if obstacle_kind(int(layout["cyl_kind"][i])).glow_top:  # a glowing head in the pole's top (lamps)
                    lamp_heads.append(_placed(_sphere_mesh(radius), 0.0, (center[0], center[1], z1 - radius)))
            _set_render_body(surface.entity, [(_merged(meshes), surface.material)])
        for surface in self.obstacles[len(groups):]:
            _set_render_body(surface.entity, [])
        _set_render_body(self.lamp_heads, [(_merged(lamp_heads), self.lamp_material)] if lamp_heads else [])

    def _build_person(self, height_m: float, colors: np.ndarray) -> None:
        """Shapes the person for a height and dresses it (shirt, trousers) from the layout."""
        p = self.person
        s = height_m / REFERENCE_HEIGHT_M
        p.scale = s
        cells = {"shirt": colors[0], "trousers": colors[1], "skin": SKIN_COLOR, "hair": HAIR_COLOR,
                 "shoes": SHOE_COLOR}
        row = np.array([[*np.clip(cells[part], 0.0, 1.0), 1.0] for part in _PERSON_PARTS])
        p.atlas.upload(np.repeat((row * 255).round().astype(np.uint8)[None], 2, axis=0))

        torso_half = np.array([TORSO_HALF_DEPTH_M, TORSO_HALF_WIDTH_M, (TORSO_Z_M[1] - TORSO_Z_M[0]) / 2]) * s
        head_z = HEAD_CENTER_Z_M * s
        arm_len = ARM_LENGTH_M * s
        body = [
            _with_uv(_placed(_box_mesh(torso_half, None), 0.0, (0.0, 0.0, s * sum(TORSO_Z_M) / 2)), _atlas_uv("shirt")),
            _with_uv(_placed(_sphere_mesh(HEAD_RADIUS_M * s), 0.0, (0.0, 0.0, head_z)), _atlas_uv("skin")),
            _with_uv(_placed(_sphere_mesh(HAIR_RADIUS_M * s), 0.0,
                             (HAIR_OFFSET_M[0] * s, HAIR_OFFSET_M[1] * s, head_z + HAIR_OFFSET_M[2] * s)),
                     _atlas_uv("hair")),
        ]
        for side in (1.0, -1.0):  # arms hang beside the torso
            shoulder = (0.0, side * SHOULDER_HALF_SPACING_M * s, SHOULDER_HEIGHT_M * s)
            arm = _cylinder_mesh(ARM_RADIUS_M * s, -arm_len, 0.0, 1.0, LIMB_SEGMENTS)
            body.append(_with_uv(_placed(arm, 0.0, shoulder), _atlas_uv("shirt")))
        _set_render_body(p.body, [(_merged(body), p.material)])
        # Legs hang from the hip joint (the entity's origin) down to the sole.
        leg_len = HIP_HEIGHT_M * s
        shoe_half = np.array(SHOE_HALF_SIZE_M) * s
        leg = _merged([
            _with_uv(_cylinder_mesh(LEG_RADIUS_M * s, -leg_len + shoe_half[2], 0.0, 1.0, LIMB_SEGMENTS),
                     _atlas_uv("trousers")),
            _with_uv(_placed(_box_mesh(shoe_half, None), 0.0, (SHOE_FORWARD_M * s, 0.0, -leg_len + shoe_half[2])),
                     _atlas_uv("shoes")),
        ])
        for entity in p.legs:
            _set_render_body(entity, [(leg, p.material)])

    # ------------------------------------------------------------------ update (per step)

    def set_time(self, time_s: float) -> None:
        """Applies the light schedule at ``time_s`` seconds into the episode."""
        f = self.light_schedule.factor(time_s)
        self.light.set_color((self._light_color * f).tolist())
        self.sky_material.set_emission([*(self._sky_color * (0.4 + 0.6 * f)).tolist(), 1.0])

    def update(self, pose: np.ndarray, target_xy: Sequence[float], heading_rad: float, walked_m: float,
               time_s: float) -> None:
        """Poses the cameras and the person for one frame.

        Args:
            pose: ``(N, 6)`` camera poses ``x, y, z, pitch_deg, yaw_deg, zoom``.
            target_xy: the person's feet position ``(x, y)``.
            heading_rad: walking direction.
            walked_m: distance walked since the last frame (advances the gait).
            time_s: time since the episode started (light schedule).
        """
        quats = camera_quaternion(pose[:, 3], pose[:, 4])
        for i, camera in enumerate(self.cameras):
            zoom = pose[i, 5]
            if zoom != self._zoom[i]:
                self._set_zoom(camera, zoom)
                if self.crop_cameras:
                    self._set_zoom(self.crop_cameras[i], zoom * self.crop_zoom)
                self._zoom[i] = zoom
            camera_pose = sapien.Pose(pose[i, :3], quats[i])
            camera.entity.set_pose(camera_pose)
            if self.crop_cameras:
                self.crop_cameras[i].entity.set_pose(camera_pose)
        if self.light_schedule.dip:
            self.set_time(time_s)

        p, cfg = self.person, self.config
        p.phase_rad = (p.phase_rad + 2 * math.pi * walked_m / cfg.stride_m) % (2 * math.pi)
        swing = math.radians(cfg.leg_swing_deg) * math.sin(p.phase_rad)
        x, y = float(target_xy[0]), float(target_xy[1])
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        p.body.set_pose(sapien.Pose([x, y, 0.0], _quat_z(heading_rad)))
        hip_z = HIP_HEIGHT_M * p.scale
        for side, leg in zip((1.0, -1.0), p.legs):
            ly = side * HIP_HALF_SPACING_M * p.scale
            leg.set_pose(sapien.Pose([x - s * ly, y + c * ly, hip_z], _quat_zy(heading_rad, side * swing)))

    def render(self) -> None:
        """Submits one picture per camera (lavapipe renders them while Python goes on)."""
        self.scene.update_render()
        for camera in (*self.cameras, *self.crop_cameras):
            camera.take_picture()

    def read(self, rgb_out: np.ndarray, crop_out: np.ndarray | None = None, mask_out: np.ndarray | None = None
             ) -> np.ndarray:
        """Copies the RGB pictures into ``rgb_out`` and measures the person's mask.

        Args:
            rgb_out: ``(N, H, W, 3)`` uint8 array written in place (SAPIEN's own layout, TorchRL's pixel convention).
            crop_out: ``(N, H, W, 3)`` uint8 array for the crop cameras' pictures (needs ``crop_zoom``).
            mask_out: ``(N, H, W)`` bool array for the person's mask in each camera's picture.

        Returns:
            ``(N,)`` fraction of each image covered by the person.
        """
        fraction = np.empty(self.num_cameras)
        pixels = self.height * self.width
        id_range = self._target_id_range
        for i, camera in enumerate(self.cameras):
            rgb_out[i] = camera.get_picture(self._color_picture)[..., :3]
            seg = camera.get_picture(self._seg_picture)[..., self._seg_channel]
            if id_range is not None:
                person = (seg >= id_range[0]) & (seg <= id_range[1])
            else:
                person = np.isin(seg, self.target_ids)
            if mask_out is not None:
                mask_out[i] = person
            fraction[i] = np.count_nonzero(person) / pixels
        if crop_out is not None:
            if not self.crop_cameras:
                raise ValueError("crop_out given, but this scene has no crop cameras (crop_zoom=None)")
            for i, camera in enumerate(self.crop_cameras):
                crop_out[i] = camera.get_picture(self._color_picture)[..., :3]
        return fraction

    def segmentation(self, camera_index: int) -> np.ndarray:
        """``(H, W)`` bool mask of the person in the last picture of one camera."""
        seg = self.cameras[camera_index].get_picture(self._seg_picture)[..., self._seg_channel]
        return np.isin(seg, self.target_ids)

    def close(self) -> None:
        """Drops every SAPIEN object of this world (the process keeps the render engine)."""
        for name in ("cameras", "crop_cameras", "person", "obstacles", "lamp_heads", "walls", "ground", "sky_material",
                     "lamp_material", "light", "_light_entity", "scene"):
            self.__dict__.pop(name, None)
        self._built = False

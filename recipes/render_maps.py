"""Pictures of the maps: what the four cameras see, and a top-down plan.

For each map writes ``docs/maps/<map>_cameras.png`` (the cameras' images in a 2 x 2 mosaic,
rendered by ``SapienTrackingEnv`` after a few steps of the ``VirtualTracker``) and
``docs/maps/<map>_topdown.png`` (obstacles, walls, camera mounts with their viewing
direction and field of view, the target's route and where it walked).

    python recipes/render_maps.py                      # the built-in maps, 160 x 160 per camera
    python recipes/render_maps.py --maps garden --size 320
    python recipes/render_maps.py --maps examples/maps/warehouse.yaml plaza --scenario-modules examples/maps/plaza.py
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle, Wedge  # noqa: E402

from pamc_torchrl.envs import SapienTrackingEnv, keys  # noqa: E402
from pamc_torchrl.modules import VirtualTracker  # noqa: E402
from pamc_torchrl.world import WorldConfig  # noqa: E402
from pamc_torchrl.training.config import map_label  # noqa: E402
from pamc_torchrl.world.maps import import_scenario_modules  # noqa: E402
from pamc_torchrl.world.scenarios import OBSTACLE_KINDS, OVERHEAD_BOTTOM_M  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
MAPS = ("random_room", "garden", "urban_city")
TRACK_STEPS = 12
"""Tracker steps before the mosaic is taken (cameras centre and zoom on the person)."""
TRAIL_STEPS = 250
"""Steps of the target's walk drawn on the plan."""
_FOV_RADIUS_M = 6.0
_CANOPY_ALPHA = 0.35


def _status(td, i: int) -> str:
    if bool(td[keys.GT_VISIBLE][0, i, 0]):
        return "sees the target"
    return "target occluded" if bool(td[keys.GT_IN_VIEW][0, i, 0]) else "target out of view"


def camera_mosaic(env: SapienTrackingEnv, td, path: Path) -> None:
    """Saves the current images of every camera, two per row."""
    pixels = td[keys.PIXELS][0].numpy()  # (N, H, W, 3)
    n = pixels.shape[0]
    cols = 2
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.4 * rows), squeeze=False)
    pose = td[keys.POSE][0]
    for i, ax in enumerate(axes.flat):
        ax.axis("off")
        if i >= n:
            continue
        ax.imshow(pixels[i], interpolation="nearest")
        ax.set_title(f"camera_{i}: {_status(td, i)}\nzoom {float(pose[i, 5]):.2f}", fontsize=8)
    fig.suptitle(f"{env.scenario.name}: the {n} cameras' views ({env.resolution[1]}x{env.resolution[0]})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _box_corners(center, half, yaw) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half[:2]
    return local @ np.array([[c, s], [-s, c]]) + center[:2]


def top_down(env: SapienTrackingEnv, trail: np.ndarray, path: Path) -> None:
    """Saves the plan of the current world: obstacles, cameras, route and the target's trail."""
    layout = env.world.state.layout[0]
    lay = {name: getattr(layout, name).numpy() for name in (
        "bounds_xy_m", "wall_height_m", "box_center_m", "box_half_size_m", "box_yaw_rad", "box_kind", "box_valid",
        "box_color", "cyl_center_m", "cyl_radius_m", "cyl_z_range_m", "cyl_kind", "cyl_valid", "cyl_color",
        "route_xy_m", "ground_color", "camera_position_m")}
    pose = env.world.pose()[0].numpy()
    rig = env.config.rig
    fig, ax = plt.subplots(figsize=(7, 7))
    x0, x1, y0, y1 = lay["bounds_xy_m"]
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=np.clip(lay["ground_color"], 0, 1), alpha=0.35,
                           edgecolor="k" if lay["wall_height_m"] > 0 else "0.5",
                           linewidth=3 if lay["wall_height_m"] > 0 else 1, linestyle="-" if lay["wall_height_m"] > 0 else "--",
                           label="walls" if lay["wall_height_m"] > 0 else "walkable area"))
    for i in np.flatnonzero(lay["box_valid"]):
        corners = _box_corners(lay["box_center_m"][i], lay["box_half_size_m"][i], float(lay["box_yaw_rad"][i]))
        overhead = lay["box_center_m"][i][2] - lay["box_half_size_m"][i][2] >= OVERHEAD_BOTTOM_M  # a ceiling
        ax.add_patch(Polygon(corners, closed=True, facecolor=np.clip(lay["box_color"][i], 0, 1), edgecolor="k",
                             linewidth=0.6, alpha=_CANOPY_ALPHA if overhead else 1.0, zorder=3 if overhead else 2))
    for i in np.flatnonzero(lay["cyl_valid"]):
        canopy = OBSTACLE_KINDS[int(lay["cyl_kind"][i])] == "canopy"
        ax.add_patch(Circle(lay["cyl_center_m"][i], float(lay["cyl_radius_m"][i]),
                            facecolor=np.clip(lay["cyl_color"][i], 0, 1), edgecolor="k", linewidth=0.6,
                            alpha=_CANOPY_ALPHA if canopy else 1.0, zorder=3 if canopy else 2))
    route = lay["route_xy_m"]
    if len(route):
        loop = np.vstack([route, route[:1]])
        ax.plot(loop[:, 0], loop[:, 1], "--", color="tab:purple", linewidth=1.2, label="target route")
    ax.plot(trail[:, 0], trail[:, 1], "-", color="tab:red", linewidth=1.5, label=f"target, {len(trail)} steps")
    ax.plot(*trail[-1], "o", color="tab:red", markersize=7)
    for i, (x, y, _, _, yaw, zoom) in enumerate(pose):
        half_fov = math.degrees(math.atan(math.tan(math.radians(rig.fov_h_deg)) / zoom))
        ax.add_patch(Wedge((x, y), _FOV_RADIUS_M, yaw - half_fov, yaw + half_fov, color="tab:blue", alpha=0.15,
                           zorder=4))
        ax.annotate("", xy=(x + 2.0 * math.cos(math.radians(yaw)), y + 2.0 * math.sin(math.radians(yaw))),
                    xytext=(x, y), arrowprops=dict(arrowstyle="->", color="tab:blue", linewidth=1.5), zorder=5)
        ax.plot(x, y, "s", color="tab:blue", markersize=7, zorder=5)
        ax.text(x, y, f"  {i}", color="tab:blue", fontsize=9, va="bottom", zorder=5)
    ax.plot([], [], "s", color="tab:blue", label="camera mount, view direction, field of view")
    all_x = np.r_[lay["box_center_m"][lay["box_valid"], 0], pose[:, 0], x0, x1]
    all_y = np.r_[lay["box_center_m"][lay["box_valid"], 1], pose[:, 1], y0, y1]
    pad = 2.0
    ax.set_xlim(all_x.min() - pad, all_x.max() + pad)
    ax.set_ylim(all_y.min() - pad, all_y.max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{env.scenario.name}: top-down plan")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def render_map(scenario: str, size: int, out_dir: Path, seed: int = 0) -> tuple[Path, Path]:
    """Writes both pictures of one map and returns their paths."""
    # Cameras start aimed at the person (no initial error), so the mosaic shows it.
    config = WorldConfig(init_pitch_noise_deg=0.0, init_yaw_noise_deg=0.0)
    env = SapienTrackingEnv(scenario, resolution=(size, size), seed=seed, config=config, early_termination=False)
    tracker = VirtualTracker.from_env(env)
    td = env.reset()
    trail = [env.world.state.target.position_m[0, :2].numpy().copy()]
    for _ in range(TRACK_STEPS):
        td = env.step(tracker(td))["next"]
        trail.append(env.world.state.target.position_m[0, :2].numpy().copy())
    mosaic = out_dir / f"{map_label(scenario)}_cameras.png"
    camera_mosaic(env, td, mosaic)
    for _ in range(TRAIL_STEPS - TRACK_STEPS):
        td = env.step(tracker(td))["next"]
        trail.append(env.world.state.target.position_m[0, :2].numpy().copy())
    plan = out_dir / f"{map_label(scenario)}_topdown.png"
    top_down(env, np.asarray(trail), plan)
    env.close()
    return mosaic, plan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=list(MAPS))
    parser.add_argument("--size", type=int, default=160, help="pixels per camera image (square)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "maps")
    parser.add_argument("--scenario-modules", nargs="*", default=[],
                        help="modules (or .py files) that register your maps; --maps may then name them")
    args = parser.parse_args()
    import_scenario_modules(args.scenario_modules)
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    for scenario in args.maps:
        for path in render_map(scenario, args.size, args.out, args.seed):
            print(f"wrote {path}")


if __name__ == "__main__":
    main()

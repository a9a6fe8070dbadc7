"""Do the rendered and the analytic worlds agree? SapienTrackingEnv vs PoseTrackingEnv.

Both envs are seeded alike and fed the same actions (the ``VirtualTracker``'s, computed on
the SAPIEN env's observation, which only reads poses and angle errors), with early
termination off so that episodes have the same length in both. Checks, per step, that the
camera poses and the target position are identical, and counts the camera-steps where the
visible label from the rendered segmentation (mask > ``min_visible_fraction`` of the image)
agrees with the analytic one (silhouette estimate times the unoccluded fraction of the body
sample points). Disagreements are sorted by cause:

* ``size``: both see some of the person, but only one is above the threshold (the analytic
  silhouette ``height x body_width`` is only an estimate of the rendered person's area);
* ``frame_edge``: the aim point is outside the field of view and part of the body is inside
  (or the reverse): three sample points cannot follow a body cut by the image border;
* ``occluder_edge``: in view, and an obstacle hides the sample points but not all of the
  body (or the reverse).

``area_ratio`` is the median of rendered / analytic fraction over camera-steps where the
analytic estimate has every sample point in view and unoccluded: 1.0 would mean the
analytic silhouette has the rendered person's size.

    python recipes/sapien_consistency.py --episodes 20 --steps 500
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

import torch
from torchrl.envs.utils import step_mdp

from pamc_torchrl.envs import PoseTrackingEnv, SapienTrackingEnv, keys
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.world import TargetConfig, WorldConfig
from pamc_torchrl.world.maps import import_scenario_modules

__all__ = ["visibility_agreement"]

_FULL_VIEW_TOLERANCE = 1e-4
"""Relative tolerance for "the analytic fraction is the whole silhouette" (all points seen)."""


def _analytic_area(pose: torch.Tensor, error_deg: torch.Tensor, distance_m: torch.Tensor, height_m: float,
                   width_m: float, tan_h0: float, tan_v0: float) -> torch.Tensor:
    """The analytic silhouette fraction with every sample point seen (``area`` in ``TrackingWorld.measure``)."""
    pitch = torch.deg2rad(pose[..., 3])
    target_pitch = pitch + torch.deg2rad(error_deg[..., 0])
    d_yaw = torch.deg2rad(error_deg[..., 1])
    cos_angle = torch.cos(pitch) * torch.cos(target_pitch) * torch.cos(d_yaw) + torch.sin(pitch) * torch.sin(target_pitch)
    depth = (distance_m * cos_angle).clamp_min(0.1)
    zoom = pose[..., 5]
    return (height_m * width_m / (4 * depth * depth * (tan_h0 / zoom) * (tan_v0 / zoom))).clamp(max=1.0)


def visibility_agreement(scenario: str, episodes: int, steps: int, resolution: tuple[int, int] = (80, 80),
                         seed: int = 0, num_cameras: int = 4, config: WorldConfig | None = None) -> dict:
    """Runs both envs side by side and compares them.

    Args:
        scenario: map name.
        episodes: episodes (each starts with a reset of both envs).
        steps: steps per episode.
        resolution: SAPIEN image size ``(height, width)``.
        seed: seed of both envs.
        num_cameras: cameras per world.
        config: task constants of both envs (default ``WorldConfig()``), e.g. to try other
            silhouette constants.

    Returns:
        A dict: ``camera_steps``, ``agreement`` (fraction), ``identical_poses`` and
        ``identical_targets`` (bools), ``disagreements`` by cause and direction,
        ``area_ratio`` (median rendered / analytic fraction when fully seen), ``seconds``.
    """
    start = time.perf_counter()
    sapien_env = SapienTrackingEnv(scenario, num_cameras=num_cameras, resolution=resolution, seed=seed,
                                   max_steps=steps, early_termination=False, config=config)
    pose_env = PoseTrackingEnv(scenario, num_envs=1, num_cameras=num_cameras, seed=seed, max_steps=steps,
                               early_termination=False, config=config)
    tracker = VirtualTracker.from_env(sapien_env)
    cfg = sapien_env.config
    tan_h0, tan_v0 = math.tan(math.radians(cfg.rig.fov_h_deg)), math.tan(math.radians(cfg.rig.fov_v_deg))
    threshold = cfg.min_visible_fraction
    same_pose = same_target = True
    counts = {"agree": 0, "total": 0}
    causes: dict[str, int] = {}
    ratios: list[float] = []
    for _ in range(episodes):
        ts, tp = sapien_env.reset(), pose_env.reset()
        height = float(sapien_env.world.state.layout.target_height_m[0])
        for t in range(steps + 1):
            same_pose &= torch.equal(ts[keys.POSE], tp[keys.POSE])
            same_target &= torch.equal(ts[keys.GT_TARGET_POSITION], tp[keys.GT_TARGET_POSITION])
            vis_s, vis_p = ts[keys.GT_VISIBLE][..., 0], tp[keys.GT_VISIBLE][..., 0]
            frac_s, frac_p = ts[keys.GT_VISIBLE_FRACTION][..., 0], tp[keys.GT_VISIBLE_FRACTION][..., 0]
            in_view = tp[keys.GT_IN_VIEW][..., 0]
            area = _analytic_area(tp[keys.POSE], tp[keys.GT_ERROR], tp[keys.GT_DISTANCE][..., 0], height,
                                  cfg.target.body_width_m * cfg.target.silhouette_fill, tan_h0, tan_v0)
            full = (frac_p - area).abs() <= _FULL_VIEW_TOLERANCE * area
            ratios += (frac_s[full & (frac_s > 0)] / frac_p[full & (frac_s > 0)]).tolist()
            counts["total"] += vis_s.numel()
            counts["agree"] += int((vis_s == vis_p).sum())
            for i in torch.nonzero(vis_s != vis_p).tolist():
                i = tuple(i)
                direction = "rendered_only" if bool(vis_s[i]) else "analytic_only"
                if float(frac_s[i]) > 0 and float(frac_p[i]) > 0:
                    cause = "size"

                elif not bool(in_view[i]):
                    cause = "frame_edge"
                else:
                    cause = "occluder_edge"
                causes[f"{cause}/{direction}"] = causes.get(f"{cause}/{direction}", 0) + 1
            if t == steps:
                break
            tracker(ts)
            tp.set(keys.ACTION, ts[keys.ACTION].clone())
            ts, tp = step_mdp(sapien_env.step(ts)), step_mdp(pose_env.step(tp))
    sapien_env.close()
    return {
        "scenario": scenario, "episodes": episodes, "steps": steps, "resolution": list(resolution),
        "camera_steps": counts["total"], "agreement": counts["agree"] / counts["total"],
        "identical_poses": bool(same_pose), "identical_targets": bool(same_target),
        "disagreements": dict(sorted(causes.items())),
        "area_ratio": statistics.median(ratios) if ratios else float("nan"),
        "seconds": time.perf_counter() - start,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="+", default=["random_room", "garden", "urban_city"])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--resolution", type=int, default=80)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=None, help="write the results as JSON here")
    parser.add_argument("--scenario-modules", nargs="*", default=[],
                        help="modules (or .py files) that register your maps; --scenarios may then name them")
    args = parser.parse_args()
    import_scenario_modules(args.scenario_modules)
    torch.set_num_threads(1)
    results = []
    for scenario in args.scenarios:
        r = visibility_agreement(scenario, args.episodes, args.steps, (args.resolution, args.resolution), args.seed)
        results.append(r)
        print(f"{scenario:12s} agreement {r['agreement']:.4f} over {r['camera_steps']} camera-steps; "
              f"identical poses {r['identical_poses']}, targets {r['identical_targets']}; "
              f"rendered/analytic area {r['area_ratio']:.2f}; {r['disagreements']} ({r['seconds']:.0f} s)",
              flush=True)
    if args.output:
        args.output.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()

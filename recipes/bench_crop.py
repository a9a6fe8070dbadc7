"""What the crop switcher costs: the full system's steps with and without the crop, in the same run.

Eight loops, interleaved in each repeat so that they share the machine's state, each a deterministic
``env.rollout`` of the full system (vision controller, switcher, pose controller with LastSeenMemory):

* ``baseline``: an 80x80 view per camera and the vision file's own psi switcher, no crop;
* ``crop``: the env also renders each camera's centre at ``crop_zoom`` x (a co-mounted camera,
  ``("agents", "crop")``) and :class:`~pamc_torchrl.modules.switchers.CropSwitcher` classifies it;
* ``crop_lean``: ``crop`` storing no images (:func:`~pamc_torchrl.evaluation.rollouts.rollout_without`
  with ``IMAGE_KEYS``), as the evaluations and the switcher's data collection do;
* ``crop_still``: ``crop_lean`` with :class:`~pamc_torchrl.modules.switchers.StillViewGate` after the switcher
  (its kept images ride in the TensorDict and are not stored);
* ``shipped``: ``crop_still`` with the shipped switcher's layout, an
  :class:`~pamc_torchrl.modules.switchers.EnsembleSwitcher` of the psi switcher and three crop switchers;
* ``five``: ``shipped`` with a :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` on the view as a fifth member;
* ``mask``: the :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` alone with StillViewGate, no crop rendered
  (an earlier release's layout);
* ``mask_min``: two :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` modules combined by ``min`` with
  StillViewGate, no crop rendered (the release's layout).

Memory is the stored rollout's tensor bytes per world-step (exact, not timed), also scaled to a
30-world, 500-step validation evaluation.

The modules have the shipped architectures with fresh weights (the cost does not depend on them).
Rows report world-steps/s (median of ``repeats`` runs after one warm-up) and the ratio to the baseline.

    python recipes/bench_crop.py --repeats 5 --steps 60
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import torch
from tensordict.nn import InteractionType, set_interaction_type

from pamc_torchrl.modules import LearnedSwitcher, PoseController, VisionController, VisionControllerConfig
from pamc_torchrl.modules.switchers import CropSwitcher, EnsembleSwitcher, MaskSwitcher
from pamc_torchrl.modules.systems import freeze
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, make_base_env, make_tracking_env, rollout_without
from pamc_torchrl.training.system import SYSTEM_FILE, SystemParts, compose_system, load_system_spec

__all__ = ["benchmark_crop"]


def benchmark_crop(scenario: str = "families", num_envs: int = 4, steps: int = 60, repeats: int = 5,
                   crop_zoom: float = 2.0, resolution: Sequence[int] = (80, 80), num_cameras: int = 4,
                   seed: int = 0, print_rows: bool = True) -> list[dict]:
    """World-steps/s of the full system without and with the crop switcher.

    Args:
        scenario: map of the worlds.
        num_envs: worlds per env.
        steps: steps per timed rollout.
        repeats: timed rollouts per variant (rows hold medians).
        crop_zoom: the crop's magnification.
        resolution: ``(H, W)`` of the view and of the crop.
        num_cameras: cameras per world.
        seed: env seed (both variants drive the same worlds).
        print_rows: print one line per row.

    Returns:
        One dict per variant: ``world_steps_per_s``, ``over_baseline`` (speed ratio), ``runs_s``,
        ``rollout_bytes_per_world_step`` and ``rollout_gib_30x500`` (the stored rollout's size).
    """
    torch.manual_seed(seed)
    resolution = (int(resolution[0]), int(resolution[1]))
    vision = freeze(VisionController(VisionControllerConfig(image_size=resolution)))
    pose = freeze(PoseController())
    def crop_switcher() -> CropSwitcher:
        return CropSwitcher(feature_size=vision.config.hidden_size, crop_zoom=crop_zoom, image_size=resolution)

    own = LearnedSwitcher(feature_size=vision.config.hidden_size)
    four = [own, crop_switcher(), crop_switcher(), crop_switcher()]
    switchers = {"baseline": freeze(own), "crop": freeze(crop_switcher()),
                 "shipped": freeze(EnsembleSwitcher(four).eval()),
                 "five": freeze(EnsembleSwitcher([*four, MaskSwitcher(image_size=resolution)]).eval()),
                 "mask": freeze(MaskSwitcher(image_size=resolution).eval()),
                 "mask_min": freeze(EnsembleSwitcher([MaskSwitcher(image_size=resolution),
                                                      MaskSwitcher(image_size=resolution)], reduce="min").eval())}
    # (switcher, keys left out of the stored rollout, StillViewGate after the switcher)
    variants = {"baseline": ("baseline", (), False), "crop": ("crop", (), False),
                "crop_lean": ("crop", IMAGE_KEYS, False), "crop_still": ("crop", IMAGE_KEYS, True),
                "shipped": ("shipped", IMAGE_KEYS, True), "five": ("five", IMAGE_KEYS, True),
                "mask": ("mask", IMAGE_KEYS, True), "mask_min": ("mask_min", IMAGE_KEYS, True)}
    # the shipped system's composition (its memory and gates), with these modules; StillViewGate on or off
    shipped = load_system_spec(Path(__file__).resolve().parents[1] / SYSTEM_FILE)
    compositions = {True: shipped, False: replace(shipped, gates=replace(shipped.gates, still_view=None))}
    loops = {}
    stored = {}
    envs = []
    for name, (switcher_name, exclude, still_view) in variants.items():
        switcher = switchers[switcher_name]
        base = make_base_env("sapien", scenario, num_envs=num_envs, num_cameras=num_cameras, max_steps=10 * steps,
                             seed=seed, resolution=resolution, early_termination=False,
                             crop_zoom=getattr(switcher, "crop_zoom", None))  # rendered for a switcher that reads it
        policy = compose_system(compositions[still_view], base, SystemParts(vision, switcher, pose, {}))
        env = make_tracking_env(base, policy)
        envs.append(env)

        def loop(name=name, env=env, policy=policy, exclude=exclude):
            with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
                rollout = rollout_without(env, policy, steps, exclude)
            stored[name] = sum(v.numel() * v.element_size() for v in rollout.values(True, True))

        loops[name] = loop
    for fn in loops.values():  # warm-up: shaders, first reset, allocations
        fn()
    runs = {name: [] for name in loops}
    for _ in range(repeats):
        for name, fn in loops.items():
            start = time.perf_counter()
            fn()
            runs[name].append(time.perf_counter() - start)
    for env in envs:
        env.close()
    med = {name: statistics.median(t) for name, t in runs.items()}
    rows = [{"suite": "crop", "variant": name, "scenario": scenario, "num_envs": num_envs, "steps": steps,
             "repeats": repeats, "resolution": list(resolution), "crop_zoom": crop_zoom,
             "world_steps_per_s": num_envs * steps / med[name], "over_baseline": med["baseline"] / med[name],
             "runs_s": runs[name], "rollout_bytes_per_world_step": stored[name] / (num_envs * steps),
             "rollout_gib_30x500": stored[name] / (num_envs * steps) * 30 * 500 / 2**30} for name in loops]
    if print_rows:
        for r in rows:
            print(f"crop {r['variant']:10s} {r['world_steps_per_s']:6.1f} world-steps/s  "
                  f"x{r['over_baseline']:.2f} of the baseline's speed  stored rollout "
                  f"{r['rollout_gib_30x500']:5.2f} GiB for 30 worlds x 500 steps", flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="families")
    parser.add_argument("--num-envs", type=int, default=4)
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--crop-zoom", type=float, default=2.0)
    parser.add_argument("--output", type=Path, default=None, help="write the rows as JSON here")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = benchmark_crop(args.scenario, args.num_envs, args.steps, args.repeats, args.crop_zoom)
    if args.output:
        args.output.write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()

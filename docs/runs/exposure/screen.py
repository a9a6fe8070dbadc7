"""The exposure study's open-loop screen: the shipped switcher's recall and specificity on raw and exposed views.

Rolls release 0.11 (``checkpoints/system.yaml`` without its ``switcher.exposure``) on SAPIEN for each ``scenario:seed`` (4 worlds x 300 steps, 4
cameras, 80x80), keeps every camera-step's view and ground-truth visibility (cached in ``--cache``), then scores the
shipped switcher on the views as rendered and through :func:`~pamc_torchrl.modules.switchers.auto_exposure` at each
``--targets`` mean (``--max-gain``). Prints one line per set and the means; writes ``--output`` (JSON).

    .venv/bin/python docs/runs/exposure/screen.py car_park:4242 car_park:5151 office:4242 square:4242 \\
        square:1000000 open_lot:1000000 low_room:1000000 hall:1000000 --output docs/runs/exposure/screen.json
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict
from tensordict.nn import InteractionType, set_interaction_type

from pamc_torchrl import load_system
from pamc_torchrl.envs import SapienTrackingEnv, keys
from pamc_torchrl.evaluation.rollouts import make_tracking_env
from pamc_torchrl.modules.switchers import auto_exposure
from pamc_torchrl.training.system import SYSTEM_FILE, load_system_parts, load_system_spec


def release_0_11():
    """Release 0.11's system: the system file with the switcher reading the views as rendered."""
    spec = load_system_spec(SYSTEM_FILE)
    return replace(spec, switcher=replace(spec.switcher, exposure=None))


def collect(scenario: str, seed: int, cache: Path, worlds: int = 4, steps: int = 300) -> dict[str, np.ndarray]:
    """Views and visibility of release 0.11's rollout on ``worlds`` worlds of ``scenario`` (cached)."""
    path = cache / f"{scenario}_{seed}.npz"
    if not path.exists():
        base = SapienTrackingEnv(scenario, num_envs=worlds, num_cameras=4, resolution=(80, 80), seed=seed,
                                 max_steps=500, early_termination=False)
        policy = load_system(release_0_11(), base)
        with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
            td = make_tracking_env(base, policy).rollout(steps, policy, break_when_any_done=False)
        base.close()
        cache.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, pixels=td.get(keys.PIXELS).numpy(), visible=td.get(keys.GT_VISIBLE).numpy())
    data = np.load(path)
    return {"pixels": data["pixels"].reshape(-1, 1, 80, 80, 3), "visible": data["visible"].reshape(-1) > 0}


def probabilities(switcher, pixels: np.ndarray, batch: int = 512) -> np.ndarray:
    """The switcher's probability per camera-step (``pixels``: ``(M, 1, H, W, 3)`` uint8)."""
    out = []
    with torch.no_grad():
        for i in range(0, len(pixels), batch):
            views = torch.as_tensor(pixels[i:i + batch])
            out.append(switcher(TensorDict({keys.PIXELS: views}, batch_size=[len(views)]))
                       .get(keys.SWITCH_PROB).reshape(-1).numpy())
    return np.concatenate(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sets", nargs="+", help="scenario:seed pairs")
    parser.add_argument("--targets", type=float, nargs="+", default=[140.0, 160.0])
    parser.add_argument("--max-gain", type=float, default=4.0)
    parser.add_argument("--cache", type=Path, default=Path("runs/exposure/screen"))
    parser.add_argument("--output", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(2)  # one thread is several times slower here (its time goes to the kernel)
    parts = load_system_parts(release_0_11(), with_pose=False)
    threshold = parts.switcher.threshold
    variants = ["raw"] + [f"{t:g}" for t in args.targets]
    results: dict[str, dict[str, dict[str, float]]] = {}
    for item in args.sets:
        scenario, seed = item.rsplit(":", 1)
        data = collect(scenario, int(seed), args.cache)
        visible, row = data["visible"], {}
        for name in variants:
            pixels = data["pixels"] if name == "raw" else auto_exposure(
                torch.as_tensor(data["pixels"]), float(name), args.max_gain).numpy()
            p = probabilities(parts.switcher, pixels) > threshold
            row[name] = {"recall": float(p[visible].mean()), "specificity": float((~p[~visible]).mean()),
                         "mean_luminance": float(pixels.mean()), "camera_steps": int(len(p))}
        results[item] = row
        print(item, " | ".join(f"{n} {r['recall']:.3f} / {r['specificity']:.3f}" for n, r in row.items()), flush=True)
    for name in variants:
        recall = np.mean([r[name]["recall"] for r in results.values()])
        drop = max(r["raw"]["specificity"] - r[name]["specificity"] for r in results.values())
        print(f"{name}: mean recall {recall:.3f}, largest specificity drop {drop:.3f}")
    if args.output is not None:
        args.output.write_text(json.dumps({"max_gain": args.max_gain, "threshold": threshold, "sets": results},
                                          indent=1) + "\n")


if __name__ == "__main__":
    main()

"""Does the pose side hold when the seeing cameras are not centred? The pose env with imperfect seeing cameras.

    .venv/bin/python docs/runs/search_zoom/pose_env_noise.py SYSTEM OUT.json SIGMA_DEG [SIGMA_DEG ...] \
        [--generators=a,b] [--worlds=20] [--seed=4242] [--correlation_steps=20] [--zoom_sigma=0]

The phase-1 system of the pose env (occlusion labels; the system file's pose controller and memory on the blind
cameras), but the seeing cameras are driven by the greedy tracker on a corrupted error: the truth plus a per-camera
offset that follows an AR(1) process of standard deviation ``SIGMA_DEG`` on pitch and yaw and correlation time
``correlation_steps`` (a vision controller that keeps the person off centre for a while), and with ``zoom_sigma`` the
zoom it steers to is the reward's plus such an offset too (the rendered vision controller's zoom is 0.35 off the
reward's on average, the greedy tracker's 0.13: ``compare.py``). ``SIGMA_DEG`` 0 is the
pose env's usual row. Writes each generator's Mean Error and Success per sigma.
"""

from __future__ import annotations

import json
import math
import sys

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.metrics import tracking_metrics
from pamc_torchrl.evaluation.rollouts import deterministic_rollout, make_base_env
from pamc_torchrl.modules.oracle import greedy_actions
from pamc_torchrl.modules.policy import SwitchGatedPolicy
from pamc_torchrl.modules.switchers import RandomSwitcher
from pamc_torchrl.training.system import load_system_parts, load_system_spec, pose_env_side


VALIDATION = ("office", "car_park", "open_lot", "tall_rows", "hall", "square", "street", "courtyard", "corridor",
              "market")


class OffsetTracker(TensorDictModuleBase):
    """Greedy tracker on the true error plus an AR(1) offset per camera (deg)."""

    def __init__(self, rig, reward, sigma_deg: float, correlation_steps: float, seed: int,
                 zoom_sigma: float = 0.0) -> None:
        super().__init__()
        self.rig, self.reward = rig, reward
        self.sigma, self.rho = float(sigma_deg), math.exp(-1.0 / max(correlation_steps, 1e-6))
        self.gen = torch.Generator().manual_seed(seed)
        self.zoom_sigma = float(zoom_sigma)
        self.offset: torch.Tensor | None = None
        self.in_keys = [keys.POSE, keys.GT_ERROR, keys.GT_EXPECTED_ZOOM, keys.IS_INIT]
        self.out_keys = [keys.VISION_ACTION]

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        pose, error, zoom = td.get(keys.POSE), td.get(keys.GT_ERROR), td.get(keys.GT_EXPECTED_ZOOM)
        scale = torch.tensor([self.sigma, self.sigma, self.zoom_sigma])
        error = torch.cat([error, zoom.reshape(*error.shape[:-1], 1)], dim=-1)
        draw = torch.randn(error.shape, generator=self.gen) * scale
        if self.offset is None or self.offset.shape != error.shape:
            self.offset = draw
        else:
            self.offset = self.rho * self.offset + math.sqrt(1 - self.rho ** 2) * draw
        start = td.get(keys.IS_INIT).reshape(*error.shape[:-2], 1, 1).bool()
        self.offset = torch.where(start, draw, self.offset)
        noisy = error + self.offset
        td.set(keys.VISION_ACTION, greedy_actions(pose, noisy[..., :2], noisy[..., 2:].clamp(*self.rig.zoom_range),
                                                  self.rig, self.reward))
        return td


def run(spec, parts, generator: str, worlds: int, seed: int, sigma: float, correlation: float,
        zoom_sigma: float = 0.0) -> dict:
    base = make_base_env("pose", generator, num_envs=worlds, num_cameras=4, max_steps=500, seed=seed,
                         early_termination=False)
    side = pose_env_side(spec, parts, base.config)
    switcher = RandomSwitcher(4, mode="occlusion", seed=seed + 1)
    tracker = OffsetTracker(base.config.rig, base.config.reward, sigma, correlation, seed + 2, zoom_sigma)
    policy = SwitchGatedPolicy(tracker, switcher, side)
    m = tracking_metrics(deterministic_rollout(base, policy, 500))
    by = m.get("per_controller", {})
    return {"mean_error_deg": m["mean_error_deg"], "success_rate": m["success_rate"],
            "blind_error_deg": by.get("pose", {}).get("mean_error_deg"),
            "seeing_error_deg": by.get("vision", {}).get("mean_error_deg"),
            "per_world": m["per_world"]["mean_error_deg"]}


def main(argv: list[str]) -> None:
    options = dict(a[2:].split("=", 1) for a in argv if a.startswith("--"))
    system, out, *sigmas = [a for a in argv if not a.startswith("--")]
    generators = options.get("generators", ",".join(VALIDATION)).split(",")
    worlds, seed = int(options.get("worlds", 20)), int(options.get("seed", 4242))
    correlation = float(options.get("correlation_steps", 20))
    zoom_sigma = float(options.get("zoom_sigma", 0.0))
    spec = load_system_spec(system)
    parts = load_system_parts(spec)
    torch.set_num_threads(1)
    results: dict = {"worlds": worlds, "seed": seed, "correlation_steps": correlation, "zoom_sigma": zoom_sigma,
                     "runs": {}}
    for sigma in map(float, sigmas):
        row = {g: run(spec, parts, g, worlds, seed, sigma, correlation, zoom_sigma) for g in generators}
        mean = sum(r["mean_error_deg"] for r in row.values()) / len(row)
        results["runs"][str(sigma)] = {"mean_error_deg": mean, "generators": row}
        print(f"sigma {sigma:g} deg: {mean:.2f} | " + " ".join(f"{g} {r['mean_error_deg']:.2f} (blind {r['blind_error_deg']:.2f})"
                                                       for g, r in row.items()),
              flush=True)
        with open(out, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])

"""One validation world step by step under two systems: who sees, how far off, and what the zoom does.

    python docs/runs/zoom_governor/lost_world.py [--scenario=street] [--world=4] [--every=10] [--episodes=30]

Runs the validation block's batch of ``--scenario`` (seed 1,000,000, ``--episodes`` worlds, 500 steps, running on
after a loss: a world's walk depends on its batch, so the batch is the block's) under release 0.12's system and the
governor's (``systems/tolerance0.5.yaml``), and prints for world ``--world`` every ``--every`` steps: the cameras
called seeing, the cameras that truly see, the mean error, and for the cameras called seeing their zoom, the
reward's zoom at the true distance and the zoom the governor asks for (from poses and labels).
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from pamc_torchrl import load_system_spec
from pamc_torchrl.envs import keys
from pamc_torchrl.modules.zoom_governor import ZoomGovernor
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.world.reward import expected_zoom
from pamc_torchrl.world.simulation import WorldConfig

REPO = Path(__file__).resolve().parents[3]
SYSTEMS = {"release_0.12": REPO / "checkpoints" / "system.yaml",
           "governor": Path(__file__).resolve().parent / "systems" / "tolerance0.5.yaml"}


def options(args: list[str]) -> dict[str, str]:
    allowed = {"scenario": "street", "world": "4", "every": "10", "episodes": "30"}
    got = dict(allowed)
    for a in args:
        name, _, value = a.removeprefix("--").partition("=")
        if name not in allowed or not value:
            raise SystemExit(f"unknown option {a!r}: allowed --{'=, --'.join(allowed)}=")
        got[name] = value
    return got


def timeline(rollout, world: int, every: int) -> list[str]:
    config = WorldConfig()
    governor = ZoomGovernor(0.5, rig=config.rig, reward=config.reward)
    td = rollout[world]
    pose = td.get(keys.POSE)  # (T, N, 6)
    label = td.get(keys.SWITCH_LABEL).reshape(pose.shape[:-1]) > 0.5
    visible = td.get(keys.GT_VISIBLE).reshape(pose.shape[:-1]) > 0.5
    error = td.get(("next", *keys.GT_ERROR)).abs().mean(-1).reshape(pose.shape[:-1])  # the metric's per camera
    truth = td.get(keys.GT_EXPECTED_ZOOM).reshape(pose.shape[:-1])
    distance, known, _ = governor.distance_from_axes(pose, label)
    wanted = expected_zoom(distance, config.reward, config.rig.zoom_range)
    lines = []
    for t in range(0, pose.shape[0], every):
        cams = [i for i in range(pose.shape[1]) if label[t, i]]
        zooms = " ".join(f"c{i}:{pose[t, i, 5]:.2f}/{truth[t, i]:.2f}/{wanted[t, i]:.2f}{'' if known[t, i] else '?'}"
                         for i in cams)
        lines.append(f"  step {t:3d}  called {''.join('S' if s else '.' for s in label[t])}  "
                     f"true {''.join('V' if v else '.' for v in visible[t])}  error {error[t].mean():6.2f}  {zooms}")
    return lines


def main(args: list[str]) -> None:
    opt = options(args)
    world, every = int(opt["world"]), int(opt["every"])
    print(f"{opt['scenario']} world {world} (batch of {opt['episodes']}, seed 1000000); zoom columns: "
          "camera:zoom/reward's at the true distance/governor's ('?': no estimate)")
    for name, path in SYSTEMS.items():
        metrics, rollout = evaluate_system("ours", load_system_spec(path), opt["scenario"],
                                           episodes=int(opt["episodes"]), seed=1_000_000, max_steps=500,
                                           num_cameras=4, return_rollout=True, early_termination=False)
        err = rollout.get(("next", *keys.GT_ERROR))[world].abs().mean()
        print(f"{name}: batch {metrics['mean_error_deg']:.2f} deg; world {world} {float(err):.2f} deg")
        print("\n".join(timeline(rollout, world, every)))


if __name__ == "__main__":
    torch.set_num_threads(1)
    main(sys.argv[1:])

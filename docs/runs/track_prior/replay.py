"""The memory replayed open loop on :mod:`trace` files, at several track-prior weights.

    python docs/runs/track_prior/replay.py TRACE.pt [TRACE.pt ...]

Feeds the traced poses and labels through :class:`~pamc_torchrl.modules.memory.LastSeenMemory` (no motion cue) and
reports, on the steps where the memory drives (nobody called seeing for ``min_unseen_steps`` or more), the angle
between each camera's line to the memory's point (the last estimate held after the horizon) and its line to the
person. The cameras move as they did in the trace, so this ranks estimators; it does not replace a closed-loop run.
"""

from __future__ import annotations

import sys

import torch
from estimate_error import load

from pamc_torchrl.modules import HoldStill, LastSeenMemory
from pamc_torchrl.modules.baselines import TYPICAL_AIM_HEIGHT_M
from pamc_torchrl.world.geometry import angle_error_deg, direction_angles_deg

WEIGHTS = (0.0, 0.03, 0.1, 0.3, 1.0, 3.0)


def aim_error(t: dict[str, torch.Tensor], weight: float, **memory_options) -> torch.Tensor:
    """Mean aim error (deg) of the memory's point over the camera-steps where the memory drives (``memory_options``:
    more :class:`~pamc_torchrl.modules.memory.LastSeenMemory` keywords)."""
    pose, label = t["pose"], t["label"].squeeze(-1) > 0.5
    person = t["person"].clone()
    person[..., 2] = TYPICAL_AIM_HEIGHT_M
    memory = LastSeenMemory(HoldStill(), track_prior_weight=weight, **memory_options)
    state = memory.start_state(pose[:, 0])
    errors = []
    for step in range(pose.shape[1]):
        state, point = memory.update(state, pose[:, step], label[:, step])
        unseen = state[:, 6]
        aim = torch.where((unseen > memory.horizon_steps)[:, None], state[:, :3], point)
        cameras = pose[:, step, :, :3]
        error = angle_error_deg(*direction_angles_deg(cameras, aim[:, None]), *direction_angles_deg(
            cameras, person[:, step, None])).abs().mean(-1).mean(-1)
        drives = ~label[:, step].any(-1) & (unseen >= memory.min_unseen_steps) & (state[:, 7] > 0.5)
        errors.append(error[drives])
    return torch.cat(errors)


def main(paths: list[str]) -> None:
    t = load(paths)
    for weight in WEIGHTS:
        e = aim_error(t, weight)
        print(f"track_prior_weight {weight}: aim error {e.mean():.2f} deg (median {e.median():.2f}) on {e.numel()} steps")


if __name__ == "__main__":
    main(sys.argv[1:])

"""Do false "seeing" labels point away from where the memory expects the person? (open loop, on traces)

    python docs/runs/min_range/false_seeing.py TRACE.pt [TRACE.pt ...]

``TRACE.pt``: ``../track_prior/trace.py`` files. For the camera-steps called seeing while the memory holds a sighted
estimate, compares the angle between the camera's axis and the memory's expected point (the last state moved on at
its velocity) for cameras that truly see and for those that do not, and the share an angle gate would refuse.
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "track_prior"))

from estimate_error import load  # noqa: E402

from pamc_torchrl.world.geometry import angle_error_deg, direction_angles_deg  # noqa: E402


def main(paths: list[str]) -> None:
    t = load(paths)
    pose, memory = t["pose"], t["memory"]
    label, visible = t["label"].squeeze(-1) > 0.5, t["visible"].squeeze(-1) > 0.5
    before = torch.cat([torch.zeros_like(memory[:, :1]), memory[:, :-1]], dim=1)
    expected = before[..., 0:3] + before[..., 3:6] * (before[..., 6:7] + 1.0)
    tracked = ((before[..., 7] > 0.5) & (before[..., 8] < 0.5))[..., None].expand_as(label)
    pitch, yaw = direction_angles_deg(pose[..., :3], expected[..., None, :])
    angle = angle_error_deg(pose[..., 3], pose[..., 4], pitch, yaw).abs().mean(-1)
    called = label & tracked
    alone = called & (label.sum(-1, keepdim=True) == 1)
    for name, pool in (("all", called), ("alone", alone)):
        true, false = angle[pool & visible], angle[pool & ~visible]
        print(f"{name}: {false.numel()} false of {pool.sum()} called seeing ({false.numel() / pool.sum():.1%}); angle "
              f"to the expected point, median true {true.median():.1f} deg, false {false.median():.1f} deg")
        for threshold in (10, 15, 20, 30):
            print(f"  a {threshold} deg gate refuses {(false > threshold).float().mean():.1%} of the false, "
                  f"{(true > threshold).float().mean():.1%} of the true")


if __name__ == "__main__":
    main(sys.argv[1:])

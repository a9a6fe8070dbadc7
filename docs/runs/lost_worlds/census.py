"""How worlds get lost: the step at which no camera has the person in view any more, and who let go of them.

    .venv/bin/python docs/runs/lost_worlds/census.py SYSTEM RECORDS.csv MIN_ERROR OUT.csv [GENERATOR ...] \
        [--variant=gt_gate] [--column=gt_gate_mean_error_deg]

Reruns ``SYSTEM`` (a system file) on the batches of ``RECORDS.csv`` (a failure-finder ``records.csv``) that hold a
world above ``MIN_ERROR`` deg, each whole batch as the file holds it (a world's run depends on the size of its batch:
the same seed and index in a batch of another size is another walk), 500 steps, and writes one row per
world (only the named generators' batches, if any are named): its Mean Error, the share of steps in which no camera has the person in its field of view (``gt_in_view``,
occlusion ignored), the first *loss* (the first step of the first run of >= ``LOSS_STEPS`` such steps) and, at the
last step before it with some camera in view, who held those cameras:

* ``vision``: at least one of them was driven by the vision controller (it was called seeing), and still the
  person left every view;
* ``gate``: all were driven by the pose side although the person was visible in one of them (the gate missed);
* ``hidden``: all were driven by the pose side and the person was hidden in all of them (occluded, only in view).

Where the world's error comes from, as shares of its summed camera-step error: ``vision_in`` (driven by the vision
controller, person in view), ``vision_out`` (driven by the vision controller, person out of view: a false
"seeing"), ``pose_in`` (driven by the pose side, person in view), ``pose_out_seen`` (driven by the pose side, out of
view, while another camera of the world has the person in view: the pose side did not bring it over; split into
``pose_out_told``, where one of those in-view cameras was driven by the vision controller, so that the pose
controller was told where the person is, and ``pose_out_untold``, where none was, itself split into
``pose_out_missed``, where one of the in-view cameras had the person visible, unhidden, so the gate missed, and
``pose_out_hidden``, where the person was hidden in all of them) and
``pose_out_lost`` (out of every view); and ``one_in_view_share``, the steps with exactly one camera in view.

``--variant`` runs one of ``compose_system``'s variants instead of the system (``gt_gate``: the true visibility
labels the cameras), and ``--column`` picks the records' column that selects the batches. ``vision_drops`` counts
the steps at which a vision-driven camera with the person in view has them out of view at the next step.

It also writes, over the lost steps, the share of camera-steps whose axis points above the person (pitch error
below -10 deg: the camera looks over their head) and the share pitched above the horizontal.
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict

import torch

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, deterministic_rollout, make_base_env
from pamc_torchrl.modules.policy import VISION_SIDE
from pamc_torchrl.training.system import compose_system, load_system_parts, load_system_spec

LOSS_STEPS = 10
STEPS = 500


def world_rows(rollout, generator: str, seed: int) -> list[dict]:
    in_view = rollout[keys.GT_IN_VIEW].squeeze(-1) > 0.5  # (B, T, N)
    visible = rollout[keys.GT_VISIBLE].squeeze(-1) > 0.5
    vision = rollout[keys.CONTROLLER].squeeze(-1) == VISION_SIDE
    error = rollout[keys.GT_ERROR]  # (B, T, N, 2): pitch, yaw (deg, signed)
    pitch = rollout[keys.POSE][..., 3]
    rows = []
    for b in range(in_view.shape[0]):
        none = ~in_view[b].any(-1)  # (T,)
        first, run = None, 0
        for t in range(len(none)):
            run = run + 1 if none[t] else 0
            if run == LOSS_STEPS:
                first = t - LOSS_STEPS + 1
                break
        who = ""
        if first is not None and first > 0:
            last = first - 1
            cams = in_view[b, last]
            if (vision[b, last] & cams).any():
                who = "vision"
            elif (visible[b, last] & cams).any():
                who = "gate"
            else:
                who = "hidden"
        lost = none.unsqueeze(-1).expand_as(in_view[b])
        over = (error[b, ..., 0] < -10.0) & lost
        up = (pitch[b] > 0.0) & lost
        mean_error = error[b].abs().mean(-1).mean().item()
        cam_error = error[b].abs().mean(-1)  # (T, N)
        total = max(cam_error.sum().item(), 1e-9)
        others_in = (in_view[b].sum(-1, keepdim=True) - in_view[b].int()) > 0
        told = ((vision[b] & in_view[b]).sum(-1, keepdim=True) - (vision[b] & in_view[b]).int()) > 0
        # another camera has the person visible (in view and not hidden)
        others_visible = ((in_view[b] & visible[b]).sum(-1, keepdim=True) - (in_view[b] & visible[b]).int()) > 0
        untold = ~vision[b] & ~in_view[b] & others_in & ~told
        parts = {"vision_in": vision[b] & in_view[b], "vision_out": vision[b] & ~in_view[b],
                 "pose_in": ~vision[b] & in_view[b], "pose_out_seen": ~vision[b] & ~in_view[b] & others_in,
                 "pose_out_told": ~vision[b] & ~in_view[b] & told, "pose_out_untold": untold,
                 "pose_out_missed": untold & others_visible, "pose_out_hidden": untold & ~others_visible,
                 "pose_out_lost": ~vision[b] & ~in_view[b] & ~others_in}
        shares = {f"{k}_share": round(cam_error[m].sum().item() / total, 3) for k, m in parts.items()}
        # a vision-driven camera with the person in view that has them out of view at the next step
        drops = (vision[b, :-1] & in_view[b, :-1] & ~in_view[b, 1:]).sum().item()
        rows.append({"generator": generator, "seed": seed, "world": b, "mean_error_deg": round(mean_error, 3),
                     "lost_share": round(none.float().mean().item(), 3),
                     "first_loss_step": "" if first is None else first, "let_go": who,
                     "lost_over_head_share": round(over.sum().item() / max(lost.sum().item(), 1), 3),
                     "lost_pitched_up_share": round(up.sum().item() / max(lost.sum().item(), 1), 3),
                     **shares, "vision_drops": drops, "one_in_view_share": round((in_view[b].sum(-1) == 1).float().mean().item(), 3)})
    return rows


def main(system: str, records: str, min_error: float, out: str, generators: list[str] | None = None, *,
         variant: str = "ours", column: str = "mean_error_deg") -> None:
    torch.set_num_threads(2)
    batches: dict[tuple[str, int], int] = defaultdict(lambda: -1)
    wanted: set[tuple[str, int]] = set()
    with open(records) as f:
        for r in csv.DictReader(f):
            key = (r["generator"], int(r["seed"]))
            batches[key] = max(batches[key], int(r["world"]))
            if float(r[column]) > min_error and (not generators or r["generator"] in generators):
                wanted.add(key)
    spec = load_system_spec(system)
    parts = load_system_parts(spec)
    rows = []
    for (generator, seed), last in sorted((k, v) for k, v in batches.items() if k in wanted):
        base = make_base_env("sapien", generator, num_envs=last + 1, num_cameras=4, max_steps=STEPS, seed=seed,
                             early_termination=False, **parts.env_kwargs)
        rollout = deterministic_rollout(base, compose_system(spec, base, parts, variant=variant), STEPS, exclude=IMAGE_KEYS)
        rows += world_rows(rollout, generator, seed)
        print(f"{generator} {seed}: {last + 1} worlds", flush=True)
        with open(out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    options = dict(a[2:].split("=", 1) for a in sys.argv[5:] if a.startswith("--"))
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], [a for a in sys.argv[5:] if not a.startswith("--")],
         **options)

"""Phase-1 training speed: a source tree's update loop against a baseline tree's, interleaved in one run.

One *run* is a short phase-1 loop of ``recipes/train_pose.py``'s iteration, written out here with the
library's parts (the default :class:`~pamc_torchrl.training.config.TrainPoseConfig`: ``PoseTrackingEnv``
worlds, the phase-1 policy with random labels, ``GatedA2CLoss`` + the DAgger term ``ImitationLoss`` +
``TargetEstimateLoss``, Adam, gradient clipping): ``iterations`` times a ``rollout_steps`` collection
without gradients and one update. It runs in a subprocess that imports ``pamc_torchrl`` from the tree it
is given, so the current tree (``REPO``) and a baseline (a checkout of another commit, e.g.
``git worktree add --detach /tmp/base <commit>``) time the same work in alternating subprocesses: load on
a shared machine falls on both. A row's ``update_ms`` and ``iteration_ms`` are medians over the iterations
after ``warmup`` and over ``repeats`` runs; ``over_baseline`` is the baseline's median time over this
tree's (above 1: faster). Both trees start from the same seed, so the runs also report the loss values
of every iteration and the pose-driven cameras' Mean Error (``error_pose_deg``, the blind error of the
training batches): ``max_loss_difference`` against the baseline is 0 when both trees train alike.

    python recipes/benchmark.py suites=[phase1] +phase1.baseline_tree=/tmp/base
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

__all__ = ["benchmark_phase1"]

LOSS_NAMES: tuple[str, ...] = ("loss_objective", "loss_critic", "loss_entropy", "loss_imitation", "loss_target")
"""The losses of a phase-1 update, compared between the trees."""


def _run(tree: str, iterations: int, num_envs: int, seed: int, threads: int) -> dict:
    """The timed loop (in the subprocess, with ``tree``'s ``pamc_torchrl`` first on ``sys.path``)."""
    sys.path.insert(0, tree)
    import torch
    from tensordict.nn import InteractionType, set_interaction_type

    import pamc_torchrl
    from pamc_torchrl.envs import PoseTrackingEnv, keys
    from pamc_torchrl.evaluation import make_tracking_env
    from pamc_torchrl.modules import PoseController, make_phase1_policy
    from pamc_torchrl.objectives import ControllerMask, GatedA2CLoss, ImitationLoss, TargetEstimateLoss
    from pamc_torchrl.training.config import TrainPoseConfig
    from dataclasses import asdict

    if not str(Path(pamc_torchrl.__file__).resolve()).startswith(str(Path(tree).resolve())):
        raise RuntimeError(f"pamc_torchrl came from {pamc_torchrl.__file__}, not from {tree}")
    torch.set_num_threads(threads)
    cfg = TrainPoseConfig()
    torch.manual_seed(seed)
    base = PoseTrackingEnv(cfg.env.scenario, num_envs=num_envs, num_cameras=cfg.env.num_cameras,
                           max_steps=cfg.env.max_steps, seed=seed)
    controller = PoseController(cfg.model)
    policy = make_phase1_policy(base, controller, seed=seed)
    env = make_tracking_env(base, policy)
    loss_fn = GatedA2CLoss(policy.pose, controller, **asdict(cfg.loss))
    imitation = ImitationLoss(controller, only_visible=False, coeff=cfg.imitation.coeff,
                              mask=ControllerMask(loss_fn.trained_controller))
    imitation.set_keys(logits=keys.POSE_LOGITS, target=keys.VISION_ACTION)
    target_loss = TargetEstimateLoss(controller, cfg.auxiliary.target_coeff) if cfg.auxiliary.target_coeff else None
    optimizer = torch.optim.Adam(controller.parameters(), lr=cfg.optim.lr, eps=cfg.optim.eps)
    td = env.reset()
    update_s, iteration_s, losses, errors = [], [], [], []
    for _ in range(iterations):
        start = time.perf_counter()
        with set_interaction_type(InteractionType.RANDOM), torch.no_grad():
            data = env.rollout(cfg.collector.rollout_steps, policy, tensordict=td, auto_reset=False,
                               break_when_any_done=False)
        td = env.step_mdp(data[..., -1])
        collected = time.perf_counter()
        out = loss_fn(data)
        out.update(imitation(data))
        if target_loss is not None:
            out.update(target_loss(data))
        total = sum(v for k, v in out.items() if k.startswith("loss_"))
        optimizer.zero_grad()
        total.backward()
        torch.nn.utils.clip_grad_norm_(controller.parameters(), cfg.optim.max_grad_norm)
        optimizer.step()
        end = time.perf_counter()
        update_s.append(end - collected)
        iteration_s.append(end - start)
        losses.append({k: float(out[k]) for k in LOSS_NAMES if k in out.keys()})
        pose = data.get(keys.CONTROLLER) == 0
        error = data.get(("next", *keys.GT_ERROR)).abs().mean(-1)
        errors.append(float(error[pose].mean()))
    return {"update_s": update_s, "iteration_s": iteration_s, "losses": losses, "error_pose_deg": errors}


def _subprocess(tree: Path, iterations: int, num_envs: int, seed: int, threads: int) -> dict:
    settings = json.dumps({"tree": str(tree), "iterations": iterations, "num_envs": num_envs, "seed": seed,
                           "threads": threads})
    env = {**os.environ, "PYTHONPATH": str(tree)}
    done = subprocess.run([sys.executable, __file__, settings], capture_output=True, text=True, env=env, cwd=tree,
                          check=False)
    if done.returncode:
        raise RuntimeError(f"the phase-1 run of {tree} failed:\n{done.stderr[-4000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def benchmark_phase1(*, baseline_tree: str | None = None, current_tree: str | None = None, iterations: int = 12, warmup: int = 2, repeats: int = 5,
                     num_envs: int = 64, seed: int = 0, threads: int = 1, print_rows: bool = True) -> list[dict]:
    """Rows ``phase1 baseline`` and ``phase1 current`` (see the module docstring); without ``baseline_tree``
    only the current tree's row, with ``over_baseline`` 1. ``current_tree``: the tree timed as current
    (``None``: this one, ``REPO``), e.g. a checkout of a commit while this tree is being edited."""
    if warmup >= iterations:
        raise ValueError(f"warmup={warmup} leaves no timed iteration of iterations={iterations}")
    current = REPO if current_tree is None else Path(current_tree).resolve()
    trees = {"current": current} if baseline_tree is None else {"baseline": Path(baseline_tree).resolve(), "current": current}
    runs: dict[str, list[dict]] = {name: [] for name in trees}
    for _ in range(repeats):  # alternate, so that the machine's load falls on every tree alike
        for name, tree in trees.items():
            runs[name].append(_subprocess(tree, iterations, num_envs, seed, threads))
    rows = []
    for name, tree in trees.items():
        update = [t for r in runs[name] for t in r["update_s"][warmup:]]
        iteration = [t for r in runs[name] for t in r["iteration_s"][warmup:]]
        first = runs[name][0]
        rows.append({"suite": "phase1", "variant": name, "tree": str(tree), "num_envs": num_envs,
                     "iterations": iterations, "warmup": warmup, "repeats": repeats,
                     "update_ms": 1e3 * statistics.median(update), "iteration_ms": 1e3 * statistics.median(iteration),
                     "error_pose_deg": first["error_pose_deg"], "losses": first["losses"]})
    reference = rows[0]
    for row in rows:
        row["over_baseline"] = reference["iteration_ms"] / row["iteration_ms"]
        row["update_over_baseline"] = reference["update_ms"] / row["update_ms"]
        row["max_loss_difference"] = max(abs(a[k] - b[k]) for a, b in zip(row["losses"], reference["losses"])
                                         for k in a if k in b)
        row["max_error_difference_deg"] = max(abs(a - b) for a, b in zip(row["error_pose_deg"],
                                                                         reference["error_pose_deg"]))
        if print_rows:
            print(f"phase1  {row['variant']:9s} update {row['update_ms']:7.1f} ms  iteration {row['iteration_ms']:7.1f} ms"
                  f"  x{row['over_baseline']:.3f} (update x{row['update_over_baseline']:.3f})"
                  f"  blind error {row['error_pose_deg'][-1]:.4f} deg  max |loss diff| {row['max_loss_difference']:.2e}",
                  flush=True)
    return rows


if __name__ == "__main__":
    args = json.loads(sys.argv[1])
    print(json.dumps(_run(args["tree"], args["iterations"], args["num_envs"], args["seed"], args["threads"])))

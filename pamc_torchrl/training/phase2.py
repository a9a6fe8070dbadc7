"""Phase 2 of the paper: the vision controller and the learned switcher, trained and evaluated on SAPIEN maps.

* :func:`evaluate_system`: a system file's parts (``ours``, ``sv``, ``gt_gate``, ``mv`` / ``sv_p``) loaded and
  run by :func:`~pamc_torchrl.evaluation.runners.evaluate_vision_system` on a SAPIEN map, with the paper's
  metrics and the switcher's accuracy against ``gt_visible``;
* :func:`phase2_batch_statistics`: the figures of a training batch;
* :func:`train_only`: a block in which only some parameters learn (the critic warm-up's value head).

The parts live where they belong and are re-exported here for existing code: the policies in
:mod:`pamc_torchrl.modules.systems`, the losses in :mod:`pamc_torchrl.objectives`
(``VisionA2CLoss``, ``ImitationLoss``), the runner and the switcher's scores in
:mod:`pamc_torchrl.evaluation.runners`, the files in :mod:`pamc_torchrl.training.checkpoint`, the
curve in :mod:`pamc_torchrl.training.plots`.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from typing import Any

import torch
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.runners import evaluate_vision_system, switcher_accuracy
from pamc_torchrl.modules.policy import VISION_SIDE
from pamc_torchrl.modules.switchers import SWITCH_PROB_THRESHOLD
from pamc_torchrl.modules.systems import (
    ABLATION_POLICIES,
    FULL_SYSTEM_HEAD,
    POLICIES,
    DAggerPolicy,
    freeze,
    make_gt_gate_policy,
    make_phase2_policy,
    make_sv_policy,
)
from pamc_torchrl.objectives.gated_a2c import VisionA2CLoss
from pamc_torchrl.objectives.imitation import ImitationLoss
from pamc_torchrl.training.checkpoint import (
    VISION_SYSTEM_KIND,
    export_vision_system,
    load_vision_system,
    resume_phase2,
    save_phase2_checkpoint,
    warm_start_vision_system,
)
from pamc_torchrl.training.plots import dagger_to_a2c_frames, plot_vision_curve
from pamc_torchrl.training.system import SystemSpec, load_system_parts, policy_settings

__all__ = [
    "VISION_SYSTEM_KIND", "POLICIES", "ABLATION_POLICIES", "ImitationLoss", "DAggerPolicy", "VisionA2CLoss",
    "make_phase2_policy", "make_sv_policy", "make_gt_gate_policy", "warm_start_vision_system",
    "freeze", "save_phase2_checkpoint", "resume_phase2", "export_vision_system", "load_vision_system",
    "evaluate_vision_system", "evaluate_system", "switcher_accuracy", "phase2_batch_statistics",
    "plot_vision_curve", "dagger_to_a2c_frames", "train_only",
]


# ---------------------------------------------------------------------- statistics and evaluation


@torch.no_grad()
def phase2_batch_statistics(data: TensorDictBase, threshold: float = SWITCH_PROB_THRESHOLD) -> dict[str, float]:
    """Training-batch figures: reward, Mean Error and Success Rate of all cameras and of the
    vision-driven ones, the share of vision-driven camera-steps and the switcher's accuracy
    (at the switcher's ``threshold``)."""
    nxt = data.get("next")
    vision = (data.get(keys.CONTROLLER) == VISION_SIDE).double()
    reward = nxt.get(keys.REWARD).squeeze(-1).double()
    error = nxt.get(keys.GT_ERROR).abs().mean(-1).double()
    in_view = nxt.get(keys.GT_IN_VIEW).squeeze(-1).double()

    def masked(v: torch.Tensor) -> float:
        return float((v * vision).sum() / vision.sum()) if vision.sum() > 0 else float("nan")

    return {"reward_all": float(reward.mean()), "error_all_deg": float(error.mean()),
            "in_view_all": float(in_view.mean()), "reward_vision": masked(reward), "error_vision_deg": masked(error),
            "vision_fraction": float(vision.mean()), "episodes_done": float(nxt.get("done").sum()),
            **{f"batch_{k}": v for k, v in switcher_accuracy(data, threshold=threshold).items()
               if k == "switcher_accuracy"}}


@contextmanager
def train_only(parameters: Iterable[torch.nn.Parameter], trainable: Iterable[torch.nn.Parameter]) -> Iterator[None]:
    """Within the block only ``trainable`` among ``parameters`` require gradients; afterwards each is as it was.

    The frozen ones get no ``.grad`` (backward does not reach them and builds no graph through them), so an
    optimiser over all of ``parameters`` steps only the trainable ones: ``torch.optim.Adam`` skips a parameter
    whose gradient is ``None``.

    Examples:
        >>> layer = torch.nn.Linear(2, 1)
        >>> with train_only(layer.parameters(), [layer.bias]):
        ...     layer(torch.ones(1, 2)).sum().backward()
        >>> layer.weight.grad is None, layer.bias.grad is not None, layer.weight.requires_grad
        (True, True, True)
    """
    parameters = list(parameters)
    keep = {id(p) for p in trainable}
    before = [p.requires_grad for p in parameters]
    try:
        for p in parameters:
            p.requires_grad_(id(p) in keep)
        yield
    finally:
        for p, flag in zip(parameters, before):
            p.requires_grad_(flag)


def evaluate_system(policy_name: str, spec: SystemSpec, scenario: str, *, episodes: int, seed: int, max_steps: int,
                    num_cameras: int, device: str | torch.device = "cpu", return_rollout: bool = False,
                    early_termination: bool | None = None,
                    ) -> dict[str, Any] | tuple[dict[str, Any], TensorDictBase]:
    """:func:`evaluate_vision_system` of a system's files and settings (``recipes/evaluate.py``).

    Args:
        policy_name: ``ours`` (the system ``spec`` describes: its switcher, gates and memory), ``gt_gate`` (its
            parts and memory, the ground-truth visibility as the gate), ``sv`` (its vision controller and
            switcher), or ``mv`` / ``sv_p`` (``spec.vision`` is that ablation's file, evaluated as SV).
        spec: the system (:func:`~pamc_torchrl.training.system.load_system_spec`, with any overrides).
        scenario, episodes, seed, max_steps, num_cameras, device, return_rollout: see :func:`evaluate_vision_system`.
        early_termination: the env's rule (``None``: the map's default, off on the test maps; ``False`` on
            random_room makes a validation set whose episodes, like the test maps', run on after the target is lost).

    The images are rendered as the vision controller was trained: its ``image_size``, and the shader and shadows
    of the training settings stored in its file; a switcher that reads a crop makes the env render it.
    """
    if policy_name not in POLICIES:
        raise ValueError(f"policy={policy_name!r}; valid: {POLICIES}")
    head = policy_name if policy_name in ABLATION_POLICIES else FULL_SYSTEM_HEAD
    parts = load_system_parts(spec, device=device, head=head, with_pose=policy_name in ("ours", "gt_gate"))
    settings = policy_settings(spec)
    if policy_name == "gt_gate":  # the spec's memory; its gates relabel the switcher's answers, which gt_gate ignores
        settings = {k: v for k, v in settings.items() if k.startswith(("pose_memory", "memory_", "zoom_"))}
    elif policy_name != "ours":  # the vision controller on every camera: no pose side
        settings = {}
    env_kwargs = {**parts.env_kwargs, "early_termination": early_termination}
    return evaluate_vision_system(policy_name, parts.vision, parts.switcher, parts.pose, scenario, episodes=episodes,
                                  seed=seed, max_steps=max_steps, num_cameras=num_cameras, env_kwargs=env_kwargs,
                                  device=device, return_rollout=return_rollout, **settings)

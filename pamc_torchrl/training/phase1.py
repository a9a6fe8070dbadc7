"""Phase-1 artefacts: saving, exporting and loading the pose controller.

* :func:`save_training_checkpoint` / :func:`resume_training`: the full state of a run
  (model, optimiser, counters, generators, settings) in ``<output_dir>/checkpoint.pt``.
* :func:`export_pose_controller`: the slim file shipped in the repository
  (``checkpoints/pose_controller.pt``: weights, architecture, the training settings and a
  summary, no optimiser).
* :func:`load_pose_controller`: rebuilds a :class:`~pamc_torchrl.modules.pose.PoseController`
  from either kind of file, with the architecture stored in it.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch

from pamc_torchrl.modules.pose import PoseController, PoseControllerConfig
from pamc_torchrl.training.checkpoint import (
    CheckpointError,
    TrainingState,
    check_model_config,
    load_weights,
    load_checkpoint,
    save_checkpoint,
)

__all__ = ["POSE_CONTROLLER_KIND", "save_training_checkpoint", "resume_training", "export_pose_controller",
           "load_pose_controller"]

POSE_CONTROLLER_KIND = "pose_controller"


def save_training_checkpoint(path: str | os.PathLike, *, controller: PoseController,
                             optimizer: torch.optim.Optimizer, state: TrainingState, config: Mapping[str, Any],
                             generators: Mapping[str, torch.Tensor]) -> Path:
    """Writes everything a run needs to continue (atomically)."""
    return save_checkpoint(path, {
        "model_config": asdict(controller.config),
        "model": controller.state_dict(),
        "optimizer": optimizer.state_dict(),
        "state": state.to_dict(),
        "config": dict(config),
        "generators": dict(generators),
    }, kind=POSE_CONTROLLER_KIND)


def resume_training(path: str | os.PathLike, *, controller: PoseController,
                    optimizer: torch.optim.Optimizer) -> tuple[TrainingState, dict[str, Any]]:
    """Loads a training checkpoint into ``controller`` and ``optimizer``.

    Returns:
        The run's :class:`TrainingState` and the whole checkpoint (for its ``config`` and
        ``generators``).

    Raises:
        CheckpointError: unreadable file, other kind, other architecture, or no optimiser state
            (an exported model file cannot be resumed).
    """
    data = load_checkpoint(path, kind=POSE_CONTROLLER_KIND)
    check_model_config(data["model_config"], asdict(controller.config), source=f"checkpoint {str(path)!r}")
    if "optimizer" not in data or "state" not in data:
        raise CheckpointError(f"checkpoint {str(path)!r} is an exported model without optimiser state; it cannot "
                              "be resumed (start a new run, or resume from <output_dir>/checkpoint.pt)")
    _load_weights(controller, data, path)
    try:
        optimizer.load_state_dict(data["optimizer"])
    except (ValueError, KeyError) as err:
        raise CheckpointError(f"the optimiser state in {str(path)!r} does not fit this optimiser: {err}") from err
    return TrainingState.from_dict(data["state"]), data


def export_pose_controller(path: str | os.PathLike, controller: PoseController, *, config: Mapping[str, Any],
                           summary: Mapping[str, Any]) -> Path:
    """Writes the slim, shippable model file (weights + architecture + settings + summary)."""
    state = {k: v.detach().clone() for k, v in controller.state_dict().items()}
    return save_checkpoint(path, {
        "model_config": asdict(controller.config),
        "model": state,
        "config": dict(config),
        "summary": dict(summary),
    }, kind=POSE_CONTROLLER_KIND)


def _load_weights(controller: PoseController, data: Mapping[str, Any], path) -> None:
    load_weights(controller, data["model"], what="the pose controller", source=repr(str(path)))


def load_pose_controller(path: str | os.PathLike, *, expected: PoseControllerConfig | None = None,
                         map_location: str | torch.device = "cpu") -> tuple[PoseController, dict[str, Any]]:
    """A :class:`PoseController` with the weights and the architecture of a checkpoint.

    Args:
        path: a training checkpoint or an exported model file.
        expected: if given, the architecture must match it.
        map_location: device of the weights.

    Returns:
        The controller (in eval mode) and the checkpoint dictionary.

    Raises:
        CheckpointError: see :func:`~pamc_torchrl.training.checkpoint.load_checkpoint`; also when
            the architecture differs from ``expected`` or the weights do not fit.
    """
    data = load_checkpoint(path, kind=POSE_CONTROLLER_KIND, map_location=map_location)
    saved = dict(data["model_config"])
    saved.setdefault("num_points", 0)  # files written before the egocentric readout existed
    saved.setdefault("share_zoom", True)  # ... and before the zoom was kept out of the Bi-GRU
    saved.setdefault("ray_readout", False)
    saved.setdefault("lean_policy_head", False)
    saved.setdefault("triangulation_readout", False)
    saved.setdefault("zoomed_readout", False)
    saved.setdefault("zoom_range_readout", False)
    if expected is not None:
        check_model_config(saved, asdict(expected), source=f"checkpoint {str(path)!r}")
    try:
        config = PoseControllerConfig(**saved)
    except (TypeError, ValueError) as err:
        raise CheckpointError(f"checkpoint {str(path)!r} has an invalid model_config {saved}: {err}") from err
    controller = PoseController(config)
    _load_weights(controller, data, path)
    controller.eval()
    return controller, data

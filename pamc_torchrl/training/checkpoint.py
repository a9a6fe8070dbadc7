"""Checkpoints: atomic writes, validated loads, resumable training state.

A checkpoint is a ``torch.save`` dictionary with a fixed header::

    {"format": "pamc-torchrl-checkpoint", "version": 1, "kind": "pose_controller",
     "model_config": {...}, "model": state_dict, "config": {...}, "state": {...}, ...}

* :func:`save_checkpoint` writes to a temporary file in the same folder, flushes it to disk and
  renames it over the target (``os.replace``), so a crash never leaves a half-written file; the
  temporary files of saves that were killed mid-write are removed by the next save
  (:func:`remove_stale_temp_files`).
* :func:`load_checkpoint` turns every failure into a :class:`CheckpointError` that says what
  is wrong: not a file, unreadable (corrupt or truncated), not one of ours, another kind of
  model, or another architecture (:func:`check_model_config`).
* :class:`TrainingState` is what a run needs to continue (``resume=true``): counters, the
  optimiser, and the random generators.

Training recipes of every phase share this module (``recipes/train_pose.py``,
``recipes/train_vision.py``): the pose controller's files (:func:`save_training_checkpoint`,
:func:`resume_training`, :func:`export_pose_controller`, :func:`load_pose_controller`) and the
vision system's (:func:`save_phase2_checkpoint`, :func:`resume_phase2`,
:func:`export_vision_system`, :func:`load_vision_system`, :func:`warm_start_vision_system`).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch

from pamc_torchrl.modules.pose import PoseController, PoseControllerConfig
from pamc_torchrl.modules.switchers import CropSwitcher, LearnedSwitcher
from pamc_torchrl.modules.vision import VisionController, VisionControllerConfig, upgrade_state_dict
from pamc_torchrl.validation import InputError

__all__ = [
    "CHECKPOINT_FORMAT",
    "CHECKPOINT_VERSION",
    "CheckpointError",
    "SwitcherMismatchError",
    "TrainingState",
    "save_checkpoint",
    "atomic_torch_save",
    "SWITCHER_KIND",
    "save_switcher",
    "load_switcher",
    "file_sha256",
    "remove_stale_temp_files",
    "load_checkpoint",
    "check_model_config",
    "load_weights",
    "generator_states",
    "restore_generators",
    "VISION_SYSTEM_KIND",
    "save_phase2_checkpoint",
    "resume_phase2",
    "resume_reference",
    "export_vision_system",
    "load_vision_system",
    "warm_start_vision_system",
    "POSE_CONTROLLER_KIND",
    "save_training_checkpoint",
    "resume_training",
    "export_pose_controller",
    "load_pose_controller",
]

CHECKPOINT_FORMAT = "pamc-torchrl-checkpoint"
CHECKPOINT_VERSION = 1
_REQUIRED_FIELDS = ("format", "version", "kind", "model_config", "model")


class CheckpointError(InputError, RuntimeError):
    """A checkpoint cannot be used: missing, corrupt, or made for another model."""


class SwitcherMismatchError(CheckpointError):
    """A switcher file trained on the features of another vision controller than the one given."""


@dataclass
class TrainingState:
    """Counters of a training run, saved with every checkpoint.

    Attributes:
        iteration: optimisation steps done.
        frames: environment steps collected (world-steps; camera-steps = frames x cameras).
        wall_time_s: training wall time so far, summed over resumed sessions.
        best_eval_error_deg: best mean pose-camera error on the evaluation maps so far.
        extra: anything else a recipe wants to keep (JSON-like values).
    """

    iteration: int = 0
    frames: int = 0
    wall_time_s: float = 0.0
    best_eval_error_deg: float = float("inf")
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TrainingState":
        known = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        return cls(**known)


def save_checkpoint(path: str | os.PathLike, payload: Mapping[str, Any], *, kind: str) -> Path:
    """Writes ``payload`` plus the header atomically (temporary file, fsync, ``os.replace``).

    Args:
        path: destination file; its folder is created.
        payload: at least ``model_config`` (a plain dict) and ``model`` (a state dict).
        kind: what the model is (``"pose_controller"``, ``"vision_controller"``...).

    Returns:
        The destination path.
    """
    path = Path(path)
    missing = [k for k in ("model_config", "model") if k not in payload]
    if missing:
        raise ValueError(f"checkpoint payload lacks {missing}")
    data = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "kind": kind, **payload}
    return atomic_torch_save(data, path)


def atomic_torch_save(data: Any, path: str | os.PathLike) -> Path:
    """``torch.save(data, path)`` atomically: a temporary file beside it, fsync, ``os.replace``.

    A crash leaves the previous file (or none), never half a file; stale temporary files of
    earlier interrupted saves are removed first.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temp_files(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save(data, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def remove_stale_temp_files(path: str | os.PathLike) -> list[Path]:
    """Deletes the temporary files that interrupted saves of ``path`` left behind.

    :func:`save_checkpoint` writes ``.<name>.<random>.tmp`` beside ``path`` and renames it; a
    process killed mid-write (``kill -9``, out of memory) leaves that file. Each save of the same
    path removes them first (a run has one writer per checkpoint path).

    Returns:
        The files removed.
    """
    path = Path(path)
    removed = []
    for stale in path.parent.glob(f".{path.name}.*.tmp"):
        try:
            stale.unlink()
            removed.append(stale)
        except FileNotFoundError:  # another process removed it first
            pass
    return removed


def load_checkpoint(path: str | os.PathLike, *, kind: str | None = None,
                    map_location: str | torch.device = "cpu") -> dict[str, Any]:
    """Reads and validates a checkpoint.

    Args:
        path: the file.
        kind: the expected ``kind``; ``None`` accepts any.
        map_location: where tensors are loaded.

    Raises:
        CheckpointError: the file is missing, unreadable, not a pamc-torchrl checkpoint, of a
            newer format version, or of another kind.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r} does not exist (or is not a file)")
    try:
        data = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as err:  # torch raises RuntimeError, UnpicklingError, EOFError... for bad files
        raise CheckpointError(
            f"checkpoint {str(path)!r} is not readable ({type(err).__name__}: {err}); the file is corrupt or "
            "truncated. Delete it, or point to another checkpoint."
        ) from err
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{str(path)!r} is a torch file but not a pamc-torchrl checkpoint "
                              f"(no format={CHECKPOINT_FORMAT!r} header)")
    missing = [k for k in _REQUIRED_FIELDS if k not in data]
    if missing:
        raise CheckpointError(f"checkpoint {str(path)!r} lacks the fields {missing}; it is incomplete")
    if int(data["version"]) > CHECKPOINT_VERSION:
        raise CheckpointError(f"checkpoint {str(path)!r} has format version {data['version']}; this code reads "
                              f"versions <= {CHECKPOINT_VERSION}. Update pamc-torchrl.")
    if kind is not None and data["kind"] != kind:
        raise CheckpointError(f"checkpoint {str(path)!r} holds a {data['kind']!r}, not a {kind!r}")
    return data


def check_model_config(saved: Mapping[str, Any], expected: Mapping[str, Any], *, source: str = "checkpoint") -> None:
    """Raises :class:`CheckpointError` listing every architecture field that differs.

    Args:
        saved: the checkpoint's ``model_config``.
        expected: the architecture the caller built.
        source: name of the checkpoint, for the message.
    """
    fields = sorted(set(saved) | set(expected))
    diff = [f"{k}: checkpoint={saved.get(k, '<missing>')!r}, requested={expected.get(k, '<missing>')!r}"
            for k in fields if saved.get(k) != expected.get(k)]
    if diff:
        raise CheckpointError(f"{source} was trained with another architecture: " + "; ".join(diff)
                              + ". Use the checkpoint's model settings, or start a new run.")


def _examples(names: list[str], limit: int = 3) -> str:
    shown = ", ".join(names[:limit])
    return shown + (f", ... ({len(names) - limit} more)" if len(names) > limit else "")


def load_weights(module: torch.nn.Module, state_dict: Mapping[str, torch.Tensor], *, what: str,
                 source: str) -> None:
    """``module.load_state_dict(state_dict)`` with a one-line :class:`CheckpointError` when they differ.

    torch's own error lists every missing, unexpected and misshaped tensor over many lines; this
    one counts each kind and names the first few, with both shapes.

    Args:
        module: the model built from the checkpoint's (or the caller's) architecture.
        state_dict: the checkpoint's weights.
        what: the model's name for the message ("the pose controller").
        source: the checkpoint's name for the message.
    """
    own = module.state_dict()
    missing = [k for k in own if k not in state_dict]
    unexpected = [k for k in state_dict if k not in own]
    reshaped = [f"{k} {tuple(state_dict[k].shape)} in the file vs {tuple(v.shape)} here" for k, v in own.items()
                if k in state_dict and tuple(state_dict[k].shape) != tuple(v.shape)]
    if missing or unexpected or reshaped:
        parts = [f"{len(missing)} missing ({_examples(missing)})" if missing else "",
                 f"{len(unexpected)} unexpected ({_examples(unexpected)})" if unexpected else "",
                 f"{len(reshaped)} of another shape ({_examples(reshaped)})" if reshaped else ""]
        raise CheckpointError(f"the weights in {source} do not fit {what}: "
                              + "; ".join(p for p in parts if p)
                              + ". The file was written for another architecture; use a matching checkpoint, "
                              "or the model settings it was trained with")
    module.load_state_dict(state_dict)


def generator_states(**generators: torch.Generator) -> dict[str, torch.Tensor]:
    """States of named generators plus torch's global one (``"torch"``), for a checkpoint."""
    states = {name: g.get_state() for name, g in generators.items()}
    states["torch"] = torch.get_rng_state()
    return states


def restore_generators(states: Mapping[str, torch.Tensor], **generators: torch.Generator) -> None:
    """Restores what :func:`generator_states` saved (names absent from ``states`` are left alone)."""
    for name, g in generators.items():
        if name in states:
            g.set_state(states[name])
    if "torch" in states:
        torch.set_rng_state(states["torch"])


# ---------------------------------------------------------------------- the vision system's files

VISION_SYSTEM_KIND = "vision_system"
"""Checkpoint kind: vision controller + learned switcher (``model`` and ``switcher`` state dicts)."""


def _payload(vision: VisionController, switcher: LearnedSwitcher, **extra) -> dict[str, Any]:
    return {"model_config": asdict(vision.config), "model": vision.state_dict(),
            "switcher_config": switcher.config, "switcher": switcher.state_dict(), **extra}


def save_phase2_checkpoint(path: str | os.PathLike, *, vision: VisionController, switcher: LearnedSwitcher,
                           optimizer: torch.optim.Optimizer, state: TrainingState, config: Mapping[str, Any],
                           generators: Mapping[str, torch.Tensor],
                           scheduler: torch.optim.lr_scheduler.LRScheduler | None = None,
                           reference: VisionController | None = None) -> Path:
    """Writes everything a phase-2 run needs to continue (atomically); ``reference``: the frozen start policy of
    the run's reference pull (``a2c.reference``) once taken, stored as ``reference_model`` (:func:`resume_reference`)."""
    extra = {"scheduler": scheduler.state_dict()} if scheduler is not None else {}
    if reference is not None:
        extra["reference_model"] = reference.state_dict()
    return save_checkpoint(path, _payload(vision, switcher, optimizer=optimizer.state_dict(), state=state.to_dict(),
                                          config=dict(config), generators=dict(generators), **extra),
                           kind=VISION_SYSTEM_KIND)


def resume_phase2(path: str | os.PathLike, *, vision: VisionController, switcher: LearnedSwitcher,
                  optimizer: torch.optim.Optimizer,
                  scheduler: torch.optim.lr_scheduler.LRScheduler | None = None) -> tuple[TrainingState, dict[str, Any]]:
    """Loads a phase-2 training checkpoint into the modules, the optimiser and the scheduler.

    A checkpoint written before schedulers were saved resumes with ``scheduler`` stepped to the
    saved iteration.

    Raises:
        CheckpointError: unreadable, other kind or architecture, or no optimiser state.
    """
    data = load_checkpoint(path, kind=VISION_SYSTEM_KIND)
    check_model_config(_jsonable(data["model_config"]), _jsonable(asdict(vision.config)),
                       source=f"checkpoint {str(path)!r}")
    check_model_config(data["switcher_config"], switcher.config, source=f"checkpoint {str(path)!r} (switcher)")
    if "optimizer" not in data or "state" not in data:
        raise CheckpointError(f"checkpoint {str(path)!r} is an exported model without optimiser state; it cannot be "
                              "resumed (start a new run, or resume from <output_dir>/checkpoint.pt)")
    _load_weights(vision, switcher, data, path)
    try:
        optimizer.load_state_dict(data["optimizer"])
    except (ValueError, KeyError) as err:
        raise CheckpointError(f"the optimiser state in {str(path)!r} does not fit this optimiser: {err}") from err
    state = TrainingState.from_dict(data["state"])
    if scheduler is not None:
        if "scheduler" in data:
            scheduler.load_state_dict(data["scheduler"])
        else:
            for _ in range(state.iteration):
                scheduler.step()
    return state, data


def resume_reference(data: Mapping[str, Any], reference: VisionController, path: str | os.PathLike) -> bool:
    """Loads the frozen start policy stored in a phase-2 checkpoint (``data``, as :func:`resume_phase2` returns it)
    into ``reference``; returns whether there was one (a run saves it once its joint updates have begun).

    Raises:
        CheckpointError: the stored weights do not fit ``reference``.
    """
    if "reference_model" not in data:
        return False
    load_weights(reference, data["reference_model"], what="the reference policy", source=repr(str(path)))
    return True


def export_vision_system(path: str | os.PathLike, vision: VisionController, switcher: LearnedSwitcher, *,
                         config: Mapping[str, Any], summary: Mapping[str, Any]) -> Path:
    """The slim shippable file: both modules' weights and architectures, settings, summary."""
    vision_state = {k: v.detach().clone() for k, v in vision.state_dict().items()}
    switcher_state = {k: v.detach().clone() for k, v in switcher.state_dict().items()}
    return save_checkpoint(path, {"model_config": asdict(vision.config), "model": vision_state,
                                  "switcher_config": switcher.config, "switcher": switcher_state,
                                  "config": dict(config), "summary": dict(summary)}, kind=VISION_SYSTEM_KIND)


def load_vision_system(path: str | os.PathLike, map_location: str | torch.device = "cpu", *,
                       head: str | None = None) -> tuple[VisionController, LearnedSwitcher, dict[str, Any]]:
    """The vision controller and switcher of a training checkpoint or an exported file (eval mode).

    Args:
        path: the file.
        map_location: device of the weights.
        head: the action head the caller needs (``"own"``: the full system's vision controller;
            ``"mv"`` / ``"sv_p"``: an ablation); ``None`` accepts any.

    Raises:
        CheckpointError: unreadable file, another kind of model, another head than ``head``,
            or weights that do not fit the stored architecture.
    """
    data = load_checkpoint(path, kind=VISION_SYSTEM_KIND, map_location=map_location)
    saved_head = data["model_config"].get("head", "own")
    if head is not None and saved_head != head:
        raise CheckpointError(
            f"checkpoint {str(path)!r} holds a vision controller with head={saved_head!r}, not head={head!r}"
            + (" (an ablation; evaluate it with policy=" + saved_head + ")" if saved_head != "own" else "")
            + ". Point to a checkpoint trained with model.head=" + head)
    try:
        vision = VisionController(VisionControllerConfig(**data["model_config"]))
        switcher = LearnedSwitcher(**data["switcher_config"])
    except (TypeError, ValueError) as err:
        raise CheckpointError(f"checkpoint {str(path)!r} has an invalid architecture: {err}") from err
    _load_weights(vision, switcher, data, path)
    return vision.eval(), switcher.eval(), data


def _load_weights(vision: VisionController, switcher: LearnedSwitcher, data: Mapping[str, Any], path) -> None:
    load_weights(vision, upgrade_state_dict(data["model"]), what="the vision controller", source=repr(str(path)))
    load_weights(switcher, data["switcher"], what="the switcher", source=repr(str(path)))


SWITCHER_KIND = "switcher"
"""Checkpoint kind: a learned switcher on its own (``model_config`` with its ``kind``, ``model``), trained
on the psi of one vision controller (``vision_sha256``: that file's SHA-256)."""


def save_switcher(path: str | os.PathLike, switcher: "LearnedSwitcher | CropSwitcher", *, vision_sha256: str,
                  **extra: Any) -> Path:
    """Writes a switcher file atomically (``extra``: optimiser state, counters, settings, summary...)."""
    state = {k: v.detach().clone() for k, v in switcher.state_dict().items()}
    return save_checkpoint(path, {"model_config": switcher.config, "model": state, "vision_sha256": vision_sha256,
                                  **extra}, kind=SWITCHER_KIND)


def load_switcher(path: str | os.PathLike, map_location: str | torch.device = "cpu", *,
                  vision_checkpoint: str | os.PathLike | None = None) -> tuple["LearnedSwitcher | CropSwitcher", dict]:
    """The switcher of a :func:`save_switcher` file (eval mode) and the file's data.

    ``vision_checkpoint``: the vision-system file the switcher will run beside; refused when the
    switcher reads its psi and it is not the one the switcher was trained on (its SHA-256 differs), or
    when the switcher reads the views (a :class:`~pamc_torchrl.modules.switchers.MaskSwitcher`) at
    another size than that vision controller's images.

    Raises:
        CheckpointError: unreadable file, another kind, an invalid architecture or weights that do
            not fit; :class:`SwitcherMismatchError` for a vision controller it cannot run beside.
    """
    from pamc_torchrl.modules.switchers import switcher_from_config

    data = load_checkpoint(path, kind=SWITCHER_KIND, map_location=map_location)
    try:
        switcher = switcher_from_config(data["model_config"])
    except (TypeError, ValueError) as err:
        raise CheckpointError(f"checkpoint {str(path)!r} has an invalid switcher architecture: {err}") from err
    load_weights(switcher, data["model"], what="the switcher", source=repr(str(path)))
    if vision_checkpoint is not None and getattr(switcher, "feature_size", 0):
        actual = file_sha256(vision_checkpoint)
        if actual != data["vision_sha256"]:
            raise SwitcherMismatchError(
                f"switcher {str(path)!r} was trained on the features of a vision controller with SHA-256 "
                f"{data['vision_sha256'][:12]}..., but {str(vision_checkpoint)!r} has {actual[:12]}...: "
                "retrain it (recipes/train_switcher.py) or point to the vision controller it was trained with")
    view_size = _view_size(switcher)
    if vision_checkpoint is not None and view_size is not None:
        vision_size = tuple(load_checkpoint(vision_checkpoint, map_location="cpu")["model_config"]["image_size"])
        if view_size != vision_size:
            raise SwitcherMismatchError(
                f"switcher {str(path)!r} reads {view_size[0]}x{view_size[1]} views, but the vision controller "
                f"{str(vision_checkpoint)!r} sees {vision_size[0]}x{vision_size[1]} images: use a switcher "
                "trained at that size (recipes/train_switcher.py) or that vision controller's own")
    return switcher.eval(), data


def _view_size(switcher: torch.nn.Module) -> tuple[int, int] | None:
    """The ``(H, W)`` of the full views a switcher (or one of its ensemble's members) reads, or ``None``."""
    from pamc_torchrl.modules.switchers import MaskSwitcher

    for module in switcher.modules():
        if isinstance(module, MaskSwitcher):
            return tuple(module.image_size)
    return None


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes (hex)."""
    import hashlib

    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def warm_start_vision_system(path: str | os.PathLike, vision: VisionController, switcher: LearnedSwitcher,
                             map_location: str | torch.device = "cpu") -> list[str]:
    """Copies every weight of a vision-system file whose name and shape fit (e.g. the CNN + LSTM
    of the shipped controller into an ablation with another head).

    Returns:
        the names of the parameters and buffers that kept their fresh initialisation.

    Raises:
        CheckpointError: unreadable file, or not even the CNN fits (another image size or CNN).
    """
    data = load_checkpoint(path, kind=VISION_SYSTEM_KIND, map_location=map_location)
    fresh = []
    for prefix, module, saved in (("", vision, upgrade_state_dict(data["model"])),
                                  ("switcher.", switcher, data["switcher"])):
        own = module.state_dict()
        fits = {k: v for k, v in saved.items() if k in own and own[k].shape == v.shape}
        if prefix == "" and not any(".cnn." in k for k in fits):
            raise CheckpointError(f"no CNN weight of {str(path)!r} fits this vision controller "
                                  f"(model_config there: {data['model_config']})")
        module.load_state_dict(fits, strict=False)
        fresh += [prefix + k for k in own if k not in fits]
    return fresh


def _jsonable(config: Mapping[str, Any]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in config.items()}


# ---------------------------------------------------------------------- phase 1: the pose controller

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
    _load_pose_weights(controller, data, path)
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


def _load_pose_weights(controller: PoseController, data: Mapping[str, Any], path) -> None:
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
    _load_pose_weights(controller, data, path)
    controller.eval()
    return controller, data

"""The shipped system as data: a system file names the parts of a phase-2 system and their settings.

A system file (``checkpoints/system.yaml`` is the shipped one) is YAML with these fields; paths are relative
to the file's folder::

    vision: vision_controller.pt          # the vision-system file (its vision controller must have head=own)
    pose: pose_controller.pt              # the pose controller (frozen)
    switcher:
      file: switcher.pt                   # a switcher file (recipes/train_switcher.py), or `own`: the vision file's
      members: []                         # or two or more switcher files, combined by `combine` (file: null)
      combine: null                       # min | mean | max (EnsembleSwitcher), with members only
      threshold: null                     # "visible" above this probability; null: the file's own
      exposure: null                      # {target_mean: 160, max_gain: 4}: ExposedSwitcher (reads dim views brightened)
    gates:                                # after the switcher, in this order; null: off
      hysteresis: null                    # {keep_threshold: 0.3}: HysteresisGate (a seeing camera stays seeing above it)
      reacquire: null                     # {lost_threshold: 0.2, after_unseen_steps: 3}: ReacquireGate (needs memory)
      still_view: {max_changed_share: 0.0, lags: [1, 2, 3, 4, 5, 6, 7, 8], delta: 8.0}   # StillViewGate
      onset: null                         # {steps: 2}: OnsetGate
      consensus: null                     # {threshold_deg: 15.0}: ConsensusGate
    memory: {start_at_aim: true, after_horizon: pose}   # LastSeenMemory on the pose side; null: off
                                          # (after_horizon: search also takes search_amplitude_deg, search_period_steps,
                                          #  search_zoom_scale; motion_cue_pixels: 3 gives it a MotionCue)
    vision_zoom: null                     # {tolerance: 0.5, one_camera_zoom_in: true}: ZoomGovernor (a seeing camera's
                                          # zoom kept near the reward's)
    description: ...                      # free text (optional)

* :func:`load_system_spec` reads and validates a file into a :class:`SystemSpec` (every field checked; an
  unknown key, a wrong type or a value out of range is a :class:`SystemFileError` naming the field, the value
  and what is allowed). A spec is a frozen dataclass: ``dataclasses.replace`` swaps a part.
* :func:`load_system_parts` loads its weights (:class:`SystemParts`: vision controller, switcher, pose
  controller and the SAPIEN settings the vision controller was trained under).
* :func:`compose_system` builds the :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy` of a spec from
  loaded parts for an env (also the evaluation references ``gt_gate`` and ``sv`` from the same parts).
* :func:`load_system` does all three: ``load_system("checkpoints/system.yaml", env)``.
"""

from __future__ import annotations

import inspect
import os
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import torch
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.modules.memory import (MEMORY_AFTER_HORIZON, SEARCH_AMPLITUDE_DEG, SEARCH_PERIOD_STEPS,
                                         SEARCH_ZOOM_SCALE)
from pamc_torchrl.modules.switchers import ExposedSwitcher, StillViewGate
from pamc_torchrl.modules.policy import SwitchGatedPolicy
from pamc_torchrl.modules.pose import PoseController
from pamc_torchrl.modules.switchers import ENSEMBLE_REDUCTIONS, CropSwitcher, EnsembleSwitcher, LearnedSwitcher, MaskSwitcher
from pamc_torchrl.modules.systems import (FULL_SYSTEM_HEAD, check_full_system_head, freeze,
                                          make_gt_gate_policy, make_phase2_policy, make_pose_side, make_sv_policy)
from pamc_torchrl.modules.vision import VisionController
from pamc_torchrl.training.checkpoint import load_pose_controller, load_switcher, load_vision_system
from pamc_torchrl.validation import InputError
from pamc_torchrl.world.simulation import WorldConfig

__all__ = [
    "SYSTEM_FILE", "OWN_SWITCHER", "SYSTEM_VARIANTS", "SystemFileError", "ExposureSpec", "SwitcherSpec",
    "StillViewGateSpec", "HysteresisGateSpec", "ReacquireGateSpec", "OnsetGateSpec", "ConsensusGateSpec", "GatesSpec", "MemorySpec",
    "SystemSpec", "SystemParts",
    "load_system_spec", "load_system_parts", "policy_settings", "pose_env_side", "compose_system", "check_env",
    "load_system",
]

SYSTEM_FILE = "checkpoints/system.yaml"
"""The shipped system's file (the recipes' default ``system=``)."""
OWN_SWITCHER = "own"
"""``switcher.file`` value: the switcher stored in the vision-system file."""
SYSTEM_VARIANTS: tuple[str, ...] = ("ours", "gt_gate", "sv")
"""What :func:`compose_system` builds from a spec's parts: the system itself, the system with the ground-truth
visibility as its gate (its switcher still runs, for its accuracy), or the vision controller on every camera."""

_GATE_DEFAULTS = inspect.signature(StillViewGate.__init__).parameters


class SystemFileError(InputError, ValueError):
    """A system file (or a :class:`SystemSpec`) that cannot be read, names a bad value or a missing file."""


# ---------------------------------------------------------------------- the schema


@dataclass(frozen=True)
class ExposureSpec:
    """:class:`~pamc_torchrl.modules.switchers.ExposedSwitcher`'s settings: the switcher reads each view brightened so
    that its mean luminance reaches ``target_mean`` (a brighter view is left as it is), by at most ``max_gain``.

    Attributes:
        target_mean: the mean luminance (of 255) a darker view is brought to, in ``(0, 255]``.
        max_gain: the largest gain, >= 1.
    """

    target_mean: float = 160.0
    max_gain: float = 4.0

    def __post_init__(self) -> None:
        _check_number("switcher.exposure.target_mean", self.target_mean, 0.0, 255.0, left_open=True)
        _check_number("switcher.exposure.max_gain", self.max_gain, 1.0, None)


@dataclass(frozen=True)
class SwitcherSpec:
    """The switcher of a system.

    Attributes:
        file: a switcher file (:func:`~pamc_torchrl.training.checkpoint.save_switcher`), or :data:`OWN_SWITCHER`:
            the vision-system file's own; ``None`` with ``members``.
        members: two or more switcher files (each one switcher, not an ensemble), combined by ``combine`` into an
            :class:`~pamc_torchrl.modules.switchers.EnsembleSwitcher`; empty with ``file``.
        combine: one of :data:`~pamc_torchrl.modules.switchers.ENSEMBLE_REDUCTIONS` (``members`` only).
        threshold: the probability above which it says "visible" (``None``: the one stored in its file).
        exposure: :class:`ExposureSpec`: the switcher reads dim views brightened (``None``: the views as rendered).
    """

    file: str | None = OWN_SWITCHER
    members: tuple[str, ...] = ()
    combine: str | None = None
    threshold: float | None = None
    exposure: ExposureSpec | None = None

    def __post_init__(self) -> None:
        if isinstance(self.members, (str, bytes)) or not hasattr(self.members, "__iter__"):
            raise SystemFileError(f"switcher.members={self.members!r} is not allowed: expected a list of file paths")
        object.__setattr__(self, "members", tuple(self.members))
        if self.file is not None:
            _check_path("switcher.file", self.file)
            object.__setattr__(self, "file", os.fspath(self.file))
        for i, member in enumerate(self.members):
            _check_path(f"switcher.members[{i}]", member)
        object.__setattr__(self, "members", tuple(os.fspath(m) for m in self.members))
        if (self.file is None) == (not self.members):
            raise SystemFileError(f"switcher.file={self.file!r} with switcher.members={list(self.members)!r} is not "
                                  "allowed: name either one switcher file (or 'own') or two or more members")
        if self.members:
            if len(self.members) < 2:
                raise SystemFileError(f"switcher.members={list(self.members)!r} is not allowed: an ensemble needs two "
                                      "or more files (one switcher: switcher.file)")
            if self.combine not in ENSEMBLE_REDUCTIONS:
                raise SystemFileError(f"switcher.combine={self.combine!r} is not allowed: members are combined by one "
                                      f"of {', '.join(ENSEMBLE_REDUCTIONS)}")
        elif self.combine is not None:
            raise SystemFileError(f"switcher.combine={self.combine!r} is not allowed with switcher.file: it combines "
                                  "switcher.members (a file already holds its own combination)")
        if self.threshold is not None:
            _check_number("switcher.threshold", self.threshold, 0.0, 1.0, open_interval=True)
        if self.exposure is not None and not isinstance(self.exposure, (ExposureSpec, dict)):  # a dict: read next
            raise SystemFileError(f"switcher.exposure={self.exposure!r} is not allowed: expected a mapping with the "
                                  "fields target_mean, max_gain, or null")

    def describe(self) -> str:
        """One line: which switcher it is."""
        which = (f"{self.combine} of {', '.join(self.members)}" if self.members
                 else "the vision file's own" if self.file == OWN_SWITCHER else self.file)
        if self.exposure is not None:
            which += f", exposed to mean {self.exposure.target_mean:g} (gain <= {self.exposure.max_gain:g})"
        return which


@dataclass(frozen=True)
class StillViewGateSpec:
    """:class:`~pamc_torchrl.modules.switchers.StillViewGate`'s settings (its defaults where the file has none).

    Attributes:
        max_changed_share: a view counts as still when at most this share of its pixels changed, in ``[0, 1)``.
        lags: the steps back a view is compared with (integers >= 1).
        delta: a pixel changed when one of its channels moved by more than this (of 255).
    """

    max_changed_share: float = _GATE_DEFAULTS["max_changed_share"].default
    lags: tuple[int, ...] = tuple(_GATE_DEFAULTS["lags"].default)
    delta: float = _GATE_DEFAULTS["delta"].default

    def __post_init__(self) -> None:
        _check_number("gates.still_view.max_changed_share", self.max_changed_share, 0.0, 1.0, right_open=True)
        if isinstance(self.lags, (str, bytes)) or not hasattr(self.lags, "__iter__"):
            raise SystemFileError(f"gates.still_view.lags={self.lags!r} is not allowed: expected a list of integers "
                                  ">= 1 (the steps back a view is compared with)")
        object.__setattr__(self, "lags", tuple(self.lags))
        if not self.lags:
            raise SystemFileError("gates.still_view.lags=[] is not allowed: name one or more steps >= 1, e.g. [1, 2]")
        for i, lag in enumerate(self.lags):
            if isinstance(lag, bool) or not isinstance(lag, int) or lag < 1:
                raise SystemFileError(f"gates.still_view.lags[{i}]={lag!r} is not allowed: expected an integer >= 1")
        _check_number("gates.still_view.delta", self.delta, 0.0, 255.0, right_open=True)


@dataclass(frozen=True)
class HysteresisGateSpec:
    """:class:`~pamc_torchrl.modules.switchers.HysteresisGate`'s settings.

    Attributes:
        keep_threshold: a camera that was seeing at the last step stays seeing while the switcher's probability is
            above this, in ``(0, 1)`` (below the switcher's threshold it adds "seeing" labels).
    """

    keep_threshold: float = 0.3

    def __post_init__(self) -> None:
        _check_number("gates.hysteresis.keep_threshold", self.keep_threshold, 0.0, 1.0, open_interval=True)


@dataclass(frozen=True)
class ReacquireGateSpec:
    """:class:`~pamc_torchrl.modules.switchers.ReacquireGate`'s settings (it needs the system's ``memory``).

    Attributes:
        lost_threshold: in a world the memory has counted unseen for ``after_unseen_steps`` steps, a camera is seeing
            above this probability, in ``(0, 1)``.
        after_unseen_steps: steps without a seeing camera after which a world is lost (an integer >= 1).
    """

    lost_threshold: float = 0.2
    after_unseen_steps: int = 3

    def __post_init__(self) -> None:
        _check_number("gates.reacquire.lost_threshold", self.lost_threshold, 0.0, 1.0, open_interval=True)
        steps = self.after_unseen_steps
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise SystemFileError(f"gates.reacquire.after_unseen_steps={steps!r} is not allowed: expected an integer "
                                  ">= 1 (steps without a seeing camera)")


@dataclass(frozen=True)
class OnsetGateSpec:
    """:class:`~pamc_torchrl.modules.switchers.OnsetGate`'s settings.

    Attributes:
        steps: a camera is seeing only from this many consecutive "seeing" labels on (an integer >= 1).
    """

    steps: int = 2

    def __post_init__(self) -> None:
        if isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 1:
            raise SystemFileError(f"gates.onset.steps={self.steps!r} is not allowed: expected an integer >= 1")


@dataclass(frozen=True)
class ConsensusGateSpec:
    """:class:`~pamc_torchrl.modules.switchers.ConsensusGate`'s settings.

    Attributes:
        threshold_deg: a seeing camera this many degrees off the other seeing cameras' estimate is blind (> 0).
    """

    threshold_deg: float = 15.0

    def __post_init__(self) -> None:
        _check_number("gates.consensus.threshold_deg", self.threshold_deg, 0.0, None, left_open=True)


@dataclass(frozen=True)
class GatesSpec:
    """The gates after the switcher, applied in this order (``None``: that gate is off).

    Attributes:
        hysteresis: :class:`HysteresisGateSpec` (first: it adds "seeing" labels).
        reacquire: :class:`ReacquireGateSpec` (second: it adds "seeing" labels too).
        still_view: :class:`StillViewGateSpec`.
        onset: :class:`OnsetGateSpec`.
        consensus: :class:`ConsensusGateSpec`.
    """

    hysteresis: HysteresisGateSpec | None = None
    reacquire: ReacquireGateSpec | None = None
    still_view: StillViewGateSpec | None = None
    onset: OnsetGateSpec | None = None
    consensus: ConsensusGateSpec | None = None

    def __post_init__(self) -> None:
        for name, kind in (("hysteresis", HysteresisGateSpec), ("reacquire", ReacquireGateSpec),
                           ("still_view", StillViewGateSpec),
                           ("onset", OnsetGateSpec), ("consensus", ConsensusGateSpec)):
            value = getattr(self, name)
            if value is not None and not isinstance(value, (kind, dict)):  # a dict: a file's section, read next
                raise SystemFileError(f"gates.{name}={value!r} is not allowed: expected a {kind.__name__} or None")


@dataclass(frozen=True)
class MemorySpec:
    """:class:`~pamc_torchrl.modules.memory.LastSeenMemory` on the pose side.

    Attributes:
        start_at_aim: an episode starts from the point the cameras aim at (``False``: from nothing).
        after_horizon: who drives once nobody has seen the person for longer than the memory's horizon, one of
            :data:`~pamc_torchrl.modules.memory.MEMORY_AFTER_HORIZON`.
        search_amplitude_deg: with ``after_horizon: search``, the scan's half-width in yaw around the last estimate
            (``[0, 180]``; 0 holds the estimate, zoomed out).
        search_period_steps: with ``after_horizon: search``, the steps of one scan to and fro (an integer >= 2).
        search_zoom_scale: with ``after_horizon: search``, the search's zoom as a share of the zoom the reward
            expects at the estimate's distance (``[0, 1]``; 0: the widest view).
        motion_cue_pixels: > 0: a :class:`~pamc_torchrl.modules.motion_cue.MotionCue` that needs this many changed
            pixels of a still camera feeds the memory's estimate where no camera is called seeing (an integer
            >= 0; 0: no cue). Rendered envs only: the pose env runs the memory without it.
        track_prior_weight: the weight of the point the memory expected in its estimate from the seeing cameras
            (a number >= 0; 0: none; ``LastSeenMemory.track_prior_weight``). It holds the depth along a lone far
            ray. Also in the pose env.
        zoom_is_minimum_range: the memory reads a seeing camera's zoom as how far the person is at least (true) or
            as how far they are (false; ``LastSeenMemory.zoom_is_minimum_range``). Also in the pose env.
    """

    start_at_aim: bool = True
    after_horizon: str = "pose"
    search_amplitude_deg: float = SEARCH_AMPLITUDE_DEG
    search_period_steps: int = SEARCH_PERIOD_STEPS
    search_zoom_scale: float = SEARCH_ZOOM_SCALE
    motion_cue_pixels: int = 0
    track_prior_weight: float = 0.0
    zoom_is_minimum_range: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.start_at_aim, bool):
            raise SystemFileError(f"memory.start_at_aim={self.start_at_aim!r} is not allowed: expected true or false")
        if self.after_horizon not in MEMORY_AFTER_HORIZON:
            raise SystemFileError(f"memory.after_horizon={self.after_horizon!r} is not allowed: expected one of "
                                  f"{', '.join(MEMORY_AFTER_HORIZON)}")
        _check_number("memory.search_amplitude_deg", self.search_amplitude_deg, 0.0, 180.0)
        period = self.search_period_steps
        if isinstance(period, bool) or not isinstance(period, int) or period < 2:
            raise SystemFileError(f"memory.search_period_steps={period!r} is not allowed: expected an integer >= 2")
        _check_number("memory.search_zoom_scale", self.search_zoom_scale, 0.0, 1.0)
        pixels = self.motion_cue_pixels
        if isinstance(pixels, bool) or not isinstance(pixels, int) or pixels < 0:
            raise SystemFileError(f"memory.motion_cue_pixels={pixels!r} is not allowed: expected an integer >= 0 "
                                  "(0: no motion cue)")
        _check_number("memory.track_prior_weight", self.track_prior_weight, 0.0, None)
        if not isinstance(self.zoom_is_minimum_range, bool):
            raise SystemFileError(f"memory.zoom_is_minimum_range={self.zoom_is_minimum_range!r} is not allowed: "
                                  "expected true or false")

    def search(self) -> dict[str, float] | None:
        """The scan's settings as :func:`~pamc_torchrl.modules.systems.make_pose_side`'s ``memory_search``
        (``None`` unless ``after_horizon`` is ``search``)."""
        if self.after_horizon != "search":
            return None
        return {"amplitude_deg": float(self.search_amplitude_deg), "period_steps": int(self.search_period_steps),
                "zoom_scale": float(self.search_zoom_scale)}


@dataclass(frozen=True)
class VisionZoomSpec:
    """:class:`~pamc_torchrl.modules.zoom_governor.ZoomGovernor`'s settings.

    Attributes:
        tolerance: a seeing camera whose zoom is more than this off the reward's at the person's distance (as poses
            and labels say) zooms toward it instead of taking the vision controller's action; in ``(0, 2.3]`` (zoom
            units: one zoom action moves 0.25, the rig's range is 1 to 3.3).
        one_camera_zoom_in: whether the only seeing camera of a world (its distance from its axis and the aim-height
            plane, ill-conditioned at shallow angles) may be zoomed in; ``false``: only out.
    """

    tolerance: float = 0.5
    one_camera_zoom_in: bool = True

    def __post_init__(self) -> None:
        _check_number("vision_zoom.tolerance", self.tolerance, 0.0, 2.3, left_open=True)
        if not isinstance(self.one_camera_zoom_in, bool):
            raise SystemFileError(f"vision_zoom.one_camera_zoom_in={self.one_camera_zoom_in!r} is not allowed: "
                                  "expected true or false")


@dataclass(frozen=True)
class SystemSpec:
    """A phase-2 system as data: its files and settings (what a system file holds, paths resolved).

    Attributes:
        vision: the vision-system file (vision controller with ``head=own``, and its own switcher).
        pose: the pose controller's file.
        switcher: :class:`SwitcherSpec`.
        gates: :class:`GatesSpec`.
        memory: :class:`MemorySpec`, or ``None``: the pose side without LastSeenMemory.
        vision_zoom: :class:`VisionZoomSpec`, or ``None``: the vision controller's zoom as it chooses.
        description: free text.
        source: the file it was read from (``None``: built in Python); not a field of the file.
    """

    vision: str
    pose: str
    switcher: SwitcherSpec = field(default_factory=SwitcherSpec)
    gates: GatesSpec = field(default_factory=GatesSpec)
    memory: MemorySpec | None = None
    vision_zoom: VisionZoomSpec | None = None
    description: str = ""
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        _check_path("vision", self.vision)
        _check_path("pose", self.pose)
        object.__setattr__(self, "vision", os.fspath(self.vision))
        object.__setattr__(self, "pose", os.fspath(self.pose))
        for name, kind in (("switcher", SwitcherSpec), ("gates", GatesSpec)):
            if not isinstance(getattr(self, name), kind):
                raise SystemFileError(f"{name}={getattr(self, name)!r} is not allowed: expected a {kind.__name__}")
        if self.memory is not None and not isinstance(self.memory, MemorySpec):
            raise SystemFileError(f"memory={self.memory!r} is not allowed: expected a MemorySpec or None")
        if self.vision_zoom is not None and not isinstance(self.vision_zoom, VisionZoomSpec):
            raise SystemFileError(f"vision_zoom={self.vision_zoom!r} is not allowed: expected a VisionZoomSpec or None")
        if self.gates.reacquire is not None and self.memory is None:
            raise SystemFileError("gates.reacquire needs memory: the gate reads the memory's count of the steps "
                                  "without a seeing camera (set memory, or gates.reacquire: null)")
        if not isinstance(self.description, str):
            raise SystemFileError(f"description={self.description!r} is not allowed: expected text")

    def to_dict(self) -> dict[str, Any]:
        """The spec as a system file's fields (plain types; paths as resolved)."""
        data = asdict(self)
        data.pop("source")
        data["switcher"]["members"] = list(self.switcher.members)
        if self.gates.still_view is not None:
            data["gates"]["still_view"]["lags"] = list(self.gates.still_view.lags)
        return data

    def switcher_description(self) -> str:
        """Which switcher runs: its file, its members' combination, or ``"<vision file>'s own"``."""
        own = self.switcher.file == OWN_SWITCHER and not self.switcher.members
        which = self.switcher.describe()
        return f"{self.vision}'s own{which.removeprefix(SwitcherSpec().describe())}" if own else which

    def describe(self) -> str:
        """One line naming the parts (for tables and recordings)."""
        g = self.gates
        gates = [name for name, on in (("HysteresisGate", g.hysteresis), ("ReacquireGate", g.reacquire),
                                       ("StillViewGate", g.still_view),
                                       ("OnsetGate", g.onset), ("ConsensusGate", g.consensus)) if on is not None]
        return (f"vision controller ({self.vision}) + switcher ({self.switcher_description()})"
                + (f" with {' + '.join(gates)}" if gates else "")
                + (" + ZoomGovernor" if self.vision_zoom is not None else "")
                + f" + pose controller ({self.pose})" + ("" if self.memory is None else " with LastSeenMemory")
                + ("" if self.memory is None or not self.memory.motion_cue_pixels else " and a MotionCue")
                + ("" if self.memory is None or not self.memory.track_prior_weight else " and a track prior")
                + ("" if self.memory is None or not self.memory.zoom_is_minimum_range else ", the zoom a least range"))


# ---------------------------------------------------------------------- reading a file


def _check_path(name: str, value: Any) -> None:
    if not isinstance(value, (str, os.PathLike)) or not str(value):
        raise SystemFileError(f"{name}={value!r} is not allowed: expected a file path")


def _check_number(name: str, value: Any, low: float, high: float | None, *, open_interval: bool = False,
                  left_open: bool = False, right_open: bool = False) -> None:
    left_open, right_open = left_open or open_interval, right_open or open_interval
    allowed = (f"a number in {'(' if left_open else '['}{low:g}, {high:g}{')' if right_open else ']'}"
               if high is not None else f"a number {'>' if left_open else '>='} {low:g}")
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if ok:
        v = float(value)
        ok = v == v and (v > low if left_open else v >= low) and (high is None or (v < high if right_open else v <= high))
    if not ok:
        raise SystemFileError(f"{name}={value!r} is not allowed: expected {allowed}")


def _section(cls: type, data: Any, where: str, source: str) -> Any:
    """``cls`` from a mapping whose keys must be its fields (``where``: the field's path, for the message)."""
    if not isinstance(data, dict):
        raise SystemFileError(f"{source}: {where}={data!r} is not allowed: expected a mapping with the fields "
                              f"{', '.join(f.name for f in fields(cls) if f.name != 'source')}")
    allowed = [f.name for f in fields(cls) if f.name != "source"]
    unknown = [k for k in data if k not in allowed]
    if unknown:
        prefix = f"{where}." if where else ""
        raise SystemFileError(f"{source}: {prefix}{unknown[0]} is not a field of {where or 'a system file'}: "
                              f"allowed: {', '.join(allowed)}")
    try:
        return cls(**data)
    except SystemFileError as err:
        raise SystemFileError(f"{source}: {err}") from None


def _resolve(path: str, folder: Path) -> str:
    return path if path == OWN_SWITCHER or Path(path).is_absolute() else str(folder / path)


def load_system_spec(path: str | os.PathLike) -> SystemSpec:
    """The :class:`SystemSpec` of a system file, validated field by field; relative paths are read from the file's
    folder (``checkpoints/system.yaml``'s ``vision: vision_controller.pt`` is ``checkpoints/vision_controller.pt``).

    Raises:
        SystemFileError: the file is missing or not YAML, lacks ``vision`` / ``pose``, has an unknown key, a value
            of the wrong type or out of range (the message names the field, the value and what is allowed).
    """
    import yaml

    path = Path(path)
    if not path.is_file():
        raise SystemFileError(f"system file {str(path)!r} does not exist (the shipped one: {SYSTEM_FILE})")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise SystemFileError(f"system file {str(path)!r} is not valid YAML: {err}") from None
    source = f"system file {str(path)!r}"
    if not isinstance(data, dict):
        raise SystemFileError(f"{source} holds {type(data).__name__}, not a mapping with the fields "
                              "vision, pose, switcher, gates, memory, vision_zoom, description")
    allowed = [f.name for f in fields(SystemSpec) if f.name != "source"]
    unknown = [k for k in data if k not in allowed]
    if unknown:
        raise SystemFileError(f"{source}: {unknown[0]} is not a field of a system file: allowed: {', '.join(allowed)}")
    for name in ("vision", "pose"):
        if name not in data:
            raise SystemFileError(f"{source}: {name} is missing: name the {name} file (relative to {path.parent})")
    data = dict(data)
    switcher = _section(SwitcherSpec, data.get("switcher") or {}, "switcher", source)
    if switcher.exposure is not None:
        switcher = replace(switcher, exposure=_section(ExposureSpec, switcher.exposure, "switcher.exposure", source))
    gates_data = data.get("gates") or {}
    gates = _section(GatesSpec, gates_data, "gates", source)
    kinds = {"hysteresis": HysteresisGateSpec, "reacquire": ReacquireGateSpec, "still_view": StillViewGateSpec, "onset": OnsetGateSpec,
             "consensus": ConsensusGateSpec}
    gates = GatesSpec(**{name: None if gates_data.get(name) is None
                         else _section(kind, gates_data[name], f"gates.{name}", source) for name, kind in kinds.items()})
    memory = None if data.get("memory") is None else _section(MemorySpec, data["memory"], "memory", source)
    vision_zoom = (None if data.get("vision_zoom") is None
                   else _section(VisionZoomSpec, data["vision_zoom"], "vision_zoom", source))
    folder = path.parent
    switcher = replace(switcher, file=None if switcher.file is None else _resolve(switcher.file, folder),
                       members=tuple(_resolve(m, folder) for m in switcher.members))
    top = {k: v for k, v in data.items() if k not in ("switcher", "gates", "memory", "vision_zoom")}
    for name in ("vision", "pose"):
        if isinstance(top[name], str):
            top[name] = _resolve(top[name], folder)
    spec = _section(SystemSpec, {**top, "switcher": switcher, "gates": gates, "memory": memory,
                                 "vision_zoom": vision_zoom}, "", source)
    return replace(spec, source=str(path))


# ---------------------------------------------------------------------- the weights


@dataclass
class SystemParts:
    """The loaded modules of a :class:`SystemSpec` (eval mode; the pose controller frozen).

    Attributes:
        vision: the vision controller.
        switcher: the switcher (the file's, the vision file's own, or the members' ensemble), with the spec's
            threshold.
        pose: the pose controller (``None`` when loaded without it).
        env_kwargs: :class:`~pamc_torchrl.envs.SapienTrackingEnv` arguments the parts need: ``resolution`` (the vision
            controller's ``image_size``), the vision training's ``shader`` and ``shadows``, and ``crop_zoom`` where
            the switcher reads a crop.
    """

    vision: VisionController
    switcher: TensorDictModuleBase
    pose: PoseController | None
    env_kwargs: dict[str, Any]


def _existing(spec: SystemSpec, name: str, value: str) -> str:
    if not Path(value).is_file():
        where = f" (paths in {spec.source!r} are read from its folder)" if spec.source else ""
        raise SystemFileError(f"{_who(spec)}{name}={value!r} does not exist{where}")
    return value


def _who(spec: SystemSpec) -> str:
    return f"system file {spec.source!r}: " if spec.source else "system: "


def load_system_parts(spec: SystemSpec, *, device: str | torch.device = "cpu", head: str = FULL_SYSTEM_HEAD,
                      with_pose: bool = True) -> SystemParts:
    """Loads the weights a spec names, on ``device``.

    Args:
        spec: the system.
        device: torch device of the modules.
        head: the vision controller's head: :data:`~pamc_torchrl.modules.systems.FULL_SYSTEM_HEAD` (a system), or an
            ablation's (``mv`` / ``sv_p``: evaluated as SV, with their file's own switcher).
        with_pose: load the pose controller (not needed for ``sv`` and the ablations).

    Raises:
        SystemFileError: a file the spec names is missing, its vision controller has another head than ``head``
            (:func:`~pamc_torchrl.modules.systems.check_full_system_head`), or a member file holds an ensemble.
        CheckpointError: a file that cannot be read, or a switcher that cannot run beside the vision controller.
    """
    vision_path = _existing(spec, "vision", spec.vision)
    vision, own, data = load_vision_system(vision_path, map_location=device)
    if head == FULL_SYSTEM_HEAD:
        try:
            check_full_system_head(vision, f"{_who(spec)}vision={vision_path!r}")
        except ValueError as err:
            raise SystemFileError(str(err)) from None
    elif vision.config.head != head:
        raise SystemFileError(f"{_who(spec)}vision={vision_path!r} has head={vision.config.head!r}, not {head!r}")
    s = spec.switcher
    if s.members:
        members = []
        for i, member in enumerate(s.members):
            loaded, _ = load_switcher(_existing(spec, f"switcher.members[{i}]", member), map_location=device,
                                      vision_checkpoint=vision_path)
            if not isinstance(loaded, (LearnedSwitcher, CropSwitcher, MaskSwitcher)):
                raise SystemFileError(f"{_who(spec)}switcher.members[{i}]={member!r} holds a "
                                      f"{type(loaded).__name__}: a member is one switcher (name an ensemble's file "
                                      "as switcher.file)")
            members.append(loaded)
        switcher = EnsembleSwitcher(members, reduce=s.combine).eval()
    elif s.file == OWN_SWITCHER:
        switcher = own
    else:
        switcher, _ = load_switcher(_existing(spec, "switcher.file", s.file), map_location=device,
                                    vision_checkpoint=vision_path)
    if s.threshold is not None:
        switcher.threshold = float(s.threshold)
    if s.exposure is not None:
        switcher = ExposedSwitcher(switcher, target_mean=s.exposure.target_mean, max_gain=s.exposure.max_gain).eval()
    pose = None
    if with_pose:
        pose, _ = load_pose_controller(_existing(spec, "pose", spec.pose), map_location=device)
        freeze(pose.to(device))
    env_settings = dict(data.get("config", {}).get("env", {}))
    env_kwargs: dict[str, Any] = {"resolution": tuple(vision.config.image_size),
                                  "shader": env_settings.get("shader", "minimal"),
                                  "shadows": bool(env_settings.get("shadows", False))}
    if getattr(switcher, "crop_zoom", None) is not None:  # a CropSwitcher, or an ensemble with one
        env_kwargs["crop_zoom"] = switcher.crop_zoom
    return SystemParts(vision.to(device), switcher.to(device), pose, env_kwargs)


# ---------------------------------------------------------------------- the policy


def policy_settings(spec: SystemSpec) -> dict[str, Any]:
    """The gate and memory settings of a spec as :func:`~pamc_torchrl.modules.systems.make_phase2_policy` keywords
    (``pose_memory``, ``memory_*``, ``hysteresis_threshold``, ``reacquire_*``, ``still_view_*``, ``onset_steps``,
    ``consensus_deg``, ``zoom_tolerance``, ``zoom_one_camera_zoom_in``, ``memory_motion_cue_pixels``,
    ``memory_track_prior_weight``, ``memory_zoom_is_minimum_range``)."""
    g, m = spec.gates, spec.memory
    settings: dict[str, Any] = {
        "pose_memory": m is not None,
        "memory_start_at_aim": None if m is None else m.start_at_aim,
        "memory_after_horizon": None if m is None else m.after_horizon,
        "memory_search": None if m is None else m.search(),
        "memory_motion_cue_pixels": 0 if m is None else m.motion_cue_pixels,
        "memory_track_prior_weight": 0.0 if m is None else float(m.track_prior_weight),
        "memory_zoom_is_minimum_range": False if m is None else m.zoom_is_minimum_range,
        "hysteresis_threshold": None if g.hysteresis is None else g.hysteresis.keep_threshold,
        "reacquire_threshold": None if g.reacquire is None else g.reacquire.lost_threshold,
        "still_view_share": None if g.still_view is None else g.still_view.max_changed_share,
        "onset_steps": None if g.onset is None else g.onset.steps,
        "consensus_deg": None if g.consensus is None else g.consensus.threshold_deg,
        "zoom_tolerance": None if spec.vision_zoom is None else spec.vision_zoom.tolerance,
        "zoom_one_camera_zoom_in": True if spec.vision_zoom is None else spec.vision_zoom.one_camera_zoom_in,
    }
    if g.reacquire is not None:
        settings["reacquire_after_steps"] = g.reacquire.after_unseen_steps
    if g.still_view is not None:
        settings["still_view_lags"] = g.still_view.lags
        settings["still_view_delta"] = g.still_view.delta
    return settings


def pose_env_side(spec: SystemSpec, parts: SystemParts, world: WorldConfig) -> TensorDictModuleBase:
    """The pose side of ``spec`` as it runs in the pose env (``world``: that env's ``config``): the pose controller
    with the file's memory; after the memory's horizon its search, or the pose controller where the file hands over
    to the vision controller (the pose env has no images). The pose-env rows of the failure finder read it."""
    settings = policy_settings(spec)
    after = None if settings["memory_after_horizon"] == "vision" else settings["memory_after_horizon"]
    return make_pose_side(parts.pose, settings["pose_memory"], world, settings["memory_start_at_aim"], after,
                          settings["memory_search"], track_prior_weight=settings["memory_track_prior_weight"],
                          zoom_is_minimum_range=settings["memory_zoom_is_minimum_range"])


def compose_system(spec: SystemSpec, env, parts: SystemParts, *, variant: str = "ours") -> SwitchGatedPolicy:
    """The policy of ``spec`` from loaded ``parts``, for ``env`` (a base env or one wrapped in transforms: its base
    env's ``config`` aims the memory's cameras and its ``num_cameras`` shapes the gates' state).

    Args:
        spec: the system (its gates and memory).
        env: the env the policy will run in.
        parts: :func:`load_system_parts` of ``spec`` (or modules of your own with the same roles).
        variant: one of :data:`SYSTEM_VARIANTS`: ``ours`` (the system), ``gt_gate`` (the ground-truth visibility as
            the gate, with the spec's memory; the gates are left out) or ``sv`` (the vision controller on every camera).

    Raises:
        ValueError: an unknown ``variant``, a pose-side variant without ``parts.pose``, or a vision controller that is
            not the full system's.
    """
    if variant not in SYSTEM_VARIANTS:
        raise ValueError(f"variant={variant!r} is not allowed: expected one of {', '.join(SYSTEM_VARIANTS)}")
    if variant == "sv":
        return make_sv_policy(parts.vision, parts.switcher)
    if parts.pose is None:
        raise ValueError(f"variant={variant!r} needs the pose controller (load_system_parts(..., with_pose=True))")
    base = getattr(env, "base_env", env)
    settings = policy_settings(spec)
    if variant == "gt_gate":
        return make_gt_gate_policy(parts.vision, parts.switcher, parts.pose, pose_memory=settings["pose_memory"],
                                   world=base.config, memory_start_at_aim=settings["memory_start_at_aim"],
                                   memory_after_horizon=settings["memory_after_horizon"],
                                   memory_search=settings["memory_search"],
                                   zoom_tolerance=settings["zoom_tolerance"],
                                   zoom_one_camera_zoom_in=settings["zoom_one_camera_zoom_in"],
                                   memory_motion_cue_pixels=settings["memory_motion_cue_pixels"],
                                   num_cameras=base.num_cameras,
                                   memory_track_prior_weight=settings["memory_track_prior_weight"],
                                   memory_zoom_is_minimum_range=settings["memory_zoom_is_minimum_range"])
    return make_phase2_policy(parts.vision, parts.switcher, parts.pose, world=base.config,
                              num_cameras=base.num_cameras, **settings)


def check_env(parts: SystemParts, env, source: str = "system") -> None:
    """Refuses an env whose images the parts cannot read (no pixels, another size, no crop for a crop switcher).

    Raises:
        SystemFileError: the mismatch, with what the parts need.
    """
    base = getattr(env, "base_env", env)
    need = parts.env_kwargs
    resolution = getattr(base, "resolution", None)
    if resolution is None:
        raise SystemFileError(f"{source}: the env {type(base).__name__} renders no images; the vision controller "
                              f"reads {need['resolution'][0]}x{need['resolution'][1]} images: use "
                              f"SapienTrackingEnv(resolution={need['resolution']})")
    if tuple(resolution) != tuple(need["resolution"]):
        raise SystemFileError(f"{source}: the env renders resolution={tuple(resolution)}, but the vision controller "
                              f"was trained on {tuple(need['resolution'])}: make the env with "
                              f"resolution={tuple(need['resolution'])}")
    if need.get("crop_zoom") is not None and getattr(base, "crop_zoom", None) != need["crop_zoom"]:
        raise SystemFileError(f"{source}: the switcher reads crops at zoom {need['crop_zoom']}, the env renders "
                              f"crop_zoom={getattr(base, 'crop_zoom', None)}: make the env with "
                              f"crop_zoom={need['crop_zoom']}")


def load_system(path: str | os.PathLike | SystemSpec, env, *, device: str | torch.device | None = None,
                variant: str = "ours") -> SwitchGatedPolicy:
    """The policy a system file describes, for ``env``.

    Examples:
        >>> from pamc_torchrl import load_system  # doctest: +SKIP
        >>> env = SapienTrackingEnv("garden", num_envs=2, num_cameras=4, resolution=(80, 80))  # doctest: +SKIP
        >>> policy = load_system("checkpoints/system.yaml", env)  # doctest: +SKIP
        >>> make_tracking_env(env, policy).rollout(100, policy)  # doctest: +SKIP

    Args:
        path: a system file (``checkpoints/system.yaml``: the shipped system) or a :class:`SystemSpec`.
        env: a :class:`~pamc_torchrl.envs.SapienTrackingEnv` (or a TransformedEnv over one) rendering the vision
            controller's image size; run the policy in ``make_tracking_env(env, policy)`` (its state primers).
        device: device of the modules (``None``: the env's).
        variant: one of :data:`SYSTEM_VARIANTS` (see :func:`compose_system`).

    Returns:
        A :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy`.

    Raises:
        SystemFileError: a bad file (see :func:`load_system_spec`, :func:`load_system_parts`) or an env the parts
            cannot read (:func:`check_env`).
        CheckpointError: a weight file that cannot be read.
    """
    spec = path if isinstance(path, SystemSpec) else load_system_spec(path)
    device = getattr(getattr(env, "base_env", env), "device", None) if device is None else device
    parts = load_system_parts(spec, device=device or "cpu", with_pose=variant != "sv")
    check_env(parts, env, (_who(spec).removesuffix(": ")))
    return compose_system(spec, env, parts, variant=variant)

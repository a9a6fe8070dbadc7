"""The shipped system as data: checkpoints/system.yaml, read by load_system_spec and built by load_system.

The policy load_system builds from the shipped file is the composition the file describes (rolled out side by side
on SAPIEN-rendered worlds: the same actions, labels and probabilities); a bad file is one clear error."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import torch

from pamc_torchrl import SystemSpec, load_system, load_system_spec
from pamc_torchrl.envs import keys
from pamc_torchrl.modules.systems import freeze, make_phase2_policy
from pamc_torchrl.training.checkpoint import load_pose_controller, load_switcher, load_vision_system
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, deterministic_rollout, make_base_env
from pamc_torchrl.modules import ExposedSwitcher
from pamc_torchrl.training.system import (ExposureSpec, GatesSpec, MemorySpec, StillViewGateSpec, SwitcherSpec,
                                          SystemFileError, load_system_parts)

REPO = Path(__file__).resolve().parents[2]
SYSTEM = REPO / "checkpoints" / "system.yaml"
CHECKPOINTS = REPO / "checkpoints"
COMPARED = (keys.ACTION, keys.SWITCH_LABEL, keys.SWITCH_PROB, keys.CONTROLLER, keys.VISION_ACTION, keys.POSE_ACTION)


def _env(seed: int = 3, **kwargs):
    return make_base_env("sapien", "random_room", num_envs=2, num_cameras=4, max_steps=30, seed=seed,
                         resolution=(80, 80), early_termination=False, **kwargs)


def _rollout(base, policy, steps: int = 30):
    return deterministic_rollout(base, policy, steps, exclude=IMAGE_KEYS)


def test_the_shipped_file_names_the_shipped_parts():
    spec = load_system_spec(SYSTEM)
    assert spec.vision == str(CHECKPOINTS / "vision_controller.pt")
    assert spec.pose == str(CHECKPOINTS / "pose_controller.pt")
    assert spec.switcher == SwitcherSpec(file=str(CHECKPOINTS / "switcher.pt"),
                                         exposure=ExposureSpec(target_mean=120, max_gain=8))
    assert spec.gates == GatesSpec(still_view=StillViewGateSpec(0.0, (1, 2, 3, 4, 5, 6, 7, 8), 8.0))
    assert spec.memory == MemorySpec(start_at_aim=True, after_horizon="search", search_amplitude_deg=0,
                                     motion_cue_pixels=3, track_prior_weight=0.3, zoom_is_minimum_range=True)
    assert spec.vision_zoom is None
    parts = load_system_parts(spec)
    exposed = parts.switcher
    assert type(exposed).__name__ == "ExposedSwitcher" and (exposed.target_mean, exposed.max_gain) == (120, 8)
    assert type(exposed.switcher).__name__ == "EnsembleSwitcher" and exposed.switcher.reduce == "min"
    assert [type(m).__name__ for m in exposed.switcher.members] == ["MaskSwitcher"] * 2
    assert parts.env_kwargs == {"resolution": (80, 80), "shader": "minimal", "shadows": False}


@pytest.mark.sapien
def test_load_system_is_the_composition_the_file_describes():
    """The shipped file's policy against the parts loaded by hand and composed as the file says."""
    vision, _, _ = load_vision_system(CHECKPOINTS / "vision_controller.pt", head="own")
    switcher, _ = load_switcher(CHECKPOINTS / "switcher.pt", vision_checkpoint=CHECKPOINTS / "vision_controller.pt")
    switcher = ExposedSwitcher(switcher, target_mean=120.0, max_gain=8.0)
    pose, _ = load_pose_controller(CHECKPOINTS / "pose_controller.pt")
    freeze(pose)
    by_hand_env = _env()
    by_hand = make_phase2_policy(vision, switcher, pose, pose_memory=True, world=by_hand_env.config,
                                 still_view_share=0.0, num_cameras=4, still_view_lags=(1, 2, 3, 4, 5, 6, 7, 8),
                                 memory_start_at_aim=True, memory_after_horizon="search",
                                 memory_search={"amplitude_deg": 0.0, "period_steps": 20},
                                 memory_motion_cue_pixels=3, memory_track_prior_weight=0.3,
                                 memory_zoom_is_minimum_range=True)
    expected = _rollout(by_hand_env, by_hand)
    env = _env()
    got = _rollout(env, load_system(SYSTEM, env))
    for key in COMPARED:
        assert torch.equal(got.get(key), expected.get(key)), key
    assert (got.get(keys.SWITCH_LABEL) == 0).any() and (got.get(keys.SWITCH_LABEL) == 1).any()  # both sides drove



def _file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "system.yaml"
    path.write_text(text)
    return path


SHIPPED_TEXT = SYSTEM.read_text()
VISION, POSE = CHECKPOINTS / "vision_controller.pt", CHECKPOINTS / "pose_controller.pt"


@pytest.mark.parametrize(("text", "match"), [
    ("visoin: a.pt\n", r"visoin is not a field of a system file: allowed: vision, pose, switcher, gates"),
    ("pose: p.pt\n", "vision is missing"),
    ("vision: v.pt\npose: p.pt\ngates: {still_view: {lag: [1]}}\n",
     r"gates.still_view.lag is not a field .* allowed: max_changed_share, lags, delta"),
    ("vision: v.pt\npose: p.pt\ngates: {still_view: {max_changed_share: zero}}\n",
     r"gates.still_view.max_changed_share='zero' is not allowed: expected a number in \[0, 1\)"),
    ("vision: v.pt\npose: p.pt\ngates: {still_view: {lags: [1, 0]}}\n",
     r"gates.still_view.lags\[1\]=0 is not allowed: expected an integer >= 1"),
    ("vision: v.pt\npose: p.pt\ngates: {onset: {steps: 1.5}}\n", r"gates.onset.steps=1.5 is not allowed"),
    ("vision: v.pt\npose: p.pt\ngates: {hysteresis: {keep_threshold: 1}}\n",
     r"gates.hysteresis.keep_threshold=1 is not allowed: expected a number in \(0, 1\)"),
    ("vision: v.pt\npose: p.pt\ngates: {hysteresis: {threshold: 0.3}}\n",
     r"gates.hysteresis.threshold is not a field .* allowed: keep_threshold"),
    ("vision: v.pt\npose: p.pt\nmemory: {}\ngates: {reacquire: {lost_threshold: 0}}\n",
     r"gates.reacquire.lost_threshold=0 is not allowed: expected a number in \(0, 1\)"),
    ("vision: v.pt\npose: p.pt\nmemory: {}\ngates: {reacquire: {after_unseen_steps: 0}}\n",
     r"gates.reacquire.after_unseen_steps=0 is not allowed: expected an integer >= 1"),
    ("vision: v.pt\npose: p.pt\nmemory: {}\ngates: {reacquire: {threshold: 0.2}}\n",
     r"gates.reacquire.threshold is not a field .* allowed: lost_threshold, after_unseen_steps"),
    ("vision: v.pt\npose: p.pt\ngates: {reacquire: {lost_threshold: 0.2}}\n",
     r"gates.reacquire needs memory: .* \(set memory, or gates.reacquire: null\)"),
    ("vision: v.pt\npose: p.pt\nswitcher: {exposure: {target_mean: 0}}\n",
     r"switcher.exposure.target_mean=0 is not allowed: expected a number in \(0, 255\]"),
    ("vision: v.pt\npose: p.pt\nswitcher: {exposure: {target_mean: 160, max_gain: 0.5}}\n",
     r"switcher.exposure.max_gain=0.5 is not allowed: expected a number >= 1"),
    ("vision: v.pt\npose: p.pt\nswitcher: {exposure: {gain: 2}}\n",
     r"switcher.exposure.gain is not a field .* allowed: target_mean, max_gain"),
    ("vision: v.pt\npose: p.pt\nswitcher: {exposure: 2}\n", r"switcher.exposure=2 is not allowed: expected a mapping"),
    ("vision: v.pt\npose: p.pt\ngates: {consensus: {threshold_deg: 0}}\n",
     r"gates.consensus.threshold_deg=0 is not allowed: expected a number > 0"),
    ("vision: v.pt\npose: p.pt\ngates: {motion: null}\n", r"gates.motion is not a field"),
    ("vision: v.pt\npose: p.pt\nmemory: {after_horizon: sweep}\n",
     r"memory.after_horizon='sweep' is not allowed: expected one of pose, vision, search"),
    ("vision: v.pt\npose: p.pt\nmemory: {start_at_aim: 1}\n", r"memory.start_at_aim=1 is not allowed"),
    ("vision: v.pt\npose: p.pt\nmemory: {after_horizon: search, search_amplitude_deg: 200}\n",
     r"memory.search_amplitude_deg=200 is not allowed: expected a number in \[0, 180\]"),
    ("vision: v.pt\npose: p.pt\nmemory: {after_horizon: search, search_period_steps: 1}\n",
     r"memory.search_period_steps=1 is not allowed: expected an integer >= 2"),
    ("vision: v.pt\npose: p.pt\nmemory: {motion_cue_pixels: -1}\n",
     r"memory.motion_cue_pixels=-1 is not allowed: expected an integer >= 0 \(0: no motion cue\)"),
    ("vision: v.pt\npose: p.pt\nmemory: {motion_cue_pixels: 2.5}\n", r"memory.motion_cue_pixels=2.5 is not allowed"),
    ("vision: v.pt\npose: p.pt\nmemory: {track_prior_weight: -0.5}\n",
     r"memory.track_prior_weight=-0.5 is not allowed: expected a number >= 0"),
    ("vision: v.pt\npose: p.pt\nmemory: {track_prior_weight: heavy}\n", r"memory.track_prior_weight='heavy' is not allowed"),
    ("vision: v.pt\npose: p.pt\nmemory: {after_horizon: search, search_zoom_scale: 2}\n",
     r"memory.search_zoom_scale=2 is not allowed: expected a number in \[0, 1\]"),
    ("vision: v.pt\npose: p.pt\nmemory: on\n", r"memory=True is not allowed: expected a mapping"),
    ("vision: v.pt\npose: p.pt\nvision_zoom: {tolerance: 0}\n",
     r"vision_zoom.tolerance=0 is not allowed: expected a number in \(0, 2.3\]"),
    ("vision: v.pt\npose: p.pt\nvision_zoom: {tol: 0.5}\n",
     r"vision_zoom.tol is not a field .* allowed: tolerance, one_camera_zoom_in"),
    ("vision: v.pt\npose: p.pt\nvision_zoom: {one_camera_zoom_in: 0}\n",
     r"vision_zoom.one_camera_zoom_in=0 is not allowed: expected true or false"),
    ("vision: v.pt\npose: p.pt\nswitcher: {file: s.pt, combine: min}\n",
     r"switcher.combine='min' is not allowed with switcher.file"),
    ("vision: v.pt\npose: p.pt\nswitcher: {file: null, members: [a.pt]}\n", r"an ensemble needs two or more"),
    ("vision: v.pt\npose: p.pt\nswitcher: {file: null, members: [a.pt, b.pt], combine: median}\n",
     r"switcher.combine='median' is not allowed: .* mean, min, max"),
    ("vision: v.pt\npose: p.pt\nswitcher: {threshold: 1.5}\n", r"switcher.threshold=1.5 is not allowed"),
    ("vision: 3\npose: p.pt\n", r"vision=3 is not allowed: expected a file path"),
    ("vision: v.pt\npose: p.pt\ndescription: [a]\n", r"description=\['a'\] is not allowed: expected text"),
    ("[vision, pose]\n", "holds list, not a mapping"),
    ("vision: [\n", "is not valid YAML"),
])
def test_a_bad_file_is_one_clear_error(tmp_path, text, match):
    path = _file(tmp_path, text)
    with pytest.raises(SystemFileError, match=match) as err:
        load_system_spec(path)
    assert str(path) in str(err.value)  # the message names the file


def test_missing_files_are_named(tmp_path):
    with pytest.raises(SystemFileError, match="system file .*nowhere.yaml' does not exist"):
        load_system_spec(tmp_path / "nowhere.yaml")
    spec = load_system_spec(_file(tmp_path, SHIPPED_TEXT))  # the shipped file elsewhere: its paths are read there
    assert spec.vision == str(tmp_path / "vision_controller.pt")
    with pytest.raises(SystemFileError, match=r"vision='.*vision_controller.pt' does not exist \(paths in .* are read "
                                              r"from its folder\)"):
        load_system_parts(spec)
    with pytest.raises(SystemFileError, match=r"switcher.file='.*nope.pt' does not exist"):
        load_system_parts(replace(load_system_spec(SYSTEM), switcher=SwitcherSpec(file=str(tmp_path / "nope.pt"))))
    with pytest.raises(SystemFileError, match=r"pose='.*nope.pt' does not exist"):
        load_system_parts(replace(load_system_spec(SYSTEM), pose=str(tmp_path / "nope.pt")))


def test_an_ablation_is_not_the_systems_vision_controller(tmp_path):
    path = _file(tmp_path, f"vision: {CHECKPOINTS / 'ablation_mv.pt'}\npose: {POSE}\n")
    with pytest.raises(SystemFileError, match=r"vision=.*ablation_mv.pt.*head='mv' is not allowed: the full system's "
                                              r"vision controller has head='own'"):
        load_system_parts(load_system_spec(path))


def test_members_are_combined_and_an_ensemble_is_not_a_member(tmp_path):
    member = CHECKPOINTS / "members" / "mask_switcher.pt"
    path = _file(tmp_path, f"vision: {VISION}\npose: {POSE}\n"
                           f"switcher: {{file: null, members: [{member}, {member}], combine: max, threshold: 0.3}}\n")
    parts = load_system_parts(load_system_spec(path), with_pose=False)
    assert parts.switcher.reduce == "max" and parts.switcher.threshold == 0.3 and len(parts.switcher.members) == 2
    assert parts.pose is None
    shipped = CHECKPOINTS / "switcher.pt"
    path = _file(tmp_path, f"vision: {VISION}\npose: {POSE}\n"
                           f"switcher: {{file: null, members: [{shipped}, {member}], combine: min}}\n")
    with pytest.raises(SystemFileError, match=r"switcher.members\[0\]=.*switcher.pt' holds a EnsembleSwitcher"):
        load_system_parts(load_system_spec(path))


def _shipped_copy(tmp_path: Path, *edits: tuple[str, str]) -> Path:
    """checkpoints/system.yaml with each ``(old, new)`` edit made once (each must be there), its files by absolute
    path, written to ``tmp_path``."""
    text = SHIPPED_TEXT
    for old, new in edits:
        assert old in text, f"{old!r} is not in checkpoints/system.yaml"
        text = text.replace(old, new, 1)
    path = tmp_path / "system.yaml"
    path.write_text(text.replace("vision: vision_controller.pt", f"vision: {VISION}")
                    .replace("pose: pose_controller.pt", f"pose: {POSE}")
                    .replace("file: switcher.pt", f"file: {CHECKPOINTS / 'switcher.pt'}"))
    return path


def test_a_hysteresis_gate_runs_first_on_the_files_switcher(tmp_path):
    """gates.hysteresis wraps the switcher itself; the still-view gate acts on its labels."""
    from pamc_torchrl.envs import PoseTrackingEnv
    from pamc_torchrl.modules import HysteresisGate, StillViewGate
    from pamc_torchrl.training.system import compose_system, policy_settings

    spec = load_system_spec(_shipped_copy(tmp_path, ("gates:", "gates:\n  hysteresis: {keep_threshold: 0.25}")))
    assert policy_settings(spec)["hysteresis_threshold"] == 0.25
    assert "HysteresisGate + StillViewGate" in spec.describe()
    policy = compose_system(spec, PoseTrackingEnv("square", num_envs=1, num_cameras=4, seed=0),
                            load_system_parts(spec))
    gate = policy.switcher
    assert isinstance(gate, StillViewGate) and isinstance(gate.switcher, HysteresisGate)
    assert gate.switcher.keep_threshold == 0.25 and gate.switcher.switcher.threshold == gate.threshold


def test_a_reacquire_gate_runs_after_the_hysteresis_gate_and_before_the_still_view_gate(tmp_path):
    """gates.reacquire wraps the (exposed) switcher, or the hysteresis gate where there is one; the still-view gate
    acts on its labels."""
    from pamc_torchrl.envs import PoseTrackingEnv
    from pamc_torchrl.modules import ExposedSwitcher, HysteresisGate, ReacquireGate, StillViewGate
    from pamc_torchrl.training.system import compose_system, policy_settings

    env = PoseTrackingEnv("square", num_envs=1, num_cameras=4, seed=0)
    spec = load_system_spec(_shipped_copy(tmp_path, ("gates:", "gates:\n  reacquire: {lost_threshold: 0.15}")))
    settings = policy_settings(spec)
    assert settings["reacquire_threshold"] == 0.15 and settings["reacquire_after_steps"] == 3
    assert "ReacquireGate + StillViewGate" in spec.describe()
    gate = compose_system(spec, env, load_system_parts(spec)).switcher
    assert isinstance(gate, StillViewGate) and isinstance(gate.switcher, ReacquireGate)
    assert isinstance(gate.switcher.switcher, ExposedSwitcher) and gate.switcher.lost_threshold == 0.15
    both = load_system_spec(_shipped_copy(tmp_path, ("gates:", "gates:\n  hysteresis: {keep_threshold: 0.3}\n"
                                                               "  reacquire: {after_unseen_steps: 5}")))
    gate = compose_system(both, env, load_system_parts(both)).switcher
    assert isinstance(gate.switcher, ReacquireGate) and isinstance(gate.switcher.switcher, HysteresisGate)
    assert gate.switcher.after_unseen_steps == 5 and gate.switcher.lost_threshold == 0.2
    with pytest.raises(SystemFileError, match="gates.reacquire needs memory"):
        replace(spec, memory=None)


def test_an_exposed_switcher_is_the_files_switcher_reading_brightened_views(tmp_path):
    """switcher.exposure wraps the file's switcher (inside the gates); its threshold is the file's."""
    from pamc_torchrl.envs import PoseTrackingEnv
    from pamc_torchrl.modules import ExposedSwitcher, StillViewGate
    from pamc_torchrl.training.system import compose_system

    spec = load_system_spec(_shipped_copy(tmp_path, ("threshold: null", "threshold: 0.4"),
                                          ("target_mean: 120", "target_mean: 150"), ("max_gain: 8", "max_gain: 3")))
    assert "exposed to mean 150 (gain <= 3)" in spec.describe()
    assert spec.to_dict()["switcher"]["exposure"] == {"target_mean": 150, "max_gain": 3}
    policy = compose_system(spec, PoseTrackingEnv("square", num_envs=1, num_cameras=4, seed=0),
                            load_system_parts(spec))
    gate = policy.switcher
    assert isinstance(gate, StillViewGate) and isinstance(gate.switcher, ExposedSwitcher)
    assert gate.switcher.target_mean == 150 and gate.switcher.max_gain == 3 and gate.threshold == 0.4


def test_a_zoom_governor_rewrites_the_vision_action_after_the_switch(tmp_path):
    """vision_zoom puts a ZoomGovernor with the env's rig and reward after the switch; off by default."""
    from pamc_torchrl.envs import PoseTrackingEnv
    from pamc_torchrl.modules.zoom_governor import ZoomGovernor
    from pamc_torchrl.training.system import compose_system, policy_settings

    env = PoseTrackingEnv("square", num_envs=1, num_cameras=4, seed=0)
    shipped = load_system_spec(SYSTEM)
    assert compose_system(shipped, env, load_system_parts(shipped)).vision_refiner is None
    spec = load_system_spec(_shipped_copy(tmp_path, ("gates:", "vision_zoom: {tolerance: 0.75}\ngates:")))
    assert policy_settings(spec)["zoom_tolerance"] == 0.75 and "ZoomGovernor" in spec.describe()
    assert spec.to_dict()["vision_zoom"] == {"tolerance": 0.75, "one_camera_zoom_in": True}
    policy = compose_system(spec, env, load_system_parts(spec))
    assert isinstance(policy.vision_refiner, ZoomGovernor) and policy.vision_refiner.tolerance == 0.75
    assert policy.vision_refiner.rig == env.config.rig
    gt = compose_system(spec, env, load_system_parts(spec), variant="gt_gate")
    assert isinstance(gt.vision_refiner, ZoomGovernor)
    out = load_system_spec(_shipped_copy(tmp_path, ("gates:", "vision_zoom: {one_camera_zoom_in: false}\ngates:")))
    assert compose_system(out, env, load_system_parts(out)).vision_refiner.one_camera_zoom_in is False


def test_a_motion_cue_feeds_the_memory_of_the_system_and_of_its_gt_gate_variant(tmp_path):
    """memory.motion_cue_pixels gives the memory a MotionCue with the env's rig and cameras (the shipped file's 3);
    0 (the default) none."""
    from pamc_torchrl.modules.motion_cue import MotionCue
    from pamc_torchrl.training.system import compose_system, policy_settings

    env = _env()
    off = load_system_spec(_shipped_copy(tmp_path, ("motion_cue_pixels: 3", "motion_cue_pixels: 0")))
    assert compose_system(off, env, load_system_parts(off)).pose.motion_cue is None
    spec = load_system_spec(_shipped_copy(tmp_path, ("motion_cue_pixels: 3", "motion_cue_pixels: 5")))
    assert policy_settings(spec)["memory_motion_cue_pixels"] == 5 and "and a MotionCue" in spec.describe()
    for variant in ("ours", "gt_gate"):
        cue = compose_system(spec, env, load_system_parts(spec), variant=variant).pose.motion_cue
        assert isinstance(cue, MotionCue) and cue.min_pixels == 5 and cue.num_cameras == 4
        assert cue.image_size == (80, 80) and cue.rig == env.config.rig
    rollout = _rollout(env, load_system(spec, env), steps=4)
    assert rollout.get(keys.MOTION_CUE).shape == (2, 4, 4, 1)
    assert keys.MOTION_VIEW not in rollout.keys(True)  # a kept image is left out of stored rollouts
    env.close()


def test_a_track_prior_weighs_the_memory_of_the_system_its_gt_gate_variant_and_its_pose_env_side(tmp_path):
    """memory.track_prior_weight reaches every LastSeenMemory the file builds (0, the default, none)."""
    from pamc_torchrl.envs import PoseTrackingEnv
    from pamc_torchrl.training.system import compose_system, policy_settings, pose_env_side

    env = PoseTrackingEnv("square", num_envs=1, num_cameras=4, seed=0)
    assert MemorySpec().track_prior_weight == 0.0
    spec = load_system_spec(_shipped_copy(tmp_path, ("track_prior_weight: 0.3", "track_prior_weight: 0.7")))
    assert policy_settings(spec)["memory_track_prior_weight"] == 0.7 and "and a track prior" in spec.describe()
    parts = load_system_parts(spec)
    for variant in ("ours", "gt_gate"):
        assert compose_system(spec, env, parts, variant=variant).pose.track_prior_weight == 0.7
    assert pose_env_side(spec, parts, env.config).track_prior_weight == 0.7
    off = load_system_spec(_shipped_copy(tmp_path, ("track_prior_weight: 0.3", "track_prior_weight: 0")))
    assert compose_system(off, env, load_system_parts(off)).pose.track_prior_weight == 0.0


def test_a_least_range_reaches_the_memory_of_the_system_its_gt_gate_variant_and_its_pose_env_side(tmp_path):
    """memory.zoom_is_minimum_range reaches every LastSeenMemory the file builds (false, the default, off), and a
    value that is not a boolean is one error naming the field."""
    from pamc_torchrl.envs import PoseTrackingEnv
    from pamc_torchrl.training.system import compose_system, policy_settings, pose_env_side

    env = PoseTrackingEnv("square", num_envs=1, num_cameras=4, seed=0)
    assert MemorySpec().zoom_is_minimum_range is False
    spec = load_system_spec(SYSTEM)  # the shipped file reads the zoom as a least range (since release 0.15)
    assert policy_settings(spec)["memory_zoom_is_minimum_range"] is True
    assert spec.describe().endswith("the zoom a least range")
    parts = load_system_parts(spec)
    for variant in ("ours", "gt_gate"):
        assert compose_system(spec, env, parts, variant=variant).pose.zoom_is_minimum_range is True
    assert pose_env_side(spec, parts, env.config).zoom_is_minimum_range is True
    off = load_system_spec(_shipped_copy(tmp_path, ("zoom_is_minimum_range: true", "zoom_is_minimum_range: false")))
    assert compose_system(off, env, load_system_parts(off)).pose.zoom_is_minimum_range is False
    with pytest.raises(SystemFileError, match="memory.zoom_is_minimum_range"):
        load_system_spec(_shipped_copy(tmp_path, ("zoom_is_minimum_range: true", "zoom_is_minimum_range: 2")))


def test_a_spec_in_python_and_its_dict():
    spec = SystemSpec(vision=str(VISION), pose=str(POSE), memory=MemorySpec())
    assert spec.switcher.file == "own" and spec.gates == GatesSpec() and spec.source is None
    assert spec.describe() == (f"vision controller ({VISION}) + switcher ({VISION}'s own) + pose controller ({POSE}) "
                               "with LastSeenMemory")
    shipped = load_system_spec(SYSTEM)
    assert shipped.to_dict()["gates"]["still_view"]["lags"] == [1, 2, 3, 4, 5, 6, 7, 8]
    with pytest.raises(SystemFileError, match="switcher=.* is not allowed: expected a SwitcherSpec"):
        SystemSpec(vision="v.pt", pose="p.pt", switcher={"file": "own"})


@pytest.mark.sapien
def test_the_env_must_render_what_the_parts_read():
    from pamc_torchrl.envs import PoseTrackingEnv

    with pytest.raises(SystemFileError, match="renders no images; the vision controller reads 80x80 images"):
        load_system(SYSTEM, PoseTrackingEnv("random_room", num_envs=1))
    small = make_base_env("sapien", "random_room", num_envs=1, num_cameras=2, max_steps=5, seed=0, resolution=(48, 48))
    try:
        with pytest.raises(SystemFileError, match=r"renders resolution=\(48, 48\), but the vision controller was "
                                                  r"trained on \(80, 80\)"):
            load_system(SYSTEM, small)
    finally:
        small.close()

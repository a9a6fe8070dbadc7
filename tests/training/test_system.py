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
from pamc_torchrl.training.rollouts import IMAGE_KEYS, deterministic_rollout, make_base_env
from pamc_torchrl.training.system import (GatesSpec, MemorySpec, StillViewGateSpec, SwitcherSpec, SystemFileError,
                                          load_system_parts)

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
    assert spec.switcher == SwitcherSpec(file=str(CHECKPOINTS / "switcher.pt"))
    assert spec.gates == GatesSpec(still_view=StillViewGateSpec(0.0, (1, 2, 3, 4, 5, 6, 7, 8), 8.0))
    assert spec.memory == MemorySpec(start_at_aim=True, after_horizon="pose")
    parts = load_system_parts(spec)
    assert type(parts.switcher).__name__ == "EnsembleSwitcher" and parts.switcher.reduce == "min"
    assert [type(m).__name__ for m in parts.switcher.members] == ["MaskSwitcher"] * 2
    assert parts.env_kwargs == {"resolution": (80, 80), "shader": "minimal", "shadows": False}


@pytest.mark.sapien
def test_load_system_is_the_composition_the_file_describes():
    """The shipped file's policy against the parts loaded by hand and composed as the file says."""
    vision, _, _ = load_vision_system(CHECKPOINTS / "vision_controller.pt", head="own")
    switcher, _ = load_switcher(CHECKPOINTS / "switcher.pt", vision_checkpoint=CHECKPOINTS / "vision_controller.pt")
    pose, _ = load_pose_controller(CHECKPOINTS / "pose_controller.pt")
    freeze(pose)
    by_hand_env = _env()
    by_hand = make_phase2_policy(vision, switcher, pose, pose_memory=True, world=by_hand_env.config,
                                 still_view_share=0.0, num_cameras=4, still_view_lags=(1, 2, 3, 4, 5, 6, 7, 8),
                                 memory_start_at_aim=True)
    expected = _rollout(by_hand_env, by_hand)
    env = _env()
    got = _rollout(env, load_system(SYSTEM, env))
    for key in COMPARED:
        assert torch.equal(got.get(key), expected.get(key)), key
    assert (got.get(keys.SWITCH_LABEL) == 0).any() and (got.get(keys.SWITCH_LABEL) == 1).any()  # both sides drove


@pytest.mark.sapien
def test_load_system_is_make_shipped_policy():  # the old route, before it goes
    from pamc_torchrl.modules.systems import make_shipped_policy

    vision, _, _ = load_vision_system(CHECKPOINTS / "vision_controller.pt", head="own")
    switcher, _ = load_switcher(CHECKPOINTS / "switcher.pt", vision_checkpoint=CHECKPOINTS / "vision_controller.pt")
    pose, _ = load_pose_controller(CHECKPOINTS / "pose_controller.pt")
    freeze(pose)
    old_env = _env(seed=5)
    expected = _rollout(old_env, make_shipped_policy(vision, switcher, pose, old_env))
    env = _env(seed=5)
    got = _rollout(env, load_system(SYSTEM, env))
    for key in COMPARED:
        assert torch.equal(got.get(key), expected.get(key)), key

"""The phase-2 system builders: the full system takes the full system's vision controller only."""

from __future__ import annotations

from pathlib import Path

import pytest

from pamc_torchrl.modules import LearnedSwitcher, PoseController, VisionController, VisionControllerConfig
from pamc_torchrl.modules.systems import FULL_SYSTEM_HEAD, make_gt_gate_policy, make_phase2_policy, make_sv_policy
from pamc_torchrl.modules.vision import HEADS
from pamc_torchrl.training.checkpoint import load_pose_controller, load_vision_system
from pamc_torchrl.training.phase2 import evaluate_vision_system

CHECKPOINTS = Path(__file__).resolve().parents[2] / "checkpoints"
BUILDERS = {"make_phase2_policy": make_phase2_policy, "make_gt_gate_policy": make_gt_gate_policy}


def _tiny_vision(head: str) -> VisionController:
    return VisionController(VisionControllerConfig(image_size=(16, 16), channels=(4,), kernel_sizes=(3,), strides=(2,),
                                                   pools=(2,), feature_size=8, hidden_size=8, head=head))


@pytest.mark.parametrize("builder", sorted(BUILDERS))
def test_the_mv_ablation_file_is_refused_as_the_full_systems_vision_controller(builder):
    """Issue 41: load_vision_system + make_phase2_policy used to accept checkpoints/ablation_mv.pt."""
    vision, switcher, _ = load_vision_system(CHECKPOINTS / "ablation_mv.pt")
    pose, _ = load_pose_controller(CHECKPOINTS / "pose_controller.pt")
    assert vision.config.head == "mv"
    with pytest.raises(ValueError, match=rf"{builder}: vision.config.head='mv' is not allowed: the full system's "
                                         r"vision controller has head='own'.*policy='mv'"):
        BUILDERS[builder](vision, switcher, pose)
    make_sv_policy(vision, switcher)  # where the ablation belongs


@pytest.mark.parametrize("builder", sorted(BUILDERS))
@pytest.mark.parametrize("head", HEADS)
def test_the_full_system_builders_take_the_own_head_only(builder, head):
    vision = _tiny_vision(head)
    switcher, pose = LearnedSwitcher(feature_size=8, hidden_sizes=(8,)), PoseController(embed_size=8, hidden_size=8, head_size=8)
    if head == FULL_SYSTEM_HEAD:
        assert BUILDERS[builder](vision, switcher, pose) is not None
    else:
        with pytest.raises(ValueError, match=rf"vision.config.head='{head}' is not allowed.*head='own'"):
            BUILDERS[builder](vision, switcher, pose)


@pytest.mark.parametrize("policy", ["ours", "gt_gate"])
def test_evaluating_the_full_system_with_an_ablation_is_refused_before_the_env_is_made(policy):
    vision = _tiny_vision("sv_p")
    switcher, pose = LearnedSwitcher(feature_size=8, hidden_sizes=(8,)), PoseController(embed_size=8, hidden_size=8, head_size=8)
    with pytest.raises(ValueError, match=rf"policy='{policy}': vision.config.head='sv_p' is not allowed"):
        evaluate_vision_system(policy, vision, switcher, pose, "no_such_map", episodes=1, seed=0, max_steps=2,
                               num_cameras=2)

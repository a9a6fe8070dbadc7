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


def _tiny_switcher_and_pose() -> tuple[LearnedSwitcher, PoseController]:
    return LearnedSwitcher(feature_size=8, hidden_sizes=(8,)), PoseController(embed_size=8, hidden_size=8, head_size=8)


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
    switcher, pose = _tiny_switcher_and_pose()
    if head == FULL_SYSTEM_HEAD:
        assert BUILDERS[builder](vision, switcher, pose) is not None
    else:
        with pytest.raises(ValueError, match=rf"vision.config.head='{head}' is not allowed.*head='own'"):
            BUILDERS[builder](vision, switcher, pose)


@pytest.mark.parametrize("policy", ["ours", "gt_gate"])
def test_evaluating_the_full_system_with_an_ablation_is_refused_before_the_env_is_made(policy):
    vision = _tiny_vision("sv_p")
    switcher, pose = _tiny_switcher_and_pose()
    with pytest.raises(ValueError, match=rf"policy='{policy}': vision.config.head='sv_p' is not allowed"):
        evaluate_vision_system(policy, vision, switcher, pose, "no_such_map", episodes=1, seed=0, max_steps=2,
                               num_cameras=2)


def test_the_learned_system_repeats_after_env_set_seed():
    """The full system (no generator of its own) repeats its rollout after ``env.set_seed``, as phase 1 does."""
    pytest.importorskip("sapien")
    import torch
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from pamc_torchrl.envs import SapienTrackingEnv, keys
    from pamc_torchrl.evaluation import make_tracking_env

    torch.manual_seed(0)
    vision = _tiny_vision(FULL_SYSTEM_HEAD).eval()
    switcher, pose = (m.eval() for m in _tiny_switcher_and_pose())
    base = SapienTrackingEnv("random_room", num_cameras=2, resolution=(16, 16), seed=3, max_steps=4)
    policy = make_phase2_policy(vision, switcher, pose, pose_memory=True, world=base.config, still_view_share=0.02,
                                num_cameras=2)
    env = make_tracking_env(base, policy)
    rollouts = []
    for _ in range(2):
        env.set_seed(0)
        with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
            rollouts.append(env.rollout(6, policy, break_when_any_done=False))
    env.close()
    for key in (keys.ACTION, keys.SWITCH_LABEL, ("next", keys.POSE), ("next", keys.PIXELS)):
        assert torch.equal(rollouts[0][key], rollouts[1][key]), key

"""``deterministic_rollout``: the steps of ``EnvBase.rollout``, keeping less of each when asked."""

import importlib.util

import pytest
import torch

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import PoseController, RandomSwitcher
from pamc_torchrl.modules.policy import make_phase1_policy
from pamc_torchrl.evaluation.runners import evaluate_vision_system
from pamc_torchrl.evaluation.rollouts import IMAGE_KEYS, deterministic_rollout


def _pose_rollout(exclude=()):
    torch.manual_seed(0)
    base = PoseTrackingEnv("random_room", num_envs=3, num_cameras=3, max_steps=6, seed=5, early_termination=True)
    policy = make_phase1_policy(base, PoseController(embed_size=8, hidden_size=8, head_size=8),
                                switcher=RandomSwitcher(3, seed=6))
    return deterministic_rollout(base, policy, 9, exclude=exclude)  # 9 > max_steps: every world is reset once


def test_excluding_keys_leaves_every_other_entry_as_env_rollout_writes_it():
    full = _pose_rollout()
    lean = _pose_rollout(exclude=(keys.POSE, ("next", *keys.GT_ERROR)))
    assert lean.batch_size == full.batch_size == torch.Size([3, 9])
    assert keys.POSE not in lean.keys(True) and ("next", *keys.GT_ERROR) in full.keys(True)
    assert ("next", *keys.GT_ERROR) not in lean.keys(True) and keys.GT_ERROR in lean.keys(True)
    assert set(full.exclude(keys.POSE, ("next", *keys.GT_ERROR)).keys(True, True)) == set(lean.keys(True, True))
    for key in lean.keys(True, True):
        assert torch.equal(lean[key], full[key]), key


@pytest.mark.skipif(importlib.util.find_spec("sapien") is None, reason="needs sapien")
def test_an_evaluation_keeps_no_images_unless_the_rollout_is_returned():
    from pamc_torchrl.modules import LearnedSwitcher, VisionController, VisionControllerConfig

    torch.manual_seed(0)
    vision = VisionController(VisionControllerConfig(image_size=(32, 32), channels=(4, 4), kernel_sizes=(3, 3),
                                                     strides=(2, 1), pools=(2, 2), feature_size=16,
                                                     hidden_size=16)).eval()
    switcher = LearnedSwitcher(feature_size=16, hidden_sizes=(16,)).eval()
    pose = PoseController(embed_size=8, hidden_size=8, head_size=8).eval()
    kwargs = dict(episodes=2, seed=0, max_steps=4, num_cameras=2, env_kwargs={"resolution": (32, 32)})
    figures, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", return_rollout=True,
                                              **kwargs)
    assert rollout[keys.PIXELS].shape == (2, 4, 2, 32, 32, 3) and ("next", *keys.PIXELS) in rollout.keys(True)
    assert evaluate_vision_system("ours", vision, switcher, pose, "garden", **kwargs) == figures
    from pamc_torchrl.training.phase2 import make_phase2_policy
    from pamc_torchrl.evaluation.rollouts import make_base_env

    base = make_base_env("sapien", "garden", num_envs=2, num_cameras=2, max_steps=4, seed=0, resolution=(32, 32))
    lean = deterministic_rollout(base, make_phase2_policy(vision, switcher, pose), 4, exclude=IMAGE_KEYS)
    assert not any(key in lean.keys(True) for key in IMAGE_KEYS)
    assert torch.equal(lean[keys.ACTION], rollout[keys.ACTION])

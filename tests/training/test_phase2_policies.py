"""The phase-2 systems evaluated on a tiny SAPIEN env: the gates do what their names say."""

import importlib.util

import pytest
import torch

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import LearnedSwitcher, PoseController, VisionController, VisionControllerConfig
from pamc_torchrl.modules.baselines import KEEP_STILL
from pamc_torchrl.modules.memory import MEMORY_FIELDS
from pamc_torchrl.modules.policy import POSE_SIDE, VISION_SIDE
from pamc_torchrl.training.phase2 import ABLATION_POLICIES, POLICIES, evaluate_vision_system

pytestmark = pytest.mark.skipif(importlib.util.find_spec("sapien") is None, reason="needs sapien")


def _models(head: str = "own"):
    torch.manual_seed(0)
    vision = VisionController(VisionControllerConfig(image_size=(32, 32), channels=(4, 4), kernel_sizes=(3, 3),
                                                     strides=(2, 1), pools=(2, 2), feature_size=16, hidden_size=16,
                                                     head=head))
    switcher = LearnedSwitcher(feature_size=16, hidden_sizes=(16,))
    pose = PoseController(embed_size=8, hidden_size=8, head_size=8)
    return vision.eval(), switcher.eval(), pose.eval()


@pytest.mark.parametrize("policy", POLICIES)
def test_each_system_runs_and_gates_as_named(policy):
    vision, switcher, pose = _models(policy if policy in ABLATION_POLICIES else "own")
    metrics, rollout = evaluate_vision_system(policy, vision, switcher, pose, "garden", episodes=2, seed=0,
                                              max_steps=4, num_cameras=3, env_kwargs={"resolution": (32, 32)},
                                              return_rollout=True)
    assert 0.0 <= metrics["success_rate"] <= 1.0 and 0.0 <= metrics["switcher_accuracy"] <= 1.0
    controller = rollout[keys.CONTROLLER]
    if policy == "gt_gate":
        visible = rollout[keys.GT_VISIBLE].squeeze(-1)
        assert torch.equal(controller == VISION_SIDE, visible)
        assert torch.equal(controller == POSE_SIDE, ~visible)
    elif policy in ("sv", *ABLATION_POLICIES):
        assert torch.all(controller == VISION_SIDE)
    else:  # ours: the learned switcher's own label
        assert torch.equal(controller == VISION_SIDE, rollout[keys.SWITCH_LABEL].squeeze(-1) > 0.5)


def test_an_ablation_needs_its_head():
    vision, switcher, pose = _models("own")
    with pytest.raises(ValueError, match="policy='mv' needs a vision controller with head='mv'"):
        evaluate_vision_system("mv", vision, switcher, pose, "garden", episodes=1, seed=0, max_steps=2,
                               num_cameras=2, env_kwargs={"resolution": (32, 32)})


@pytest.mark.parametrize("policy", ["ours", "gt_gate"])
def test_pose_memory_wraps_the_pose_side_of_the_gated_systems(policy):
    vision, switcher, pose = _models()
    _, rollout = evaluate_vision_system(policy, vision, switcher, pose, "garden", episodes=1, seed=0, max_steps=3,
                                        num_cameras=2, env_kwargs={"resolution": (32, 32)}, return_rollout=True,
                                        pose_memory=True)
    assert rollout[keys.TARGET_MEMORY].shape == (1, 3, len(MEMORY_FIELDS))
    _, plain = evaluate_vision_system(policy, vision, switcher, pose, "garden", episodes=1, seed=0, max_steps=3,
                                      num_cameras=2, env_kwargs={"resolution": (32, 32)}, return_rollout=True)
    assert keys.TARGET_MEMORY not in plain.keys()


def test_with_memory_after_horizon_vision_the_vision_controller_drives_a_world_lost_past_the_horizon():
    vision, switcher, pose = _models()
    switcher.threshold = 0.9999  # nobody is ever called seeing: the memory holds the start prior, then hands over
    _, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", episodes=1, seed=0, max_steps=30,
                                        num_cameras=2, env_kwargs={"resolution": (32, 32)}, return_rollout=True,
                                        pose_memory=True, memory_after_horizon="vision")
    unseen = rollout[keys.TARGET_MEMORY][0, :, 6]
    lost = unseen > 25  # LastSeenMemory's default horizon_steps
    assert lost.any() and not lost.all()
    action = rollout[keys.ACTION][0]
    assert torch.equal(action[lost], rollout[keys.VISION_ACTION][0][lost].reshape(action[lost].shape))
    assert torch.all(rollout[keys.CONTROLLER] == POSE_SIDE)  # the labels (and the pose controller's inputs) stay
    with pytest.raises(ValueError, match="memory_after_horizon='sweep'"):
        evaluate_vision_system("ours", vision, switcher, pose, "garden", episodes=1, seed=0, max_steps=2,
                               num_cameras=2, env_kwargs={"resolution": (32, 32)}, pose_memory=True,
                               memory_after_horizon="sweep")


def test_with_memory_after_horizon_search_a_world_lost_past_the_horizon_scans_around_the_last_estimate():
    from pamc_torchrl.modules.memory import search_actions
    from pamc_torchrl.world.simulation import WorldConfig

    vision, switcher, pose = _models()
    switcher.threshold = 0.9999  # nobody is ever called seeing: the memory holds the start prior, then searches
    _, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", episodes=1, seed=0, max_steps=40,
                                        num_cameras=2, env_kwargs={"resolution": (32, 32)}, return_rollout=True,
                                        pose_memory=True, memory_after_horizon="search",
                                        memory_search={"amplitude_deg": 30.0, "period_steps": 8})
    memory = rollout[keys.TARGET_MEMORY][0]
    lost = memory[:, 6] > 25  # LastSeenMemory's default horizon_steps
    assert lost.sum() >= 5
    world = WorldConfig()
    scan = search_actions(rollout[keys.POSE][0][lost], memory[lost][:, 0:3], memory[lost][:, 6:7] - 25, world.rig,
                          world.reward, amplitude_deg=30.0, period_steps=8)
    action = rollout[keys.ACTION][0][lost]
    assert torch.equal(action, scan.reshape(action.shape))
    assert (rollout[keys.POSE][0][-1, :, 5] < world.rig.zoom_range[0] + 0.125).all()  # zoomed out first


def test_the_consensus_gate_only_takes_labels_away_and_is_scored():
    vision, switcher, pose = _models()
    with torch.no_grad():  # a switcher that calls every camera seeing: the gate has labels to take away
        [m for m in switcher.modules() if isinstance(m, torch.nn.Linear)][-1].bias.fill_(20.0)
    kwargs = dict(episodes=2, seed=0, max_steps=4, num_cameras=4, env_kwargs={"resolution": (32, 32)},
                  return_rollout=True)
    plain, plain_rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", **kwargs)
    # a tiny threshold: every camera that does not agree with the others' estimate to 1e-3 deg goes blind
    gated, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", consensus_deg=1e-3, **kwargs)
    label = rollout[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    said = rollout[keys.SWITCH_PROB].squeeze(-1) > switcher.threshold
    assert torch.equal(rollout[keys.CONTROLLER] == VISION_SIDE, label)  # the gate's labels drove the cameras
    assert not (label & ~said).any()  # it never turns a "hidden" into "seeing"
    assert plain["gate_specificity"] == plain["switcher_specificity"]  # without the gate: the switcher's own
    assert (said.sum(-1) >= 3).any()  # some step has a camera with two others to outvote it ...
    assert (said & ~label).any()  # ... and at 1e-3 deg it is outvoted
    assert gated["gate_recall"] <= gated["switcher_recall"] and gated["gate_specificity"] >= gated["switcher_specificity"]
    with pytest.raises(ValueError, match="policy='ours' only"):
        evaluate_vision_system("gt_gate", vision, switcher, pose, "garden", consensus_deg=10.0, **kwargs)


def test_the_still_view_gate_drives_the_cameras_and_keeps_its_images_out_of_the_rollout():
    vision, switcher, pose = _models()
    with torch.no_grad():  # every camera called seeing, and the vision side keeps it still: views stay the same
        [m for m in switcher.modules() if isinstance(m, torch.nn.Linear)][-1].bias.fill_(20.0)
        head = next(m.policy_head for m in vision.modules() if hasattr(m, "policy_head"))
        head.weight.zero_()
        head.bias.copy_(20.0 * (torch.arange(head.bias.numel()) == KEEP_STILL))
    kwargs = dict(episodes=2, seed=0, max_steps=6, num_cameras=4, env_kwargs={"resolution": (32, 32)},
                  return_rollout=True)
    gated, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", still_view_share=0.0, **kwargs)
    label = rollout[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    said = rollout[keys.SWITCH_PROB].squeeze(-1) > switcher.threshold
    assert torch.equal(rollout[keys.CONTROLLER] == VISION_SIDE, label)  # the gate's labels drove the cameras
    assert said.all() and not label.all() and label[:, 0].all()  # some taken away, never on the first frame
    assert keys.VIEW_HISTORY not in rollout.keys(True) and rollout[keys.VIEW_HISTORY_STEPS].shape == (2, 6, 4, 1)
    assert gated["gate_specificity"] >= gated["switcher_specificity"]
    with pytest.raises(ValueError, match="policy='ours' only"):
        evaluate_vision_system("sv", vision, switcher, pose, "garden", still_view_share=0.0, **kwargs)


def test_the_onset_gate_drives_the_cameras_after_the_still_view_gate():
    vision, switcher, pose = _models()
    with torch.no_grad():  # every camera called seeing: the first step of each is held back, the rest pass
        [m for m in switcher.modules() if isinstance(m, torch.nn.Linear)][-1].bias.fill_(20.0)
    kwargs = dict(episodes=2, seed=0, max_steps=5, num_cameras=4, env_kwargs={"resolution": (32, 32)},
                  return_rollout=True)
    gated, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", onset_steps=2, **kwargs)
    label = rollout[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    assert torch.equal(rollout[keys.CONTROLLER] == VISION_SIDE, label)  # the gate's labels drove the cameras
    assert not label[:, 0].any() and label[:, 1].all()
    assert rollout[keys.SEEING_RUN].shape == (2, 5, 4, 1)
    both, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", onset_steps=2,
                                           still_view_share=0.0, **kwargs)
    still = rollout[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    assert not still[:, 0].any() and not (still & ~label).any()  # the still-view gate can only take more away
    with pytest.raises(ValueError, match="policy='ours' only"):
        evaluate_vision_system("gt_gate", vision, switcher, pose, "garden", onset_steps=2, **kwargs)


def test_the_reacquire_gate_sees_again_a_world_the_memory_has_lost():
    """A switcher at 0.3 on every camera: blind at its own 0.5, seeing at the gate's 0.2 once the memory has counted
    3 steps without a seeing camera; then the world is seen and the gate steps back."""
    vision, switcher, pose = _models()
    with torch.no_grad():
        last = [m for m in switcher.modules() if isinstance(m, torch.nn.Linear)][-1]
        last.weight.zero_()
        last.bias.fill_(float(torch.logit(torch.tensor(0.3))))
    kwargs = dict(episodes=2, seed=0, max_steps=12, num_cameras=4, env_kwargs={"resolution": (32, 32)},
                  return_rollout=True, pose_memory=True)
    _, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", reacquire_threshold=0.2,
                                        reacquire_after_steps=3, **kwargs)
    label = rollout[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    assert torch.equal(rollout[keys.CONTROLLER] == VISION_SIDE, label)  # the gate's labels drove the cameras
    # unseen 1, 2, 3 (at the start the memory holds the aim point, which counts as known), then seen: a 4-step cycle
    seen_steps = [t for t in range(12) if label[0, t].all()]
    assert seen_steps == [3, 7, 11] and torch.equal(label[0], label[1]) and not (label.any(-1) & ~label.all(-1)).any()
    with pytest.raises(ValueError, match="needs pose_memory=True"):
        evaluate_vision_system("ours", vision, switcher, pose, "garden", reacquire_threshold=0.2,
                               **{**kwargs, "pose_memory": False})


def test_the_hysteresis_gate_drives_the_cameras_before_the_still_view_gate():
    vision, switcher, pose = _models()
    with torch.no_grad():  # probabilities that fall through 0.5 over the first steps (as psi's LSTM state moves)
        last = [m for m in switcher.modules() if isinstance(m, torch.nn.Linear)][-1]
        last.weight.mul_(-200.0)
    kwargs = dict(episodes=2, seed=0, max_steps=8, num_cameras=4, env_kwargs={"resolution": (32, 32)},
                  return_rollout=True)
    _, rollout = evaluate_vision_system("ours", vision, switcher, pose, "garden", hysteresis_threshold=0.2, **kwargs)
    label = rollout[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    prob = rollout[keys.SWITCH_PROB].squeeze(-1)
    assert torch.equal(rollout[keys.CONTROLLER] == VISION_SIDE, label)  # the gate's labels drove the cameras
    assert rollout[keys.LAST_SEEING].shape == (2, 8, 4, 1)
    expected = torch.zeros_like(label)  # the hysteresis, worked out from the switcher's own probabilities
    for t in range(label.shape[1]):
        before = expected[:, t - 1] if t else torch.zeros_like(label[:, 0])
        expected[:, t] = torch.where(before, prob[:, t] > 0.2, prob[:, t] > switcher.threshold)
    assert torch.equal(label, expected)
    assert (label & (prob <= switcher.threshold)).any()  # it kept a camera the switcher alone would have let go
    with pytest.raises(ValueError, match="policy='ours' only"):
        evaluate_vision_system("sv", vision, switcher, pose, "garden", hysteresis_threshold=0.2, **kwargs)

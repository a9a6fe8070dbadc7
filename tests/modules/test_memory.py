"""LastSeenMemory: the pose side's fallback when no camera of a world sees."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import (
    HoldStill, LastSeenMemory, RandomSwitcher, TriangulationController, make_phase1_policy, triangulate_poses,
)
from pamc_torchrl.modules.baselines import aim_actions
from pamc_torchrl.modules.memory import MEMORY_FIELDS, MEMORY_KEY
from pamc_torchrl.world.geometry import direction_angles_deg


def _poses_at(point: torch.Tensor, positions: torch.Tensor, zoom: float = 1.0) -> torch.Tensor:
    """``(N, 6)`` poses of cameras at ``positions`` that point at ``point``."""
    pitch, yaw = direction_angles_deg(positions, point[None])
    return torch.cat([positions, pitch[:, None], yaw[:, None], torch.full((len(positions), 1), zoom)], dim=-1)


POSITIONS = torch.tensor([[8.0, 0.0, 3.0], [0.0, 8.0, 3.0], [-8.0, 0.0, 3.0], [0.0, -8.0, 3.0]])


def _step(memory: LastSeenMemory, pose: torch.Tensor, label: torch.Tensor, state=None, init: bool = False):
    td = TensorDict({keys.POSE: pose[None], keys.SWITCH_LABEL: label[None, :, None].float(),
                     keys.IS_INIT: torch.tensor([[init]])}, batch_size=[1])
    if state is not None:
        td.set(MEMORY_KEY, state)
    return memory(td)


def test_with_a_seeing_camera_the_wrapped_proposal_is_kept():
    memory = LastSeenMemory(HoldStill())
    pose = _poses_at(torch.tensor([1.0, 1.0, 0.875]), POSITIONS)
    out = _step(memory, pose, torch.tensor([1, 0, 0, 0]))
    assert torch.equal(out[keys.POSE_ACTION], HoldStill()(out.clone())[keys.POSE_ACTION])
    assert out[MEMORY_KEY].shape == (1, len(MEMORY_FIELDS))
    assert out[MEMORY_KEY][0, 7] == 1  # valid: something was seen


def test_nobody_seeing_aims_every_camera_at_the_last_estimate_moved_on():
    memory = LastSeenMemory(HoldStill(), smoothing=1.0, horizon_steps=5, min_unseen_steps=1)
    label_all = torch.ones(4)
    first, second = torch.tensor([0.0, 0.0, 0.875]), torch.tensor([0.3, 0.0, 0.875])
    out = _step(memory, _poses_at(first, POSITIONS), label_all)
    out = _step(memory, _poses_at(second, POSITIONS), label_all, state=out[MEMORY_KEY])
    estimate = triangulate_poses(_poses_at(second, POSITIONS)[None], label_all[None])[0]
    torch.testing.assert_close(out[MEMORY_KEY][0, :3], estimate)
    torch.testing.assert_close(out[MEMORY_KEY][0, 3:5], torch.tensor([0.3, 0.0]), atol=0.02, rtol=0)
    # now nobody sees; the cameras still point at `second` but the person walked on
    pose = _poses_at(second, POSITIONS)
    blind = _step(memory, pose, torch.zeros(4), state=out[MEMORY_KEY])
    expected_point = blind[MEMORY_KEY][0, :3] + blind[MEMORY_KEY][0, 3:6] * 1  # one unseen step
    assert blind[MEMORY_KEY][0, 6] == 1
    assert torch.equal(blind[keys.POSE_ACTION], aim_actions(pose[None], expected_point[None], memory.rig, memory.reward))
    assert not torch.equal(blind[keys.POSE_ACTION], HoldStill()(blind.clone())[keys.POSE_ACTION])


def test_the_memory_waits_min_unseen_steps_and_stops_after_the_horizon_and_at_an_episode_start():
    memory = LastSeenMemory(HoldStill(), horizon_steps=3, min_unseen_steps=2)
    pose = _poses_at(torch.tensor([2.0, -1.0, 0.875]), POSITIONS)
    state = _step(memory, pose, torch.ones(4))[MEMORY_KEY]
    acted = []
    for _ in range(5):
        out = _step(memory, pose + torch.tensor([0, 0, 0, 5.0, 5.0, 0]), torch.zeros(4), state=state)
        state = out[MEMORY_KEY]
        acted.append(not torch.equal(out[keys.POSE_ACTION], torch.zeros_like(out[keys.POSE_ACTION])))
    assert acted == [False, True, True, False, False]  # from the 2nd unseen step to the 3rd
    restarted = _step(memory, pose, torch.zeros(4), state=state, init=True)
    # the last estimate is forgotten: a fresh start prior, one unseen step old, and the wrapped proposal kept
    assert restarted[MEMORY_KEY][0, 6] == 1 and restarted[MEMORY_KEY][0, 8] == 1
    assert torch.equal(restarted[keys.POSE_ACTION], torch.zeros(1, 4).long())


def test_after_the_horizon_the_after_horizon_key_drives_and_never_before_a_sighting():
    memory = LastSeenMemory(HoldStill(), horizon_steps=3, min_unseen_steps=2, start_at_aim=False,
                            after_horizon_key=keys.VISION_ACTION)
    assert keys.VISION_ACTION in memory.in_keys
    pose = _poses_at(torch.tensor([2.0, -1.0, 0.875]), POSITIONS)
    turned = pose + torch.tensor([0, 0, 0, 5.0, 5.0, 0])
    vision = torch.full((1, 4), 3, dtype=torch.long)

    def step(label, state=None, init=False, p=turned):
        td = TensorDict({keys.POSE: p[None], keys.SWITCH_LABEL: label[None, :, None].float(),
                         keys.IS_INIT: torch.tensor([[init]]), keys.VISION_ACTION: vision}, batch_size=[1])
        if state is not None:
            td.set(MEMORY_KEY, state)
        return memory(td)

    never_seen = step(torch.zeros(4), init=True)
    for _ in range(5):  # nothing was ever seen (and no start prior): the wrapped pose side's proposal throughout
        never_seen = step(torch.zeros(4), state=never_seen[MEMORY_KEY])
        assert torch.equal(never_seen[keys.POSE_ACTION], torch.zeros(1, 4).long())
    state = step(torch.ones(4), p=pose)[MEMORY_KEY]
    drivers = []
    for _ in range(5):
        out = step(torch.zeros(4), state=state)
        state = out[MEMORY_KEY]
        action = out[keys.POSE_ACTION]
        drivers.append("vision" if torch.equal(action, vision) else "pose" if not action.any() else "memory")
    assert drivers == ["pose", "memory", "memory", "vision", "vision"]  # min_unseen_steps, horizon, then vision
    seeing_again = step(torch.tensor([0, 1, 0, 0]), state=state)
    assert torch.equal(seeing_again[keys.POSE_ACTION], torch.zeros(1, 4).long())


@pytest.mark.parametrize("start_at_aim", [False, True])
def test_start_at_aim_holds_where_the_cameras_pointed_at_the_episode_start_until_one_sees(start_at_aim):
    memory = LastSeenMemory(HoldStill(), horizon_steps=10, min_unseen_steps=2, start_at_aim=start_at_aim)
    start = torch.tensor([2.0, -1.0, 0.875])
    pose = _poses_at(start, POSITIONS)
    out = _step(memory, pose, torch.zeros(4), init=True)  # the person starts hidden from every camera
    state = out[MEMORY_KEY]
    turned = pose + torch.tensor([0, 0, 0, 0.0, 30.0, 0])  # the pose side has turned them away since
    out = _step(memory, turned, torch.zeros(4), state=state)
    if not start_at_aim:
        assert state[0, 7] == 0 and torch.equal(out[keys.POSE_ACTION], torch.zeros(1, 4).long())
        return
    torch.testing.assert_close(state[0, :3], triangulate_poses(pose[None], torch.ones(1, 4))[0])
    assert state[0, 3:6].abs().max() == 0 and state[0, 8] == 1  # no velocity; a start prior
    # from the 2nd unseen step on, every camera turns back toward the start point
    assert torch.equal(out[keys.POSE_ACTION], aim_actions(turned[None], state[:, :3], memory.rig, memory.reward))
    # the first sighting replaces the prior and gives no velocity (the prior was no sighting)
    seen_at = torch.tensor([4.0, 1.0, 0.875])
    seen = _step(memory, _poses_at(seen_at, POSITIONS), torch.tensor([1, 1, 0, 0]), state=out[MEMORY_KEY])
    assert seen[MEMORY_KEY][0, 8] == 0 and seen[MEMORY_KEY][0, 3:6].abs().max() == 0
    torch.testing.assert_close(seen[MEMORY_KEY][0, :2], seen_at[:2], atol=0.05, rtol=0)


def test_in_an_env_rollout_the_primer_carries_the_state_and_episode_mode_is_unchanged():
    """In phase 1's episode mode a camera always sees, so the wrapper never overrides."""
    base = PoseTrackingEnv("garden", num_envs=2, num_cameras=4, seed=3)
    plain = make_phase1_policy(base, TriangulationController.from_env(base), switcher=RandomSwitcher(4, seed=5))
    wrapped = make_phase1_policy(base, LastSeenMemory.from_env(base, TriangulationController.from_env(base)),
                                 switcher=RandomSwitcher(4, seed=5))
    rollouts = []
    for policy in (plain, wrapped):
        env = TransformedEnv(base, get_env_transforms_from_module(policy))
        env.set_seed(11)
        rollouts.append(env.rollout(30, policy, break_when_any_done=False))
    assert torch.equal(rollouts[0][keys.ACTION], rollouts[1][keys.ACTION])
    state = rollouts[1][MEMORY_KEY]
    assert state.shape == (2, 30, len(MEMORY_FIELDS)) and bool((state[:, 1:, 7] == 1).all())
    # the policy writes the updated state in place; the primer hands it on to the next step
    assert torch.equal(rollouts[1][("next", MEMORY_KEY)], state)
    assert bool((state[:, 2:, 3:5].abs().sum(-1) > 0).any()), "a velocity needs the previous step's state"


def test_occlusion_labels_in_an_env_rollout_make_the_memory_act():
    base = PoseTrackingEnv("street", num_envs=4, num_cameras=4, seed=0, early_termination=False)
    policy = make_phase1_policy(base, LastSeenMemory.from_env(base, HoldStill()), switcher=RandomSwitcher(4, mode="occlusion"))
    env = TransformedEnv(base, get_env_transforms_from_module(policy))
    env.set_seed(1)
    rollout = env.rollout(200, policy, break_when_any_done=False)
    nobody = ~(rollout[keys.SWITCH_LABEL][..., 0] > 0.5).any(-1)
    assert bool(nobody.any()), "street has stretches where no camera sees"
    assert bool((rollout[MEMORY_KEY][..., 6][nobody] >= 1).all())


@pytest.mark.parametrize(("kwargs", "field"), [({"smoothing": 0.0}, "smoothing"), ({"horizon_steps": -1}, "horizon_steps"),
                                               ({"horizon_steps": 2.5}, "horizon_steps"),
                                               ({"update_min_seeing": 0}, "update_min_seeing"),
                                               ({"min_unseen_steps": 0}, "min_unseen_steps"),
                                               ({"max_speed_m_per_step": -1.0}, "max_speed_m_per_step"),
                                               ({"track_prior_weight": -0.1}, "track_prior_weight"),
                                               ({"track_prior_weight": float("nan")}, "track_prior_weight")])
def test_bad_settings_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        LastSeenMemory(HoldStill(), **kwargs)


def test_a_pose_side_without_the_action_key_is_refused():
    with pytest.raises(ValueError, match="pose_action"):
        LastSeenMemory(HoldStill(out_keys=[("agents", "other")]))


def test_search_zooms_out_then_scans_around_the_point_neighbours_to_opposite_sides():
    from pamc_torchrl.modules.memory import search_actions
    from pamc_torchrl.world.geometry import wrap_deg
    from pamc_torchrl.world.reward import RewardConfig
    from pamc_torchrl.world.rig import ACTION_NAMES, RigConfig, apply_actions

    rig, reward = RigConfig(), RewardConfig()
    point = torch.tensor([2.0, -1.0, 0.875])
    pose = _poses_at(point, POSITIONS, zoom=2.0)
    # aimed at the point but zoomed in: every camera zooms out first
    names = [ACTION_NAMES[i] for i in search_actions(pose[None], point[None], torch.zeros(1, 1), rig, reward)[0]]
    assert names == ["zoom_out"] * 4
    state, yaw_offsets = pose.clone(), []
    for step in range(60):
        action = search_actions(state[None], point[None], torch.tensor([[float(step)]]), rig, reward,
                                amplitude_deg=45.0)[0]
        state[:, 3:] = apply_actions(state[:, 3:], action, rig)
        pitch, yaw = direction_angles_deg(state[:, :3], point[None])
        yaw_offsets.append(wrap_deg(state[:, 4] - yaw))
    offsets = torch.stack(yaw_offsets)  # (steps, cameras): the scan's yaw off the point
    assert torch.all(state[:, 5] == rig.zoom_range[0])
    late = offsets[20:]
    assert torch.all(late.max(0).values > 30) and torch.all(late.min(0).values < -30)  # to and fro, both sides
    assert torch.all(late.abs().max(0).values < 45 + rig.yaw_step_deg)
    assert (late[:, 0] * late[:, 1] < 0).float().mean() > 0.7  # neighbours mostly on opposite sides
    # amplitude 0: the point held, zoomed out
    held = search_actions(_poses_at(point, POSITIONS)[None], point[None], torch.full((1, 1), 7.0), rig, reward,
                          amplitude_deg=0.0)
    assert torch.equal(held, torch.zeros(1, 4).long())


def test_search_zoom_scale_holds_a_share_of_the_expected_zoom_instead_of_the_widest_view():
    from pamc_torchrl.modules.memory import search_actions
    from pamc_torchrl.world.reward import RewardConfig, expected_zoom
    from pamc_torchrl.world.rig import RigConfig, apply_actions

    rig, reward = RigConfig(), RewardConfig()
    point = torch.tensor([2.0, -1.0, 0.875])
    far = POSITIONS * torch.tensor([3.0, 3.0, 1.0])  # 24 m out: the reward asks for the top zoom
    wanted = expected_zoom((point - far).norm(dim=-1), reward, rig.zoom_range)
    for scale, start in ((0.0, 2.0), (0.5, 1.0), (0.5, 3.3), (1.0, 1.0)):
        state = _poses_at(point, far, zoom=start)
        for step in range(20):
            action = search_actions(state[None], point[None], torch.full((1, 1), float(step)), rig, reward,
                                    zoom_scale=scale)[0]
            state[:, 3:] = apply_actions(state[:, 3:], action, rig)
        goal = (scale * wanted).clamp(*rig.zoom_range)
        assert torch.all((state[:, 5] - goal).abs() <= rig.zoom_step / 2 + 1e-6), (scale, start, state[:, 5], goal)
        pitch, yaw = direction_angles_deg(state[:, :3], point[None])
        assert torch.all((state[:, 4] - yaw).abs() < rig.yaw_step_deg)  # still on the point
    with pytest.raises(ValueError, match="search_zoom_scale=1.5"):
        LastSeenMemory(HoldStill(), search=True, search_zoom_scale=1.5)
    memory = LastSeenMemory(HoldStill(), search=True, search_zoom_scale=0.5)
    assert "zoom scale 0.5" in memory.extra_repr()


def test_with_search_a_world_lost_past_the_horizon_scans_and_before_that_the_memory_aims():
    from pamc_torchrl.modules.memory import search_actions

    with pytest.raises(ValueError, match="choose one"):
        LastSeenMemory(HoldStill(), search=True, after_horizon_key=keys.VISION_ACTION)
    with pytest.raises(ValueError, match="search_amplitude_deg=200"):
        LastSeenMemory(HoldStill(), search=True, search_amplitude_deg=200)
    with pytest.raises(ValueError, match="search_period_steps=1"):
        LastSeenMemory(HoldStill(), search=True, search_period_steps=1)
    memory = LastSeenMemory(HoldStill(), horizon_steps=3, min_unseen_steps=2, start_at_aim=False, search=True)
    point = torch.tensor([2.0, -1.0, 0.875])
    pose = _poses_at(point, POSITIONS, zoom=2.0)
    state = _step(memory, pose, torch.ones(4), init=True)[MEMORY_KEY]
    turned = pose + torch.tensor([0, 0, 0, 5.0, 5.0, 0])
    for unseen in range(1, 6):
        out = _step(memory, turned, torch.zeros(4), state=state)
        state = out[MEMORY_KEY]
        action = out[keys.POSE_ACTION]
        assert state[0, 6] == unseen
        if unseen < 2:  # min_unseen_steps: the wrapped pose side
            assert not action.any()
        elif unseen <= 3:  # up to the horizon: the memory aims at the last estimate
            assert torch.equal(action, aim_actions(turned[None], state[:, 0:3], memory.rig, memory.reward))
        else:  # past it: the scan, its wave from the horizon on
            scan = search_actions(turned[None], state[:, 0:3], state[:, 6:7] - 3, memory.rig, memory.reward)
            assert torch.equal(action, scan) and action.any()
    assert "search=True" in memory.extra_repr()


FAR = torch.tensor([[0.0, 0.0, 3.0], [60.0, 0.0, 3.0], [0.0, 12.0, 3.0], [60.0, 12.0, 3.0]])


def test_a_track_prior_keeps_the_depth_of_a_lone_far_ray_where_the_plane_alone_jumps():
    person = torch.tensor([30.0, 3.0, 0.875])
    pose = _poses_at(person, FAR)
    seen_by_one = torch.tensor([True, False, False, False])
    tilted = pose.clone()
    tilted[0, 3] += 1.0  # camera 0 a degree higher: its ray meets the aim-height plane far behind the person
    depth_error = {}
    for weight in (0.0, 0.3):
        memory = LastSeenMemory(HoldStill(), track_prior_weight=weight)
        state, _ = memory.update(memory.start_state(pose[None]), pose[None], torch.ones(1, 4, dtype=torch.bool))
        torch.testing.assert_close(state[0, :2], person[:2], atol=0.05, rtol=0)  # four crossing rays: on the person
        state, _ = memory.update(state, tilted[None], seen_by_one[None])
        depth_error[weight] = float((state[0, :2] - person[:2]).norm())
    assert depth_error[0.0] > 8.0
    assert depth_error[0.3] < 2.0


def test_with_a_track_prior_an_estimate_behind_a_seeing_camera_is_no_sighting():
    person = torch.tensor([30.0, 3.0, 0.875])
    pose = _poses_at(person, FAR)
    memory = LastSeenMemory(HoldStill(), track_prior_weight=0.3)
    state, _ = memory.update(memory.start_state(pose[None]), pose[None], torch.ones(1, 4, dtype=torch.bool))
    up = pose.clone()
    up[0, 3] = 3.0  # camera 0 pitched above the horizon, called seeing: the plane lies behind it
    one = torch.tensor([[True, False, False, False]])
    behind, _ = LastSeenMemory(HoldStill()).update(state, up[None], one)
    assert behind[0, 0] < 0.0  # without the prior the estimate lands behind camera 0 (at x = 0)
    held, _ = memory.update(state, up[None], one)
    assert held[0, 0] > 10.0 and held[0, 6] == 0  # a fresh prior holds the depth: a sighting in front
    stale = state.clone()
    stale[0, 6] = 200.0  # 200 steps unseen: the prior weighs 0.3 / 201 and the plane wins again
    kept, _ = memory.update(stale, up[None], one)
    torch.testing.assert_close(kept[0, :6], stale[0, :6])  # an estimate behind the camera: position, velocity kept
    assert kept[0, 6] == 201  # and the step counts as unseen


def test_a_lone_far_camera_zoomed_too_little_keeps_the_depth_when_the_zoom_is_a_least_range():
    person = torch.tensor([30.0, 3.0, 0.875])
    pose = _poses_at(person, FAR)
    seen_by_one = torch.tensor([[True, False, False, False]])
    lagging = pose.clone()
    lagging[0, 5] = 2.5  # camera 0, 30 m away, zoomed for 15 m (the reward's rule: 6 m per unit of zoom)
    off = {}
    for minimum in (False, True):
        memory = LastSeenMemory(HoldStill(), track_prior_weight=0.3, zoom_is_minimum_range=minimum)
        state, _ = memory.update(memory.start_state(pose[None]), pose[None], torch.ones(1, 4, dtype=torch.bool))
        state, _ = memory.update(state, lagging[None], seen_by_one)
        assert state[0, 6] == 0  # a sighting either way
        off[minimum] = float((state[0, :2] - person[:2]).norm())
    assert off[False] > 4.0  # the zoom read as the distance pulls the estimate toward camera 0
    assert off[True] < 1.0
    assert "zoom_is_minimum_range=True" in LastSeenMemory(HoldStill(), zoom_is_minimum_range=True).extra_repr()


def test_track_prior_weight_zero_runs_the_memory_without_a_prior():
    person = torch.tensor([30.0, 3.0, 0.875])
    pose = _poses_at(person, FAR)
    pose[0, 3] += 1.0
    default, zero = LastSeenMemory(HoldStill()), LastSeenMemory(HoldStill(), track_prior_weight=0.0)
    label = torch.tensor([[True, False, False, False]])
    start = default.start_state(pose[None])
    assert torch.equal(default.update(start, pose[None], label)[0], zero.update(start, pose[None], label)[0])

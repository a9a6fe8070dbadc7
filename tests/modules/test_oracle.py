import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.world import ACTION_NAMES


@pytest.mark.parametrize(
    "error, zoom, expected_zoom, action",
    [
        ((0.0, 20.0), 1.0, 1.0, "turn_left"),
        ((0.0, -20.0), 1.0, 1.0, "turn_right"),
        ((12.0, 0.0), 1.0, 1.0, "turn_up"),
        ((-12.0, 0.0), 1.0, 1.0, "turn_down"),
        ((-15.0, -20.0), 1.0, 1.0, "turn_down_right"),
        ((9.0, 14.0), 1.0, 1.0, "turn_up_left"),
        ((0.5, -0.5), 1.0, 1.0, "keep_still"),
        ((0.5, -0.5), 1.0, 2.0, "zoom_in"),
        ((0.5, -0.5), 3.0, 1.5, "zoom_out"),
    ],
)
def test_greedy_action(error, zoom, expected_zoom, action):
    td = TensorDict(
        {keys.POSE: torch.tensor([[0.0, 0.0, 3.0, 0.0, 0.0, zoom]]),
         keys.GT_ERROR: torch.tensor([error]),
         keys.GT_EXPECTED_ZOOM: torch.tensor([[expected_zoom]])},
        batch_size=[1],
    )
    VirtualTracker()(td)
    assert ACTION_NAMES[td[keys.ACTION].item()] == action


def test_keys_are_configurable():
    td = TensorDict({"p": torch.zeros(2, 6).index_fill_(1, torch.tensor([5]), 1.0), "e": torch.tensor([[0.0, 30.0]] * 2),
                     "z": torch.ones(2, 1)}, batch_size=[2])
    VirtualTracker(in_keys=["p", "e", "z"], out_keys=["a"])(td)
    assert td["a"].tolist() == [ACTION_NAMES.index("turn_left")] * 2
    with pytest.raises(ValueError, match="3 in_keys"):
        VirtualTracker(in_keys=["p"])


def _brute_force_greedy(pose, error, expected_zoom, rig, reward):
    """Scores all 11 actions through the rig's own ``apply_actions`` (the reference)."""
    from pamc_torchrl.world import NUM_ACTIONS
    from pamc_torchrl.world.rig import apply_actions

    orientation = pose[..., 3:6]
    costs = []
    for a in range(NUM_ACTIONS):
        new = apply_actions(orientation, torch.full(orientation.shape[:-1], a), rig)
        d_pitch = error[..., 0] - (new[..., 0] - orientation[..., 0])
        d_yaw = error[..., 1] - (new[..., 1] - orientation[..., 1])
        d_zoom = new[..., 2] - expected_zoom
        costs.append((d_pitch.abs() / reward.pitch_error_max_deg + d_yaw.abs() / reward.yaw_error_max_deg)
                     + d_zoom.abs() / reward.zoom_error_max)
    return torch.stack(costs, -1).argmin(-1)  # argmin returns the first (lowest) id on ties


def test_factored_greedy_matches_scoring_all_actions():
    """The per-axis shortcut picks the same action as scoring every action, ties included."""
    from pamc_torchrl.modules import greedy_actions
    from pamc_torchrl.world import RewardConfig, RigConfig

    rig, reward = RigConfig(), RewardConfig()
    gen = torch.Generator().manual_seed(0)
    n = 20000
    pose = torch.zeros(n, 6)
    # Pitches at and near the limit, zooms at both ends of the range: the clamped (tied) cases.
    pose[:, 3] = torch.tensor([-80.0, -75.0, 0.0, 75.0, 80.0])[torch.randint(0, 5, (n,), generator=gen)]
    pose[:, 5] = torch.tensor([1.0, 1.1, 2.0, 3.2, 3.3])[torch.randint(0, 5, (n,), generator=gen)]
    error = (torch.rand(n, 2, generator=gen) * 2 - 1) * torch.tensor([40.0, 90.0])
    error[: n // 4] = 0.0  # keep_still ties
    expected = 1.0 + 2.3 * torch.rand(n, generator=gen)
    expected[n // 8: n // 4] = pose[n // 8: n // 4, 5]
    # Yaw errors of exactly half a step make turn_left and keep_still tie.
    error[n // 4: n // 3, 1] = 0.5 * rig.yaw_step_deg / pose[n // 4: n // 3, 5]
    fast = greedy_actions(pose, error, expected[:, None], rig, reward)
    slow = _brute_force_greedy(pose, error, expected, rig, reward)
    assert torch.equal(fast, slow), f"{(fast != slow).sum()} of {n} differ"

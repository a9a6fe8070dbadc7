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

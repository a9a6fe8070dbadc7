"""Bad or unusual inputs to the envs: a one-line error naming the field, the value and what is
allowed, raised before any torch work, or correct behaviour where the input is legitimate."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import step_mdp

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.world import NUM_ACTIONS


def garden(**kwargs) -> PoseTrackingEnv:
    return PoseTrackingEnv("garden", **{"num_envs": 2, "num_cameras": 4, "seed": 0, **kwargs})


# ------------------------------------------------------------------ constructor


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        # (other tests register maps too: the list holds at least the built-in ones)
        ({"scenario": None}, TypeError, r"scenario=None is not allowed: expected a registered scenario name "
                                        r"\(.*garden, .*random_room, .*urban_city.*\) or a Scenario"),
        ({"scenario": 3}, TypeError, r"scenario=3 is not allowed"),
        ({"scenario": "nowhere"}, ValueError, r"scenario='nowhere' is not a known scenario; valid scenarios: .*garden"),
        ({"seed": "abc"}, TypeError, r"seed='abc' is not allowed: expected an integer in \[0, 18446744073709551615\], "
                                     r"got str"),
        ({"seed": -1}, ValueError, r"seed=-1 is not allowed: expected an integer in \[0, 18446744073709551615\]"),
        ({"seed": 2**70}, ValueError, r"seed=1180591620717411303424 is not allowed"),
        ({"seed": 1.5}, TypeError, r"seed=1.5 is not allowed: .*got float"),
        ({"seed": True}, TypeError, r"seed=True is not allowed: .*got bool"),
        ({"num_envs": 0}, ValueError, r"num_envs=0 is not allowed: expected an integer >= 1"),
        ({"num_envs": True}, TypeError, r"num_envs=True is not allowed: expected an integer >= 1, got bool"),
        ({"num_envs": 2.0}, TypeError, r"num_envs=2.0 is not allowed: .*got float"),
        ({"num_envs": "4"}, TypeError, r"num_envs='4' is not allowed"),
        ({"num_cameras": 1}, ValueError, r"num_cameras=1 is not allowed: expected an integer >= 2 "
                                         r"\(the camera network needs two or more\)"),
        ({"max_steps": 0}, ValueError, r"max_steps=0 is not allowed: expected an integer >= 1"),
        ({"early_termination": "no"}, TypeError, r"early_termination='no' is not allowed: expected True, False or None"),
        ({"early_termination": 0}, TypeError, r"early_termination=0 is not allowed"),
        ({"device": "tpu"}, ValueError, r"device='tpu' is not a torch device: expected 'cpu', 'cuda', 'cuda:<index>'"),
        ({"device": 3.5}, ValueError, r"device=3.5 is not a torch device"),
        ({"config": {"min_visible_fraction": 0.1}}, TypeError, r"config=.* is not allowed: expected a WorldConfig"),
    ],
)
def test_constructor_rejects(kwargs, error, message):
    kwargs = {"scenario": "garden", "num_envs": 2, **kwargs}
    with pytest.raises(error, match=message):
        PoseTrackingEnv(**kwargs)


def test_cuda_device_without_cuda_is_named():
    if torch.cuda.is_available():
        pytest.skip("this machine has CUDA")
    with pytest.raises(ValueError, match=r"device='cuda': this machine has no CUDA device"):
        garden(device="cuda")


def test_numpy_integers_and_bools_are_accepted():
    env = PoseTrackingEnv("garden", num_envs=np.int64(3), num_cameras=np.int32(3), max_steps=np.int16(5),
                          seed=np.uint64(7), early_termination=np.bool_(True))
    assert env.batch_size == (3,) and env.num_cameras == 3 and env.max_steps == 5
    assert env.early_termination is True and type(env.num_envs) is int
    assert env.rollout(10).shape == (3, 5)


def test_set_seed_validates_and_repeats():
    env = garden()
    with pytest.raises(TypeError, match=r"seed='x' is not allowed"):
        env.set_seed("x")
    env.set_seed(np.int64(5))
    a = env.reset()[keys.GT_TARGET_POSITION]
    env.set_seed(5)
    assert torch.equal(env.reset()[keys.GT_TARGET_POSITION], a)


# ------------------------------------------------------------------ step


def test_step_before_reset():
    env = garden()
    with pytest.raises(RuntimeError, match=r"PoseTrackingEnv.step was called before reset\(\): call env.reset\(\) "
                                           r"first"):
        env.step(env.full_action_spec.zero())


def test_missing_action_names_the_key_and_the_expected_shape():
    env = garden()
    with pytest.raises(KeyError, match=r"no \('agents', 'action'\) in the input TensorDict; expected a TensorDict of "
                                       r"batch_size \(2,\) holding \('agents', 'action'\) of shape \(2, 4\)"):
        env.step(env.reset())


def test_action_at_the_root_is_pointed_out():
    env = garden()
    td = env.reset().set("action", torch.zeros(2, 4, dtype=torch.long))
    with pytest.raises(KeyError, match=r"no \('agents', 'action'\) in the input TensorDict \(found 'action' instead\)"):
        env.step(td)


@pytest.mark.parametrize("shape", [(2, 3), (2, 4, 1), (2, 8)])
def test_wrong_action_shape(shape):
    env = garden()
    env.reset()
    td = TensorDict({"agents": TensorDict({"action": torch.zeros(shape, dtype=torch.long)}, batch_size=[2])},
                    batch_size=[2])
    with pytest.raises(ValueError, match=rf"\('agents', 'action'\) has shape \({shape[0]}, {shape[1]}.*; expected a "
                                         r"TensorDict of batch_size \(2,\) holding \('agents', 'action'\) of shape "
                                         r"\(2, 4\) \(num_envs=2, num_cameras=4\)"):
        env.step(td)


def test_flat_action_in_an_unbatched_tensordict():
    env = garden()
    env.reset()
    td = TensorDict({"agents": {"action": torch.zeros(8, dtype=torch.long)}}, batch_size=[])
    with pytest.raises(ValueError, match=r"has shape \(8,\); expected .* of shape \(2, 4\)"):
        env.step(td)


def test_wrong_batch_size_with_a_well_shaped_action():
    env = garden()
    env.reset()
    td = TensorDict({"agents": TensorDict({"action": torch.zeros(2, 4, dtype=torch.long)}, batch_size=[2, 4])},
                    batch_size=[2, 4])
    with pytest.raises(ValueError, match=r"the input TensorDict has batch_size \(2, 4\); expected a TensorDict of "
                                         r"batch_size \(2,\)"):
        env.step(td)


def test_action_given_as_a_tensordict():
    env = garden()
    td = env.reset()
    td["agents", "action"] = env.action_spec.rand()  # a Composite's sample, not the ids
    with pytest.raises(TypeError, match=r"\('agents', 'action'\) is a .*TensorDict, not a tensor"):
        env.step(td)


def test_action_values_and_float_dtype():
    env = garden()
    td = env.reset().set(keys.ACTION, torch.full((2, 4), NUM_ACTIONS))
    with pytest.raises(ValueError, match=r"\('agents', 'action'\) contains 11; allowed action ids are 0..10"):
        env.step(td)
    td = env.reset().set(keys.ACTION, torch.zeros(2, 4))
    with pytest.raises(TypeError, match=r"\('agents', 'action'\) must be an integer tensor of ids 0..10, got dtype "
                                        r"torch.float32"):
        env.step(td)


@pytest.mark.parametrize("dtype", [torch.uint8, torch.int8, torch.int16, torch.int32])
def test_every_integer_dtype_of_valid_ids_acts_like_long(dtype):
    ids = torch.tensor([[0, 1, 2, 3], [9, 10, 5, 8]])
    results = []
    for d in (torch.long, dtype):
        env = garden()
        td = env.reset().set(keys.ACTION, ids.to(d))
        results.append(env.step(td)["next"])
    assert torch.equal(results[0][keys.POSE], results[1][keys.POSE])
    assert torch.equal(results[0][keys.REWARD], results[1][keys.REWARD])
    assert not torch.equal(results[1][keys.POSE], garden().reset()[keys.POSE])  # the actions did act


# ------------------------------------------------------------------ reset masks


def _stepped(env: PoseTrackingEnv, steps: int = 4):
    td = env.reset()
    for _ in range(steps):
        td = step_mdp(env.rand_step(td))
    return td


def test_group_reset_keeps_the_other_worlds_observations():
    env = PoseTrackingEnv("random_room", num_envs=3, num_cameras=4, seed=0)
    td = _stepped(env)
    before = td.clone()
    steps_before = env.world.state.step_count.clone()
    mask = torch.zeros(3, 4, 1, dtype=torch.bool)
    mask[0] = True
    out = env.reset(td.clone().set((keys.GROUP, "_reset"), mask))
    assert env.world.state.step_count[0] == 0 and torch.equal(env.world.state.step_count[1:], steps_before[1:])
    for key in (keys.POSE, keys.GT_TARGET_POSITION, keys.GT_ERROR, keys.GT_VISIBLE):
        assert torch.equal(out[key][1:], before[key][1:]), key
    assert not torch.equal(out[keys.POSE][0], before[keys.POSE][0])  # world 0 started anew
    assert torch.equal(out[keys.POSE], env.world.pose())  # and every row is the world's current state


def test_group_reset_of_some_cameras_of_a_world_is_an_error():
    env = garden(num_envs=3)
    td = _stepped(env)
    mask = torch.zeros(3, 4, 1, dtype=torch.bool)
    mask[1, 2] = True
    steps_before = env.world.state.step_count.clone()
    with pytest.raises(ValueError, match=r"\('agents', '_reset'\) marks only some cameras of world\(s\) \[1\]: the "
                                         r"cameras of a world share its target and are reset together"):
        env.reset(td.set((keys.GROUP, "_reset"), mask))
    assert torch.equal(env.world.state.step_count, steps_before)  # nothing was reset

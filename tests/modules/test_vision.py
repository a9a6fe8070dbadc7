"""VisionController: shapes, recurrent state (reset, step == sequence), TorchRL rollouts, gradients."""

from __future__ import annotations

import importlib.util

import pytest
import torch
from tensordict import TensorDict
from torchrl.modules import set_recurrent_mode

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import LearnedSwitcher, PoseController, VisionController, make_vision_actor
from pamc_torchrl.modules.policy import POSE_SIDE, VISION_SIDE
from pamc_torchrl.training.phase2 import VisionA2CLoss, freeze, make_phase2_policy

IMAGE = (16, 16)
HIDDEN = 8
TINY = dict(image_size=IMAGE, channels=(4, 4), kernel_sizes=(3, 3), strides=(2, 1), pools=(2, 1),
            feature_size=8, hidden_size=HIDDEN)
_has_sapien = importlib.util.find_spec("sapien") is not None


def tiny_controller(seed: int = 0) -> VisionController:
    torch.manual_seed(seed)
    return VisionController(**TINY)


def step_td(batch: int, cameras: int, seed: int = 0, is_init: bool = False) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    return TensorDict({
        keys.PIXELS: torch.randint(0, 256, (batch, cameras, *IMAGE, 3), generator=g, dtype=torch.uint8),
        keys.IS_INIT: torch.full((batch, 1), is_init),
        keys.VISION_HIDDEN: torch.randn(batch, cameras, HIDDEN, generator=g),
        keys.VISION_CELL: torch.randn(batch, cameras, HIDDEN, generator=g),
    }, batch_size=[batch])


def test_step_shapes():
    td = tiny_controller()(step_td(2, 3))
    assert td[keys.VISION_LOGITS].shape == (2, 3, 11)
    assert td[keys.VISION_STATE_VALUE].shape == (2, 3, 1)
    assert td[keys.VISION_FEATURES].shape == (2, 3, HIDDEN)
    assert td["next", *keys.VISION_HIDDEN].shape == (2, 3, HIDDEN)
    assert td["next", *keys.VISION_CELL].shape == (2, 3, HIDDEN)
    # psi is the LSTM output, i.e. the next hidden state
    torch.testing.assert_close(td[keys.VISION_FEATURES], td["next", *keys.VISION_HIDDEN])


def test_is_init_zeroes_the_state_per_world():
    net = tiny_controller()
    td = step_td(2, 3)
    td[keys.IS_INIT] = torch.tensor([[True], [False]])
    out = net(td.clone())
    zero = td.clone()
    zero[keys.VISION_HIDDEN].zero_()
    zero[keys.VISION_CELL].zero_()
    fresh = net(zero)
    # world 0 starts an episode: its stored state is ignored; world 1 keeps its state
    torch.testing.assert_close(out[keys.VISION_LOGITS][0], fresh[keys.VISION_LOGITS][0])
    assert (out[keys.VISION_LOGITS][1] - fresh[keys.VISION_LOGITS][1]).abs().max() > 1e-4


def test_sequence_mode_equals_step_mode_with_resets_inside():
    net = tiny_controller()
    steps, batch, cameras = 5, 2, 3
    seq = [step_td(batch, cameras, seed=t) for t in range(steps)]
    resets = torch.tensor([[1, 0, 0, 1, 0], [1, 0, 1, 0, 0]], dtype=torch.bool)  # (B, T)
    hidden = cell = torch.zeros(batch, cameras, HIDDEN)
    stepped = []
    for t, td in enumerate(seq):
        td[keys.IS_INIT] = resets[:, t, None]
        td[keys.VISION_HIDDEN], td[keys.VISION_CELL] = hidden, cell
        out = net(td.clone())
        hidden, cell = out["next", *keys.VISION_HIDDEN], out["next", *keys.VISION_CELL]
        stepped.append(out)
    stepped = torch.stack(stepped, dim=1)  # (B, T)
    inputs = stepped.exclude(keys.VISION_LOGITS, keys.VISION_STATE_VALUE, keys.VISION_FEATURES, "next").clone()
    # the states after t = 0 are not read in sequence mode: garbage there changes nothing
    inputs[keys.VISION_HIDDEN][:, 1:] = 1e3
    inputs[keys.VISION_CELL][:, 1:] = -1e3
    with set_recurrent_mode(True):
        sequence = net(inputs.clone())
    assert sequence[keys.VISION_LOGITS].shape == (batch, steps, cameras, 11)
    torch.testing.assert_close(sequence[keys.VISION_LOGITS], stepped[keys.VISION_LOGITS])
    torch.testing.assert_close(sequence[keys.VISION_FEATURES], stepped[keys.VISION_FEATURES])
    torch.testing.assert_close(sequence["next", *keys.VISION_HIDDEN], stepped["next", *keys.VISION_HIDDEN])
    # the cell state after the last step (TorchRL's LSTMModule convention: zeros before it)
    torch.testing.assert_close(sequence["next", *keys.VISION_CELL][:, -1], stepped["next", *keys.VISION_CELL][:, -1])
    assert not sequence["next", *keys.VISION_CELL][:, :-1].any()
    # one sequence without a batch dim: (T, N, ...)
    with set_recurrent_mode(True):
        single = net(inputs[1].clone())
    torch.testing.assert_close(single[keys.VISION_LOGITS], stepped[keys.VISION_LOGITS][1])
    # outside recurrent mode a (B, T) batch is B x T steps, each from the state stored with it
    stepwise = net(stepped.exclude(keys.VISION_LOGITS, keys.VISION_STATE_VALUE, keys.VISION_FEATURES, "next"))
    torch.testing.assert_close(stepwise[keys.VISION_LOGITS], stepped[keys.VISION_LOGITS])
    torch.testing.assert_close(stepwise["next", *keys.VISION_CELL], stepped["next", *keys.VISION_CELL])
    with set_recurrent_mode(True), pytest.raises(ValueError, match="under set_recurrent_mode"):
        net(inputs.unsqueeze(0))


def test_sequence_gradients_flow_through_time():
    """Under recurrent mode the loss at the last step reaches the CNN through the earlier images (BPTT)."""
    net = tiny_controller()
    td = torch.stack([step_td(1, 2, seed=t) for t in range(4)], dim=1)
    td[keys.VISION_HIDDEN].zero_()
    td[keys.VISION_CELL].zero_()
    pixels = td[keys.PIXELS].float().requires_grad_(True)
    td[keys.PIXELS] = pixels
    with set_recurrent_mode(True):
        out = net(td)
    out[keys.VISION_LOGITS][:, -1].sum().backward()
    assert pixels.grad[:, 0].abs().sum() > 0  # the first image changes the last step's logits


def test_weights_of_the_lstm_cell_releases_load_and_give_the_same_outputs():
    """Checkpoints saved with the former nn.LSTMCell (lstm.weight_ih, ...) load into nn.LSTM."""
    net = tiny_controller()
    cell = torch.nn.LSTMCell(TINY["feature_size"], HIDDEN)
    old = {k: v for k, v in net.module.state_dict().items() if not k.startswith("lstm.")}
    old.update({f"lstm.{k}": v for k, v in cell.state_dict().items()})
    net.module.load_state_dict(old)
    td = step_td(2, 3)
    out = net(td.clone())
    features = net.module.encode(td[keys.PIXELS].flatten(0, 1).permute(0, 3, 1, 2))  # the CNN is channels-first
    h, c = cell(features, (td[keys.VISION_HIDDEN].flatten(0, 1), td[keys.VISION_CELL].flatten(0, 1)))
    torch.testing.assert_close(out["next", *keys.VISION_HIDDEN].flatten(0, 1), h)
    torch.testing.assert_close(out["next", *keys.VISION_CELL].flatten(0, 1), c)


def test_wrong_image_size_is_refused():
    td = step_td(1, 2)
    td[keys.PIXELS] = torch.zeros(1, 2, 20, 20, 3, dtype=torch.uint8)
    with pytest.raises(ValueError, match="image_size"):
        tiny_controller()(td)


def test_channels_first_pixels_are_refused_with_the_layout_named():
    td = step_td(1, 2)
    td[keys.PIXELS] = td[keys.PIXELS].permute(0, 1, 4, 2, 3).contiguous()  # (1, 2, 3, 16, 16)
    with pytest.raises(ValueError, match=r"must be \(\*lead, N, H, W, 3\).*got shape \(1, 2, 3, 16, 16\)"):
        tiny_controller()(td)


@pytest.mark.sapien
@pytest.mark.skipif(not _has_sapien, reason="needs sapien")
@pytest.mark.parametrize("compute", ["default", "channels_last", "bfloat16"])
def test_the_shipped_controller_gives_the_channels_first_logits_on_rendered_frames(compute):
    """The env's (H, W, 3) frames through VisionController give exactly what the channels-first CNN gives on the
    same frames as contiguous (3, H, W) images (the layout the shipped weights were trained and measured in), in
    step and in sequence mode, for each compute path."""
    from pathlib import Path

    from pamc_torchrl.envs import SapienTrackingEnv
    from pamc_torchrl.modules import VirtualTracker
    from pamc_torchrl.training.checkpoint import load_vision_system

    vision, _, _ = load_vision_system(Path(__file__).resolve().parents[2] / "checkpoints" / "vision_controller.pt")
    vision.module.set_compute(channels_last=compute == "channels_last",
                              autocast_dtype=torch.bfloat16 if compute == "bfloat16" else None)
    env = SapienTrackingEnv("garden", num_cameras=2, resolution=vision.config.image_size, seed=0, max_steps=10)
    frames = env.rollout(3, VirtualTracker.from_env(env))[keys.PIXELS]  # (1, 3, 2, H, W, 3)
    env.close()
    assert frames.shape == (1, 3, 2, *vision.config.image_size, 3) and frames.dtype == torch.uint8
    g = torch.Generator().manual_seed(0)
    state = torch.randn(1, 3, 2, vision.config.hidden_size, generator=g)
    td = TensorDict({keys.PIXELS: frames, keys.IS_INIT: torch.zeros(1, 3, 1, dtype=torch.bool),
                     keys.VISION_HIDDEN: state, keys.VISION_CELL: state.clone()}, batch_size=[1, 3])
    channels_first = frames.permute(0, 1, 2, 5, 3, 4).contiguous()  # (1, 3, 2, 3, H, W)
    with torch.no_grad():
        out = vision(td.clone())
        logits, value, psi, _, _ = vision.module.step(channels_first.flatten(0, 2), state.flatten(0, 2),
                                                      state.flatten(0, 2))
        assert torch.equal(out[keys.VISION_LOGITS].flatten(0, 2), logits)
        assert torch.equal(out[keys.VISION_STATE_VALUE].flatten(0, 2), value)
        assert torch.equal(out[keys.VISION_FEATURES].flatten(0, 2), psi)
        with set_recurrent_mode(True):
            sequence = vision(td.clone())
        # (B, T, N, ...) -> (B * N, T, ...) sequences, as the controller runs them
        seq_logits = vision.module.sequence(channels_first.transpose(1, 2).flatten(0, 1),
                                            torch.zeros(2, 3, dtype=torch.bool), state[:, 0].flatten(0, 1),
                                            state[:, 0].flatten(0, 1))[0]
        assert torch.equal(sequence[keys.VISION_LOGITS].transpose(1, 2).flatten(0, 1), seq_logits)


def synthetic_rollout(net: VisionController, controller: torch.Tensor, seed: int = 0) -> TensorDict:
    """A (B, T) batch shaped like a collector's, driven by ``controller`` ids (B, T, N)."""
    batch, steps, cameras = controller.shape
    g = torch.Generator().manual_seed(seed)
    pixels = torch.randint(0, 256, (batch, steps + 1, cameras, *IMAGE, 3), generator=g, dtype=torch.uint8)
    is_init = torch.zeros(batch, steps + 1, 1, dtype=torch.bool)
    is_init[:, 0] = True
    td = TensorDict({keys.PIXELS: pixels, keys.IS_INIT: is_init,
                     keys.VISION_HIDDEN: torch.zeros(batch, steps + 1, cameras, HIDDEN),
                     keys.VISION_CELL: torch.zeros(batch, steps + 1, cameras, HIDDEN)}, batch_size=[batch, steps + 1])
    with torch.no_grad():
        full = net(td)
    now = full[:, :steps].exclude("next")
    now[keys.VISION_HIDDEN][:, 1:] = full["next", *keys.VISION_HIDDEN][:, :steps - 1]
    now[keys.VISION_CELL][:, 1:] = full["next", *keys.VISION_CELL][:, :steps - 1]
    nxt = full[:, 1:].exclude("next", keys.VISION_LOGITS, keys.VISION_STATE_VALUE, keys.VISION_FEATURES)
    nxt[keys.VISION_HIDDEN] = full["next", *keys.VISION_HIDDEN][:, :steps]
    nxt[keys.VISION_CELL] = full["next", *keys.VISION_CELL][:, :steps]
    flag = torch.zeros(batch, steps, 1, dtype=torch.bool)
    nxt.update({"done": flag, "terminated": flag, keys.GROUP_DONE: flag[..., None].expand(batch, steps, cameras, 1),
                keys.GROUP_TERMINATED: flag[..., None].expand(batch, steps, cameras, 1),
                keys.REWARD: torch.rand(batch, steps, cameras, 1, generator=g)})
    now[keys.ACTION] = torch.randint(0, 11, (batch, steps, cameras), generator=g)
    now[keys.SAMPLE_LOG_PROB] = torch.zeros(batch, steps, cameras)
    now[keys.CONTROLLER] = controller
    now["next"] = nxt
    return now


def test_a2c_reaches_the_vision_head_only_through_vision_steps():
    net = tiny_controller()
    loss = VisionA2CLoss(make_vision_actor(net), net, entropy_coeff=0.01)
    controller = torch.full((2, 4, 3), POSE_SIDE)
    controller[0, :, 1] = VISION_SIDE   # camera 1 of world 0 is vision-driven at every step
    controller[1, 2, 2] = VISION_SIDE   # camera 2 of world 1 at one step
    data = synthetic_rollout(net, controller)
    pixels = data[keys.PIXELS].float().requires_grad_(True)
    data[keys.PIXELS] = pixels
    with set_recurrent_mode(True):
        losses = loss(data)
    assert float(losses["masked_fraction"]) == pytest.approx(5 / 24)
    sum(v for k, v in losses.items() if k.startswith("loss_")).backward()
    per_camera = pixels.grad.abs().sum(dim=(1, 3, 4, 5))  # (B, N)
    assert per_camera[0, 1] > 0 and per_camera[1, 2] > 0
    assert per_camera[0, 0] == 0 and per_camera[0, 2] == 0 and per_camera[1, 0] == 0 and per_camera[1, 1] == 0
    # the step after the only vision step of world 1 cannot influence it through the LSTM either
    assert pixels.grad[1, 3, 2].abs().sum() == 0

    net.zero_grad()
    no_vision = synthetic_rollout(net, torch.full((2, 4, 3), POSE_SIDE))
    losses = loss(no_vision)
    sum(v for k, v in losses.items() if k.startswith("loss_")).backward()
    assert all(p.grad is None or p.grad.abs().sum() == 0 for p in net.module.policy_head.parameters())


def test_switcher_loss_as_an_auxiliary_of_the_vision_a2c_runs_the_cnn_once():
    """VisionA2CLoss(auxiliary_losses=[SwitcherLoss]) gives the losses and gradients of the two losses
    summed separately, with one CNN pass (on the rollout's steps) instead of two."""
    from pamc_torchrl.objectives import SwitcherLoss

    net = tiny_controller()
    switcher = LearnedSwitcher(feature_size=HIDDEN, hidden_sizes=(8,))
    controller = torch.full((2, 4, 3), VISION_SIDE)
    controller[1, :, 0] = POSE_SIDE
    data = synthetic_rollout(net, controller)
    data[keys.GT_VISIBLE] = torch.rand(2, 4, 3, 1, generator=torch.Generator().manual_seed(3)) > 0.4
    passes = []
    net.module.cnn.register_forward_hook(lambda module, args, out: passes.append(args[0].shape[0]))

    def grads(losses):
        params = [*net.parameters(), *switcher.parameters()]
        return torch.autograd.grad(sum(v for k, v in losses.items() if k.startswith("loss_")), params,
                                   allow_unused=True)

    with set_recurrent_mode(True):
        separate = VisionA2CLoss(make_vision_actor(net), net)(data)
        separate.update(SwitcherLoss(switcher, feature_network=net)(data))
        separate_grads, separate_passes = grads(separate), list(passes)
        passes.clear()
        joint = VisionA2CLoss(make_vision_actor(net), net, auxiliary_losses=[SwitcherLoss(switcher)])(data)
        joint_grads, joint_passes = grads(joint), list(passes)
    steps = 2 * 4 * 3
    assert separate_passes.count(steps) == 2 and joint_passes.count(steps) == 1
    for key in ("loss_objective", "loss_critic", "loss_entropy", "loss_switcher", "switcher_accuracy"):
        torch.testing.assert_close(joint[key], separate[key])
    for a, b in zip(joint_grads, separate_grads):
        if a is None or b is None:
            assert a is None and b is None
        else:
            torch.testing.assert_close(a, b)


def test_pose_controller_gets_no_gradient_in_phase2():
    net = tiny_controller()
    pose = freeze(PoseController(embed_size=8, hidden_size=8, head_size=8))
    switcher = LearnedSwitcher(feature_size=HIDDEN, hidden_sizes=(8,))
    policy = make_phase2_policy(net, switcher, pose)
    td = step_td(2, 3, is_init=True)
    td[keys.POSE] = torch.randn(2, 3, 6).abs() + 1.0
    out = policy(td)
    assert out[keys.ACTION].shape == (2, 3)
    assert out[keys.SWITCH_LABEL].shape == (2, 3, 1)
    sees = out[keys.SWITCH_LABEL].squeeze(-1) > 0.5
    torch.testing.assert_close(out[keys.CONTROLLER], sees.long())
    torch.testing.assert_close(out[keys.ACTION], torch.where(sees, out[keys.VISION_ACTION], out[keys.POSE_ACTION]))
    objective = out[keys.VISION_LOGITS].sum() + out[keys.SWITCH_LOGIT].sum() + out[keys.POSE_LOGITS].sum()
    assert not out[keys.POSE_LOGITS].requires_grad
    objective.backward()
    assert all(p.grad is None for p in pose.parameters())
    assert all(p.grad is not None for p in switcher.parameters())


@pytest.mark.skipif(not _has_sapien, reason="needs sapien")
def test_env_rollout_and_collector_on_sapien():
    from torchrl.collectors import Collector
    from torchrl.envs import TransformedEnv
    from torchrl.modules.utils import get_env_transforms_from_module

    from pamc_torchrl.envs import SapienTrackingEnv

    base = SapienTrackingEnv("random_room", num_cameras=2, resolution=IMAGE, seed=0, num_envs=2, max_steps=4)
    net = tiny_controller()
    actor = make_vision_actor(net, action_key=keys.ACTION)
    env = TransformedEnv(base, get_env_transforms_from_module(actor))
    try:
        rollout = env.rollout(6, actor, break_when_any_done=False)  # truncation after 4 steps resets
        assert rollout[keys.VISION_HIDDEN].shape == (2, 6, 2, HIDDEN)
        assert rollout["is_init"].squeeze(-1)[0].tolist() == [True, False, False, False, True, False]
        state_norm = rollout[keys.VISION_HIDDEN].abs().sum(-1)
        assert (state_norm[:, 0] == 0).all() and (state_norm[:, 4] == 0).all() and (state_norm[:, 1] > 0).all()
        # re-running the rollout as sequences reproduces every step
        replay = net(rollout.exclude(keys.VISION_LOGITS, "next").clone())
        torch.testing.assert_close(replay[keys.VISION_LOGITS], rollout[keys.VISION_LOGITS])

        collector = Collector(env, actor, frames_per_batch=6, total_frames=12)
        batches = list(collector)
        collector.shutdown()
        assert [b.batch_size for b in batches] == [torch.Size([2, 3])] * 2
        second = batches[1]
        # the second batch continues the LSTM state of the first
        assert second[keys.VISION_HIDDEN][:, 0].abs().sum() > 0
        replay = net(second.exclude(keys.VISION_LOGITS, "next").clone())
        torch.testing.assert_close(replay[keys.VISION_LOGITS], second[keys.VISION_LOGITS])
    finally:
        env.close()


def test_primer_sizes_the_states_on_a_first_reset():
    from torchrl.envs import TransformedEnv
    from torchrl.modules.utils import get_env_transforms_from_module

    from pamc_torchrl.envs import PoseTrackingEnv

    env = TransformedEnv(PoseTrackingEnv("garden", num_envs=2, num_cameras=3, seed=0),
                         get_env_transforms_from_module(tiny_controller()))
    td = env.reset()  # before anything read the specs
    assert td[keys.VISION_HIDDEN].shape == (2, 3, HIDDEN)
    assert td[keys.GROUP].batch_size == (2, 3)
    assert float(td[keys.VISION_CELL].abs().sum()) == 0.0
    assert env.observation_spec[keys.VISION_HIDDEN].shape == (2, 3, HIDDEN)


def test_a_checkpoint_with_lstm_cell_names_loads_and_warm_starts_in_full(tmp_path):
    """Vision systems shipped before the LSTM module (the early 0.1 files) were saved with nn.LSTMCell
    names: such a file loads (and warm-starts an ablation) with its LSTM, which computes what the
    LSTMCell of its release computed. The file is the shipped one with its LSTM renamed that way."""
    from pathlib import Path

    from pamc_torchrl.modules import LearnedSwitcher
    from pamc_torchrl.training.checkpoint import (VISION_SYSTEM_KIND, load_checkpoint, load_vision_system, save_checkpoint,
                                                  warm_start_vision_system)

    shipped = load_checkpoint(Path(__file__).resolve().parents[2] / "checkpoints" / "vision_controller.pt")
    payload = {k: v for k, v in shipped.items() if k not in ("format", "version", "kind")}
    payload["model"] = {k.removesuffix("_l0") if ".lstm." in k else k: v for k, v in shipped["model"].items()}
    path = save_checkpoint(tmp_path / "lstm_cell_names.pt", payload, kind=VISION_SYSTEM_KIND)
    raw = load_checkpoint(path)["model"]
    assert "module.lstm.weight_ih" in raw  # the file keeps the old names
    vision, _, _ = load_vision_system(path)
    cell = torch.nn.LSTMCell(vision.config.feature_size, vision.config.hidden_size)
    cell.load_state_dict({k: raw[f"module.lstm.{k}"] for k in ("weight_ih", "weight_hh", "bias_ih", "bias_hh")})
    g = torch.Generator().manual_seed(0)
    pixels = torch.randint(0, 256, (1, 2, *vision.config.image_size, 3), generator=g, dtype=torch.uint8)
    state = torch.randn(1, 2, vision.config.hidden_size, generator=g)
    td = TensorDict({keys.PIXELS: pixels, keys.IS_INIT: torch.zeros(1, 1, dtype=torch.bool),
                     keys.VISION_HIDDEN: state, keys.VISION_CELL: state.clone()}, batch_size=[1])
    with torch.no_grad():
        out = vision(td)
        h, c = cell(vision.module.encode(pixels[0].permute(0, 3, 1, 2)), (state[0], state[0]))
    torch.testing.assert_close(out["next", *keys.VISION_HIDDEN][0], h)
    torch.testing.assert_close(out["next", *keys.VISION_CELL][0], c)

    ablation = VisionController(vision.config, head="mv")
    fresh = warm_start_vision_system(path, ablation, LearnedSwitcher(feature_size=vision.config.hidden_size))
    assert not any(".lstm." in name for name in fresh)
    torch.testing.assert_close(ablation.module.lstm.weight_ih_l0, raw["module.lstm.weight_ih"])

"""TorchRL interoperability: TorchRL's own multi-agent stack runs on our env with no adapters
(examples/ippo_pose_env.py), and our controllers run on another env's group."""

import sys
from pathlib import Path

import torch
from tensordict import TensorDict
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase, ParallelEnv, TransformedEnv
from torchrl.envs.utils import check_env_specs
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, keys

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import ippo_pose_env  # noqa: E402


def test_ippo_improves_mean_camera_reward():
    cfg = ippo_pose_env.IPPOConfig(num_workers=2, worlds_per_worker=32, frames_per_batch=3200, iterations=6,
                                   minibatch_size=800, seed=0)
    history = ippo_pose_env.train(cfg)
    assert len(history) == 6
    # measured: -0.07 -> +0.5 over these 6 iterations; a broken env/spec contract stays flat
    assert history[-1] > history[0] + 0.2, history


def test_parallel_env_of_batched_pose_envs():
    env = ParallelEnv(2, lambda: PoseTrackingEnv("garden", num_envs=3, num_cameras=3, seed=0))
    try:
        check_env_specs(env)
        td = env.rollout(4)
        assert td["next", keys.REWARD].shape == (2, 3, 4, 3, 1)  # (workers, worlds, time, cameras, 1)
        assert td[keys.POSE].dtype == torch.float32
    finally:
        env.close()


class _DroneSwarm(EnvBase):
    """Not one of ours: a group ``"drones"`` of 3 agents with a 6-d pose, a seen flag and an image.

    Each drone's pose drifts by its action; nothing else. It only has to speak TorchRL.
    """

    def __init__(self, batch: int = 2, agents: int = 3, image: int = 16):
        super().__init__(batch_size=torch.Size([batch]))
        g = (batch, agents)
        self.observation_spec = Composite(
            drones=Composite(pose=Unbounded(shape=(*g, 6)), seen=Unbounded(shape=(*g, 1)),
                             camera=Bounded(0, 255, shape=(*g, image, image, 3), dtype=torch.uint8), shape=g),
            shape=(batch,))
        self.action_spec = Composite(drones=Composite(move=Categorical(11, shape=g), shape=g), shape=(batch,))
        self.reward_spec = Composite(drones=Composite(reward=Unbounded(shape=(*g, 1)), shape=g), shape=(batch,))
        self._agents, self._image = agents, image

    def _obs(self, pose):
        b = self.batch_size[0]
        seen = (pose[..., :1] > 0).float()
        camera = torch.randint(0, 255, (b, self._agents, self._image, self._image, 3), dtype=torch.uint8)
        return {"drones": {"pose": pose, "seen": seen, "camera": camera}}

    def _reset(self, td=None, **kwargs):
        self._pose = torch.randn(self.batch_size[0], self._agents, 6)
        return TensorDict(self._obs(self._pose), batch_size=self.batch_size)

    def _step(self, td):
        self._pose = self._pose + 0.01 * td["drones", "move"].float()[..., None]
        out = TensorDict(self._obs(self._pose), batch_size=self.batch_size)
        out["drones", "reward"] = -self._pose[..., :1].abs()
        out["done"] = torch.zeros(*self.batch_size, 1, dtype=torch.bool)
        out["terminated"] = out["done"].clone()
        return out

    def _set_seed(self, seed):
        torch.manual_seed(seed)


def test_our_controllers_drive_another_envs_group_through_their_keys():
    """PoseController and VisionController read and write any group's keys (no adapter code)."""
    from pamc_torchrl.modules import PoseController, VisionController, make_pose_actor, make_vision_actor

    pose_actor = make_pose_actor(
        PoseController(embed_size=8, hidden_size=8, head_size=8, in_keys=[("drones", "pose"), ("drones", "seen")],
                       out_keys=[("drones", "logits"), ("drones", "value")]),
        action_key=("drones", "move"), log_prob_key=("drones", "move_log_prob"))
    env = _DroneSwarm()
    td = env.rollout(5, pose_actor)
    assert td["drones", "move"].shape == (2, 5, 3) and td["drones", "value"].shape == (2, 5, 3, 1)

    vision = VisionController(image_size=(16, 16), channels=(4,), kernel_sizes=(3,), strides=(2,), pools=(2,),
                              feature_size=8, hidden_size=8,
                              in_keys=[("drones", "camera"), "is_init", ("drones", "h"), ("drones", "c")],
                              out_keys=[("drones", "logits"), ("drones", "value"), ("drones", "psi"),
                                        ("next", "drones", "h"), ("next", "drones", "c")])
    vision_actor = make_vision_actor(vision, action_key=("drones", "move"), log_prob_key=("drones", "move_log_prob"))
    env = TransformedEnv(_DroneSwarm(), get_env_transforms_from_module(vision_actor))
    td = env.rollout(5, vision_actor)
    assert td["drones", "psi"].shape == (2, 5, 3, 8)
    assert td["next", "drones", "h"].shape == (2, 5, 3, 8)  # the LSTM state is carried in the drones' group

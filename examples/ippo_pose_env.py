"""TorchRL's own multi-agent stack on PoseTrackingEnv, with no adapters.

IPPO (or MAPPO with ``centralized_critic=True``) as in TorchRL's multi-agent examples:
``MultiAgentMLP`` policy and critic, ``ClipPPOLoss`` with GAE, standard transforms
(``CatTensors``, ``ObservationNorm``, ``RewardSum``, ``StepCounter``, ``InitTracker``) and a
``SerialEnv``/``ParallelEnv`` of batched pose envs.

The observation is *privileged* on purpose (each camera's own ``gt_error`` and pose): it is a
sanity check that the env's multi-agent specs, done keys and rewards plug straight into
TorchRL and give a learning signal within a minute on a CPU, not the paper's method (which
never feeds ground truth to a learned policy).

    python examples/ippo_pose_env.py --iterations 30
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.envs import (
    CatTensors,
    ObservationNorm,
    ParallelEnv,
    RewardSum,
    SerialEnv,
    StepCounter,
    InitTracker,
    TransformedEnv,
)
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from pamc_torchrl.envs import PoseTrackingEnv, keys

OBSERVATION = (keys.GROUP, "observation")
EPISODE_REWARD = (keys.GROUP, "episode_reward")


@dataclass
class IPPOConfig:
    scenario: str = "random_room"
    num_workers: int = 2
    worlds_per_worker: int = 64
    num_cameras: int = 4
    max_steps: int = 100
    parallel: bool = False
    frames_per_batch: int = 6400
    iterations: int = 20
    epochs: int = 4
    minibatch_size: int = 1600
    lr: float = 3e-4
    gamma: float = 0.9
    lmbda: float = 0.9
    entropy_coeff: float = 0.01
    centralized_critic: bool = False
    seed: int = 0


def make_env(cfg: IPPOConfig) -> TransformedEnv:
    """A batched env of ``num_workers`` x ``worlds_per_worker`` worlds with standard transforms."""

    def one(i: int):
        return lambda: PoseTrackingEnv(cfg.scenario, num_envs=cfg.worlds_per_worker, num_cameras=cfg.num_cameras,
                                       max_steps=cfg.max_steps, seed=cfg.seed + i)

    batched = (ParallelEnv if cfg.parallel else SerialEnv)(cfg.num_workers, [one(i) for i in range(cfg.num_workers)])
    env = TransformedEnv(
        batched,
        CatTensors(in_keys=[keys.GT_ERROR, keys.POSE], out_key=OBSERVATION, del_keys=False),
    )
    env.append_transform(ObservationNorm(in_keys=[OBSERVATION], standard_normal=True))
    env.append_transform(RewardSum(in_keys=[keys.REWARD], out_keys=[EPISODE_REWARD]))
    env.append_transform(StepCounter())
    env.append_transform(InitTracker())
    env.transform[1].init_stats(num_iter=20, reduce_dim=(0, 1, 2, 3), cat_dim=1)
    return env


def make_agents(env, cfg: IPPOConfig) -> tuple[ProbabilisticActor, ValueOperator]:
    obs_dim = env.observation_spec[OBSERVATION].shape[-1]
    n_actions = env.full_action_spec[keys.ACTION].space.n
    policy_net = MultiAgentMLP(obs_dim, n_actions, cfg.num_cameras, centralized=False, share_params=True,
                               depth=2, num_cells=64, activation_class=nn.Tanh)
    actor = ProbabilisticActor(
        TensorDictModule(policy_net, in_keys=[OBSERVATION], out_keys=[keys.LOGITS]),
        spec=env.full_action_spec[keys.ACTION],
        in_keys={"logits": keys.LOGITS},
        out_keys=[keys.ACTION],
        distribution_class=torch.distributions.Categorical,
        return_log_prob=True,
        log_prob_key=keys.SAMPLE_LOG_PROB,
    )
    critic_net = MultiAgentMLP(obs_dim, 1, cfg.num_cameras, centralized=cfg.centralized_critic, share_params=True,
                               depth=2, num_cells=64, activation_class=nn.Tanh)
    critic = ValueOperator(critic_net, in_keys=[OBSERVATION], out_keys=[keys.STATE_VALUE])
    return actor, critic


def train(cfg: IPPOConfig) -> list[float]:
    """Trains and returns the mean per-step camera reward of every iteration's batch."""
    torch.manual_seed(cfg.seed)
    env = make_env(cfg)
    actor, critic = make_agents(env, cfg)
    collector = Collector(env, actor, frames_per_batch=cfg.frames_per_batch,
                          total_frames=cfg.frames_per_batch * cfg.iterations)
    loss = ClipPPOLoss(actor, critic, clip_epsilon=0.2, entropy_coeff=cfg.entropy_coeff, normalize_advantage=False)
    loss.set_keys(reward=keys.REWARD, action=keys.ACTION, sample_log_prob=keys.SAMPLE_LOG_PROB,
                  value=keys.STATE_VALUE, done=keys.GROUP_DONE, terminated=keys.GROUP_TERMINATED)
    loss.make_value_estimator(ValueEstimators.GAE, gamma=cfg.gamma, lmbda=cfg.lmbda)
    optim = torch.optim.Adam(loss.parameters(), cfg.lr)
    history = []
    for batch in collector:
        history.append(float(batch["next", keys.REWARD].mean()))
        with torch.no_grad():
            loss.value_estimator(batch, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
        flat = batch.reshape(-1)
        for _ in range(cfg.epochs):
            for idx in torch.randperm(flat.numel()).split(cfg.minibatch_size):
                out = loss(flat[idx])
                total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
                optim.zero_grad()
                total.backward()
                nn.utils.clip_grad_norm_(loss.parameters(), 1.0)
                optim.step()
        collector.update_policy_weights_()
    collector.shutdown()  # also closes the env
    return history


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    for name, value in vars(IPPOConfig()).items():
        kind = (lambda s: s.lower() in ("1", "true", "yes")) if isinstance(value, bool) else type(value)
        parser.add_argument(f"--{name.replace('_', '-')}", type=kind, default=value)
    cfg = IPPOConfig(**{k.replace("-", "_"): v for k, v in vars(parser.parse_args()).items()})
    torch.set_num_threads(2)
    for i, r in enumerate(train(cfg)):
        print(f"iteration {i:3d}  mean camera reward {r:+.3f}")


if __name__ == "__main__":
    main()

"""A TorchRL project of its own: ClipPPOLoss + our SwitcherLoss with its own switcher on PoseTrackingEnv.

Only TorchRL's API and the documented public names of pamc_torchrl (the env, its keys, the
loss); no glue. The observation is privileged on purpose (each camera's ``gt_error`` and pose):
from it the user's switcher can learn whether the target is in a camera's field of view, which
the test checks.
"""

from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.envs import CatTensors, InitTracker, TransformedEnv
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.objectives import SwitcherLoss

OBSERVATION = (keys.GROUP, "observation")
MY_LOGIT = (keys.GROUP, "my_visible_logit")


def test_clip_ppo_and_switcher_loss_train_together():
    torch.manual_seed(0)
    env = TransformedEnv(PoseTrackingEnv("random_room", num_envs=16, num_cameras=3, max_steps=50, seed=0),
                         CatTensors(in_keys=[keys.GT_ERROR, keys.POSE], out_key=OBSERVATION, del_keys=False))
    env.append_transform(InitTracker())
    n_obs, n_cam = env.observation_spec[OBSERVATION].shape[-1], 3
    actor = ProbabilisticActor(
        TensorDictModule(MultiAgentMLP(n_obs, 11, n_cam, centralized=False, share_params=True, depth=1,
                                       num_cells=32), in_keys=[OBSERVATION], out_keys=[keys.LOGITS]),
        spec=env.full_action_spec[keys.ACTION], in_keys={"logits": keys.LOGITS}, out_keys=[keys.ACTION],
        distribution_class=torch.distributions.Categorical, return_log_prob=True, log_prob_key=keys.SAMPLE_LOG_PROB)
    critic = ValueOperator(MultiAgentMLP(n_obs, 1, n_cam, centralized=False, share_params=True, depth=1, num_cells=32),
                           in_keys=[OBSERVATION], out_keys=[keys.STATE_VALUE])
    switcher = TensorDictModule(nn.Sequential(nn.LayerNorm(n_obs), nn.Linear(n_obs, 32), nn.Tanh(), nn.Linear(32, 1)),
                                in_keys=[OBSERVATION], out_keys=[MY_LOGIT])

    ppo = ClipPPOLoss(actor, critic, entropy_coeff=0.01)
    ppo.set_keys(reward=keys.REWARD, action=keys.ACTION, sample_log_prob=keys.SAMPLE_LOG_PROB,
                 value=keys.STATE_VALUE, done=keys.GROUP_DONE, terminated=keys.GROUP_TERMINATED)
    ppo.make_value_estimator(ValueEstimators.GAE, gamma=0.9, lmbda=0.9)
    switcher_loss = SwitcherLoss(switcher, class_weighting="balanced")
    # Keys are configurable as in every TorchRL loss: here the target is "in the field of view",
    # which the privileged observation determines (occlusion, in gt_visible, it does not see).
    switcher_loss.set_keys(target=keys.GT_IN_VIEW)
    optim = torch.optim.Adam([{"params": ppo.parameters()}, {"params": switcher.parameters(), "lr": 2e-2}], lr=3e-3)
    collector = Collector(env, actor, frames_per_batch=16 * 20, total_frames=16 * 20 * 3)
    history = []
    for batch in collector:
        with torch.no_grad():
            ppo.value_estimator(batch, params=ppo.critic_network_params, target_params=ppo.target_critic_network_params)
        for _ in range(15):
            losses = ppo(batch).update(switcher_loss(batch))
            total = sum(v for k, v in losses.items() if k.startswith("loss_"))
            optim.zero_grad()
            total.backward()
            optim.step()
            history.append(float(losses["loss_switcher"]))
        collector.update_policy_weights_()
    collector.shutdown()
    assert {"loss_objective", "loss_critic", "loss_entropy", "loss_switcher"} <= set(losses.keys())
    assert all(torch.isfinite(torch.tensor(history)))
    # the switcher learns its target from the privileged observation
    assert sum(history[-5:]) / 5 < 0.7 * sum(history[:5]) / 5, history
    assert float(losses["switcher_accuracy"]) > 0.75, float(losses["switcher_accuracy"])

"""Building and evaluating the phase-1 gated system; statistics of a training batch.

:func:`make_tracking_env` builds a tracking env with the transforms a policy needs
(``InitTracker`` + the switcher's primer); :func:`evaluate_gated_system` runs ``episodes``
parallel worlds for one full episode each, deterministically, and returns the paper's metrics
split by controller. Both the training recipe (periodic evaluation) and ``recipes/evaluate.py``
use them, so the figures in the CSV log and in ``metrics.json`` are computed the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch
from tensordict import NestedKey, TensorDictBase
from tensordict.nn import InteractionType, TensorDictModuleBase, set_interaction_type
from torchrl.envs import EnvBase, TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, TrackingEnvBase, keys
from pamc_torchrl.evaluation.metrics import blind_metrics_by_seeing, tracking_metrics
from pamc_torchrl.modules.policy import POSE_SIDE, SwitchGatedPolicy, make_phase1_policy
from pamc_torchrl.modules.switcher import RandomSwitcher

__all__ = ["ENV_KINDS", "GATE_IMAGE_KEYS", "IMAGE_KEYS", "StepObserver", "make_base_env", "make_tracking_env", "rollout_without",
           "deterministic_rollout", "evaluate_gated_system", "batch_statistics"]

#: ``env=`` choices: the analytic pose env, and the SAPIEN-rendered env (when installed).
ENV_KINDS: tuple[str, ...] = ("pose", "sapien")

PoseSideFactory = Callable[[TrackingEnvBase], TensorDictModuleBase]
"""Builds the pose-side module for an env (a PoseController or a baseline)."""


def make_base_env(kind: str, scenario: str, *, num_envs: int, num_cameras: int, max_steps: int,
                  seed: int, device: str | torch.device = "cpu", **kwargs) -> TrackingEnvBase:
    """A tracking env of ``kind`` (one of :data:`ENV_KINDS`).

    Raises:
        ValueError: unknown kind.
        RuntimeError: ``kind="sapien"`` while the SAPIEN env cannot be imported.
    """
    if kind == "pose":
        cls = PoseTrackingEnv
    elif kind == "sapien":
        try:
            from pamc_torchrl.envs import SapienTrackingEnv as cls  # noqa: N813
        except ImportError as err:
            raise RuntimeError(f"env=sapien needs pamc_torchrl.envs.SapienTrackingEnv, which cannot be imported "
                               f"({err})") from err
    else:
        raise ValueError(f"env={kind!r} is not an env kind; valid kinds: {ENV_KINDS}")
    return cls(scenario, num_envs=num_envs, num_cameras=num_cameras, max_steps=max_steps, seed=seed,
               device=device, **kwargs)


def make_tracking_env(base: EnvBase, policy: TensorDictModuleBase) -> TransformedEnv:
    """``base`` with the transforms ``policy`` needs (``InitTracker`` and its primers)."""
    return TransformedEnv(base, get_env_transforms_from_module(policy))


GATE_IMAGE_KEYS: tuple[NestedKey, ...] = (keys.VIEW_HISTORY, ("next", *keys.VIEW_HISTORY))
"""The images ``StillViewGate`` keeps from step to step (``L`` per camera-step): left out of every stored rollout."""

IMAGE_KEYS: tuple[NestedKey, ...] = (keys.PIXELS, keys.CROP, ("next", *keys.PIXELS), ("next", *keys.CROP),
                                     *GATE_IMAGE_KEYS)
"""The images of a step and of its ``"next"`` (and the ones ``StillViewGate`` keeps): what dominates a
stored rollout's memory (uint8 ``(B, T, N, H, W, 3)`` each; 30 worlds x 500 steps x 4 cameras at 80x80 are
1.15 GB per key)."""


StepObserver = Callable[[int, TensorDictBase], None]
"""Called as ``observe(t, tensordict)`` at every step ``t`` of a rollout, after the policy acted and before the env
steps: it may read what the stored rollout leaves out (a few camera images for a picture), and must not write."""


def rollout_without(env: EnvBase, policy: TensorDictModuleBase, steps: int,
                    exclude: Sequence[NestedKey] = (), tensordict: TensorDictBase | None = None,
                    observe: StepObserver | None = None) -> TensorDictBase:
    """``env.rollout(steps, policy, break_when_any_done=False)`` with ``exclude`` left out of every stored step.

    The same steps as TorchRL's loop (done worlds are reset and run on; the last step is not
    reset), returned as one ``(*batch, steps)`` TensorDict; the policy still reads the excluded
    keys at every step. The caller sets the grad mode and the interaction type.

    Args:
        env: the env, with the transforms ``policy`` needs (:func:`make_tracking_env`).
        policy: the acting module.
        steps: how many steps.
        exclude: keys (root or ``("next", ...)``) not kept. :data:`IMAGE_KEYS` keeps a long
            evaluation's memory to its figures: the stored images otherwise grow with
            worlds x steps x cameras, twice.
        tensordict: the first step's TensorDict, from ``env.reset()`` (``None``: reset here).
        observe: a :data:`StepObserver` (``None``: none).
    """
    if not exclude and observe is None:
        return env.rollout(steps, policy, break_when_any_done=False, tensordict=tensordict,
                           auto_reset=tensordict is None)
    if tensordict is None:
        tensordict = env.reset()
    kept = []
    for t in range(steps):
        tensordict.update(policy(tensordict))
        if observe is not None:
            observe(t, tensordict)
        if t == steps - 1:
            step = env.step(tensordict)
        else:
            step, tensordict = env.step_and_maybe_reset(tensordict)
        kept.append(step.exclude(*exclude))
    return torch.stack(kept, dim=len(env.batch_size))


def deterministic_rollout(base: EnvBase, policy: TensorDictModuleBase, steps: int, *,
                          exclude: Sequence[NestedKey] = (), observe: StepObserver | None = None) -> TensorDictBase:
    """``steps`` deterministic steps of ``policy`` in ``base`` (with the transforms it needs), then closes the env.

    ``exclude``: keys left out of the returned rollout; ``observe``: called at every step (:func:`rollout_without`).
    """
    env = make_tracking_env(base, policy)
    try:
        with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
            return rollout_without(env, policy, steps, exclude, observe=observe)
    finally:
        env.close()


def evaluate_gated_system(
    pose_side: PoseSideFactory,
    scenario: str,
    *,
    episodes: int,
    num_cameras: int,
    seed: int,
    max_steps: int = 500,
    env_kind: str = "pose",
    switcher_mode: str = "episode",
    min_blind: int = 1,
    max_blind: int | None = None,
    device: str | torch.device = "cpu",
    return_rollout: bool = False,
    early_termination: bool | None = None,
) -> dict[str, Any] | tuple[dict[str, Any], TensorDictBase]:
    """Phase-1 system on a map: VirtualTracker on the seeing cameras, ``pose_side`` on the blind ones.

    ``episodes`` worlds run one episode each in parallel (fixed length ``max_steps`` on the test
    maps, which never terminate early); stochastic modules take their mode. The switcher and the
    env are seeded from ``seed``, so two calls with the same seed draw the same starts and the
    same blind cameras whatever ``pose_side`` is.

    Args:
        pose_side: builds the pose-side module for the env.
        scenario: map name.
        episodes: number of episodes (= parallel worlds).
        num_cameras: cameras per world.
        seed: env and switcher seed.
        max_steps: episode length.
        env_kind: one of :data:`ENV_KINDS`.
        switcher_mode, min_blind, max_blind: the random switcher (see :class:`RandomSwitcher`).
        device: torch device.
        return_rollout: also return the rollout TensorDict.
        early_termination: the env's rule (``None``: the map's default, off on the test maps).

    Returns:
        :func:`~pamc_torchrl.evaluation.metrics.tracking_metrics` output (with ``per_controller``
        entries ``"pose"`` = blind cameras and ``"vision"`` = seeing cameras), plus ``episodes``
        and ``blind_by_seeing`` (:func:`~pamc_torchrl.evaluation.metrics.blind_metrics_by_seeing`).
    """
    base = make_base_env(env_kind, scenario, num_envs=episodes, num_cameras=num_cameras, max_steps=max_steps,
                         seed=seed, device=device, early_termination=early_termination)
    switcher = RandomSwitcher(num_cameras, mode=switcher_mode, min_blind=min_blind, max_blind=max_blind,
                              seed=seed + 1)
    policy = make_phase1_policy(base, pose_side(base), switcher=switcher)
    rollout = deterministic_rollout(base, policy, max_steps, exclude=() if return_rollout else IMAGE_KEYS)
    metrics = tracking_metrics(rollout)
    metrics["episodes"] = episodes
    metrics["blind_by_seeing"] = blind_metrics_by_seeing(rollout)
    return (metrics, rollout) if return_rollout else metrics


def _masked_mean(value: torch.Tensor, mask: torch.Tensor) -> float:
    count = mask.sum()
    return float((value * mask).sum() / count) if count > 0 else float("nan")


@torch.no_grad()
def batch_statistics(data: TensorDictBase, policy: SwitchGatedPolicy | None = None) -> dict[str, float]:
    """Training-batch figures of a ``(B, T)`` collected rollout.

    Returns:
        ``reward_pose`` / ``error_pose_deg`` / ``in_view_pose``: mean reward, Mean Error and
        Success Rate over the pose-controlled camera-steps; ``reward_all``: over every camera;
        ``episodes_done``: episodes that ended in the batch.
    """
    controller_key = policy.controller_key if policy is not None else keys.CONTROLLER
    pose = (data.get(controller_key) == POSE_SIDE).float()
    nxt = data.get("next")
    reward = nxt.get(keys.REWARD).squeeze(-1)
    error = nxt.get(keys.GT_ERROR).abs().mean(-1)
    in_view = nxt.get(keys.GT_IN_VIEW).squeeze(-1).float()
    return {
        "reward_pose": _masked_mean(reward, pose),
        "error_pose_deg": _masked_mean(error, pose),
        "in_view_pose": _masked_mean(in_view, pose),
        "reward_all": float(reward.mean()),
        "episodes_done": float(nxt.get("done").sum()),
    }

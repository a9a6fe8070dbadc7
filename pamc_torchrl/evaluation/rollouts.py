"""Tracking envs and rollouts for evaluation: the env a policy needs, rollouts that leave the images out.

:func:`make_base_env` builds a tracking env by kind (``pose`` or ``sapien``); :func:`make_tracking_env` adds the
transforms a policy needs (``InitTracker`` and its primers); :func:`rollout_without` / :func:`deterministic_rollout`
run it and keep every step but the images (:data:`IMAGE_KEYS`). The runners of
:mod:`pamc_torchrl.evaluation.runners`, the training recipes' periodic evaluation and the failure finder use them,
so the figures in the CSV log and in ``metrics.json`` are computed the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch
from tensordict import NestedKey, TensorDictBase
from tensordict.nn import InteractionType, TensorDictModuleBase, set_interaction_type
from torchrl.envs import EnvBase, TransformedEnv
from torchrl.modules.utils import get_env_transforms_from_module

from pamc_torchrl.envs import PoseTrackingEnv, TrackingEnvBase, keys

__all__ = ["ENV_KINDS", "GATE_IMAGE_KEYS", "IMAGE_KEYS", "StepObserver", "make_base_env", "make_tracking_env",
           "rollout_without", "deterministic_rollout"]

#: ``env=`` choices: the analytic pose env, and the SAPIEN-rendered env (when installed).
ENV_KINDS: tuple[str, ...] = ("pose", "sapien")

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


GATE_IMAGE_KEYS: tuple[NestedKey, ...] = (keys.VIEW_HISTORY, ("next", *keys.VIEW_HISTORY), keys.MOTION_VIEW,
                                          ("next", *keys.MOTION_VIEW))
"""The images ``StillViewGate`` (``L`` per camera-step) and ``MotionCue`` keep from step to step: left out of every
stored rollout."""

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

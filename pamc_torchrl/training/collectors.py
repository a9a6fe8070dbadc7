"""Data collection backends for the training recipes: one process, several, or a Ray cluster.

All three are TorchRL collectors (``torchrl.collectors.Collector`` with its ``backend``):

* ``"single"``: one env in the training process (the default; the pose env is already
  batched over thousands of worlds).
* ``"multiprocess"``: ``num_workers`` env copies in local worker processes, batches
  concatenated synchronously.
* ``"ray"``: ``num_workers`` remote collectors on a Ray cluster (TorchRL's ``RayCollector``):
  a local cluster by default, or an existing one by ``ray_address`` (``"auto"`` or
  ``"ray://head:10001"``). Each worker asks Ray for ``ray_num_cpus`` CPUs and ``ray_num_gpus``
  GPUs, so SAPIEN workers can be placed on GPU nodes. Needs ``pip install -e .[distributed]``.

Each worker builds its own env from ``env_fn(worker_index)``, so every worker gets its own
seed.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

from torchrl.collectors import Collector
from torchrl.envs import EnvBase

__all__ = ["COLLECTOR_BACKENDS", "CollectorBackend", "SeededEnvFactory", "make_collector"]

COLLECTOR_BACKENDS: tuple[str, ...] = ("single", "multiprocess", "ray")
_has_ray = importlib.util.find_spec("ray") is not None


@dataclass
class CollectorBackend:
    """Where environment workers run.

    Attributes:
        backend: one of :data:`COLLECTOR_BACKENDS`.
        num_workers: env workers for ``multiprocess`` and ``ray`` (ignored by ``single``).
        ray_address: ``None`` starts a local Ray cluster; ``"auto"`` joins the cluster of
            this machine; ``"ray://host:10001"`` a remote one.
        ray_num_cpus: CPUs each Ray worker reserves.
        ray_num_gpus: GPUs each Ray worker reserves (e.g. 1 for a SAPIEN worker on a GPU node).
        ray_memory_gib: memory each Ray worker reserves.
    """

    backend: str = "single"
    num_workers: int = 2
    ray_address: str | None = None
    ray_num_cpus: float = 1.0
    ray_num_gpus: float = 0.0
    ray_memory_gib: float = 2.0

    def __post_init__(self) -> None:
        if self.backend not in COLLECTOR_BACKENDS:
            raise ValueError(f"collector backend={self.backend!r} is not known; valid: {list(COLLECTOR_BACKENDS)}")
        if self.num_workers < 1:
            raise ValueError(f"num_workers={self.num_workers} must be >= 1")


class SeededEnvFactory:
    """Picklable ``worker_index -> env`` factory: ``env_cls(seed=seed + worker_index, **kwargs)``.

    Worker processes and Ray actors import it by name, unlike a lambda or a function defined
    in a script or test module.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> env_fn = SeededEnvFactory(PoseTrackingEnv, seed=0, scenario="garden", num_envs=64)
        >>> env_fn(1).world.num_envs
        64
    """

    def __init__(self, env_cls: Callable[..., EnvBase], seed: int, **kwargs: Any) -> None:
        self.env_cls, self.seed, self.kwargs = env_cls, seed, kwargs

    def __call__(self, worker_index: int = 0) -> EnvBase:
        return self.env_cls(seed=self.seed + worker_index, **self.kwargs)


def make_collector(
    env_fn: Callable[[int], EnvBase],
    policy: Any,
    frames_per_batch: int,
    total_frames: int,
    backend: CollectorBackend | None = None,
    **collector_kwargs: Any,
) -> Collector:
    """A TorchRL collector over ``env_fn`` workers.

    Args:
        env_fn: ``worker_index -> env``; called in the worker (process or Ray actor).
        policy: the TensorDict policy (shipped to the workers; call
            ``collector.update_policy_weights_()`` after each optimiser step).
        frames_per_batch: env batch elements per yielded batch, over all workers.
        total_frames: stop after this many frames (``-1``: never).
        backend: where the workers run (default: one env in this process).
        **collector_kwargs: passed to :class:`~torchrl.collectors.Collector` (e.g. ``device``).

    Returns:
        The collector; iterate it for batches and ``shutdown()`` it at the end.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> from pamc_torchrl.modules import VirtualTracker
        >>> env_fn = SeededEnvFactory(PoseTrackingEnv, seed=0, scenario="garden", num_envs=64)
        >>> collector = make_collector(env_fn, VirtualTracker(), frames_per_batch=64 * 2 * 20,
        ...                            total_frames=-1, backend=CollectorBackend("multiprocess", 2))
    """
    backend = backend or CollectorBackend()
    if backend.backend == "single":
        return Collector(env_fn(0), policy, frames_per_batch=frames_per_batch, total_frames=total_frames,
                         **collector_kwargs)
    workers = [partial(env_fn, i) for i in range(backend.num_workers)]
    if backend.backend == "multiprocess":
        return Collector(workers, policy, backend="process", num_collectors=backend.num_workers, sync=True,
                         frames_per_batch=frames_per_batch, total_frames=total_frames, **collector_kwargs)
    if not _has_ray:
        raise ImportError("collector backend='ray' needs Ray: pip install -e '.[distributed]'")
    init = {"address": backend.ray_address} if backend.ray_address else {
        "num_cpus": max(int(backend.ray_num_cpus * backend.num_workers), 1),
        "include_dashboard": False,
        "_node_ip_address": "127.0.0.1",  # a local cluster listens on loopback only
    }
    remote = {"num_cpus": backend.ray_num_cpus, "num_gpus": backend.ray_num_gpus,
              "memory": int(backend.ray_memory_gib * 1024**3)}
    return Collector(workers, policy, backend="ray", num_collectors=backend.num_workers, sync=True,
                     frames_per_batch=frames_per_batch, total_frames=total_frames,
                     backend_options={"ray_init_config": init, "remote_configs": remote}, **collector_kwargs)

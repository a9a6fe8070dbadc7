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
seed. The training recipes choose the backend with ``collector.backend`` (see
:class:`~pamc_torchrl.training.config.CollectorSettings`) and build workers with
:class:`TrackingEnvFactory`.
"""

from __future__ import annotations

import importlib.util
import multiprocessing
import signal
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import torch.multiprocessing
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.envs import EnvBase
from torchrl.weight_update import SharedMemWeightSyncScheme

from pamc_torchrl.validation import check_choice, check_bool, check_float, check_int

__all__ = ["COLLECTOR_BACKENDS", "CollectorBackend", "SeededEnvFactory", "TrackingEnvFactory", "make_collector",
           "worlds_by_time"]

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
        sync: ``multiprocess`` and ``ray``: ``True`` waits for every worker and yields one batch
            of all of them (workers idle while the learner updates); ``False`` yields each
            worker's batch as it arrives while the workers go on collecting with the weights
            they have (TorchRL's ``MultiAsyncCollector``): rendering overlaps learning, and a
            batch is at most one update behind the learner's weights. ``single`` ignores it.
    """

    backend: str = "single"
    num_workers: int = 2
    ray_address: str | None = None
    ray_num_cpus: float = 1.0
    ray_num_gpus: float = 0.0
    ray_memory_gib: float = 2.0
    sync: bool = True

    def __post_init__(self) -> None:
        check_choice("collector.backend", self.backend, COLLECTOR_BACKENDS)
        check_int("collector.num_workers", self.num_workers, minimum=1)
        check_bool("collector.sync", self.sync)
        for name in ("ray_num_cpus", "ray_num_gpus", "ray_memory_gib"):
            check_float(f"collector.{name}", getattr(self, name), minimum=0.0)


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


class TrackingEnvFactory:
    """Picklable ``worker_index -> env`` for the training recipes.

    Builds ``make_tracking_env(make_base_env(kind, scenario, seed=seed + worker_index, ...),
    policy)``: the tracking env with the transforms ``policy`` needs (``InitTracker`` and its
    recurrent-state primers). In a worker it first sets torch's thread count, so that several
    workers on a few cores do not oversubscribe them.

    Args:
        kind: ``"pose"`` or ``"sapien"`` (:data:`~pamc_torchrl.evaluation.rollouts.ENV_KINDS`).
        scenario: map.
        policy: the collection policy (only its transform needs are read here).
        seed: worker 0's env seed.
        num_threads: torch threads in each worker (``None``: leave them).
        scenario_modules: modules (or ``.py`` files) that register the user's maps and kinds; a
            worker process imports them before it builds its env.
        **env_kwargs: ``num_envs``, ``num_cameras``, ``max_steps``, ``device`` and the env's
            own arguments (``resolution``, ``shader``, ...).

    Examples:
        >>> from pamc_torchrl.modules import VirtualTracker
        >>> env_fn = TrackingEnvFactory("pose", "garden", policy=VirtualTracker(), seed=0, num_envs=8,
        ...                             num_cameras=4, max_steps=100)
        >>> env_fn(1).batch_size
        torch.Size([8])
    """

    def __init__(self, kind: str, scenario: str, *, policy: Any, seed: int, num_threads: int | None = None,
                 scenario_modules: list[str] | tuple[str, ...] = (), **env_kwargs: Any) -> None:
        self.kind, self.scenario, self.policy, self.seed = kind, scenario, policy, int(seed)
        self.num_threads, self.env_kwargs = num_threads, env_kwargs
        self.scenario_modules = list(scenario_modules)

    def __call__(self, worker_index: int = 0) -> EnvBase:
        from pamc_torchrl.runtime import configure_cpu
        from pamc_torchrl.evaluation.rollouts import make_base_env, make_tracking_env
        from pamc_torchrl.world.maps import import_scenario_modules

        import_scenario_modules(self.scenario_modules)  # a fresh worker process has only the built-in maps
        if multiprocessing.parent_process() is not None:
            # A worker process: Ctrl-C in the terminal reaches the whole process group; only the
            # learner handles it (it saves a checkpoint and shuts the workers down).
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        configure_cpu(self.num_threads)
        base = make_base_env(self.kind, self.scenario, seed=self.seed + worker_index, **self.env_kwargs)
        return make_tracking_env(base, self.policy)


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
        frames_per_batch: env batch elements per yielded batch, over all workers (``sync=True``),
            or of one worker (``sync=False``: each yielded batch is one worker's).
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
        # With torch's default "file_descriptor" sharing, workers fail to map the policy's shared
        # weights on these machines ("unable to resize file ... Invalid argument"); named shared
        # memory files work. The setting is process-wide and only affects how tensors are sent.
        torch.multiprocessing.set_sharing_strategy("file_system")
        # Atomic: workers keep their own copy and take new weights at update_policy_weights_(),
        # never half of an optimiser step (TorchRL's default from 0.16).
        collector_kwargs.setdefault("weight_sync_schemes", {"policy": SharedMemWeightSyncScheme(atomic=True)})
        return Collector(workers, policy, backend="process", num_collectors=backend.num_workers, sync=backend.sync,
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
    return Collector(workers, policy, backend="ray", num_collectors=backend.num_workers, sync=backend.sync,
                     frames_per_batch=frames_per_batch, total_frames=total_frames,
                     backend_options={"ray_init_config": init, "remote_configs": remote}, **collector_kwargs)


def worlds_by_time(batch: TensorDictBase) -> TensorDictBase:
    """A collected batch as ``(worlds, time)``, whatever the backend.

    One env yields ``(B, T)``; several workers yield ``(workers, B, T)``. The losses, the
    statistics and the replay of the recipes all read ``(B, T)``, so the worker and world
    dimensions are merged (the time dimension stays last, as GAE needs).
    """
    if batch.ndim < 2:
        raise ValueError(f"a collected batch has a world and a time dimension, got batch_size={tuple(batch.shape)}")
    return batch.reshape(-1, batch.shape[-1]) if batch.ndim > 2 else batch

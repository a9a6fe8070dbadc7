"""Collector backends: one process, local worker processes, a local 2-worker Ray cluster."""

import pytest
import torch

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.training.collectors import CollectorBackend, SeededEnvFactory, make_collector

WORLDS, STEPS = 16, 10
pose_env = SeededEnvFactory(PoseTrackingEnv, seed=100, scenario="garden", num_envs=WORLDS, num_cameras=3)


def _collect(backend: CollectorBackend, batches: int = 2):
    workers = 1 if backend.backend == "single" else backend.num_workers
    collector = make_collector(pose_env, VirtualTracker(), frames_per_batch=WORLDS * STEPS * workers,
                               total_frames=WORLDS * STEPS * workers * batches, backend=backend)
    try:
        out = [batch for batch in collector]  # list() would call len(), which RayCollector lacks
    finally:
        collector.shutdown()
    return out


@pytest.mark.parametrize("backend", ["single", "multiprocess"])
def test_local_backends(backend):
    out = _collect(CollectorBackend(backend, num_workers=2))
    assert len(out) == 2
    workers = 1 if backend == "single" else 2
    assert out[0].numel() == WORLDS * STEPS * workers
    assert out[0]["next", keys.REWARD].shape[-2:] == (3, 1)
    if backend == "multiprocess":
        # each worker has its own seed: the two workers' targets differ
        pos = out[0]["next", keys.GT_TARGET_POSITION].reshape(2, -1, 3)
        assert not torch.equal(pos[0], pos[1])


def test_ray_local_cluster_two_workers():
    ray = pytest.importorskip("ray")
    try:
        out = _collect(CollectorBackend("ray", num_workers=2, ray_memory_gib=0.5))
        assert len(out) == 2
        assert out[0].numel() == WORLDS * STEPS * 2
        # the oracle tracks in the remote workers too
        assert out[-1]["next", keys.GT_IN_VIEW].float().mean() > 0.9
    finally:
        ray.shutdown()


def test_unknown_backend():
    with pytest.raises(ValueError, match="collector.backend='slurm' is not allowed: expected one of 'single', "
                                         "'multiprocess', 'ray'"):
        CollectorBackend("slurm")

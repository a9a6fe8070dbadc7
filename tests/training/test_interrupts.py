"""Ctrl-C and kill during training: the run saves its checkpoint, exits with the signal's status, resumes."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from pamc_torchrl.training.interrupts import GracefulStop

REPO = Path(__file__).resolve().parents[2]
NUM_ENVS, ROLLOUT_STEPS = 4, 5
FRAMES_PER_ITERATION = NUM_ENVS * ROLLOUT_STEPS


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_the_first_signal_is_a_request(signum, code):
    previous = signal.getsignal(signum)
    with GracefulStop() as stop:
        assert not stop.requested
        os.kill(os.getpid(), signum)
        assert stop.requested and stop.exit_code == code and stop.signal_name == signal.Signals(signum).name
    assert signal.getsignal(signum) is previous  # handlers restored on exit


def test_a_second_sigint_aborts():
    with pytest.raises(KeyboardInterrupt), GracefulStop():
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGINT)


def _train_pose(run: Path, total_frames: int, *extra: str) -> list[str]:
    return [sys.executable, str(REPO / "recipes" / "train_pose.py"), f"output_dir={run}", "progress=false",
            f"env.num_envs={NUM_ENVS}", "env.num_cameras=3", "env.max_steps=8", "model.embed_size=8",
            "model.hidden_size=8", "model.head_size=8", "model.num_points=2", f"collector.rollout_steps={ROLLOUT_STEPS}",
            f"collector.total_frames={total_frames}", "collector.max_wall_time_s=null", "eval.every_iters=0",
            "eval.episodes=2", "eval.max_steps=4", "eval.num_cameras=3", "checkpoint.every_iters=100000", *extra]


def _logged_iterations(run: Path) -> int:
    try:
        with open(run / "metrics.csv") as f:
            return max(0, sum(1 for _ in csv.reader(f)) - 1)
    except FileNotFoundError:
        return 0


def test_sigint_saves_the_checkpoint_and_the_run_resumes(tmp_path):
    run = tmp_path / "run"
    # A run far too long to finish; periodic checkpoints off: only the interrupt can save one.
    proc = subprocess.Popen(_train_pose(run, 10_000_000), cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    try:
        while _logged_iterations(run) < 2:  # the process is training: interrupt it
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no training iteration within 240 s"
            try:
                proc.wait(timeout=0.2)
            except subprocess.TimeoutExpired:
                pass
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert "SIGINT: stopping after this iteration: writing a checkpoint" in stderr
    saved = torch.load(run / "checkpoint.pt", weights_only=True)
    iterations = saved["state"]["iteration"]
    assert iterations >= 2 and iterations == _logged_iterations(run)  # nothing logged was lost
    assert f"saved {run / 'checkpoint.pt'} at iteration {iterations}" in stdout
    assert not list(run.glob(".*.tmp"))

    total = (iterations + 1) * FRAMES_PER_ITERATION
    done = subprocess.run(_train_pose(run, total, "resume=true"), cwd=REPO, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert torch.load(run / "checkpoint.pt", weights_only=True)["state"]["iteration"] == iterations + 1

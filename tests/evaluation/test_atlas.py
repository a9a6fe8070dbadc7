"""The failure atlas's records, pooling and plots, on a real pose-env rollout of the phase-1 system."""

from __future__ import annotations

import csv

import pytest
import torch

from pamc_torchrl.envs import PoseTrackingEnv
from pamc_torchrl.evaluation.atlas import (BIN_NAMES, FrameSampler, plot_factor_curves, plot_factor_histograms,
                                           plot_gap, summarize, world_records, write_records_csv)
from pamc_torchrl.evaluation.metrics import tracking_metrics
from pamc_torchrl.modules import VirtualTracker, make_phase1_policy
from pamc_torchrl.modules.switchers import RandomSwitcher
from pamc_torchrl.evaluation.rollouts import deterministic_rollout
from pamc_torchrl.world.factors import FACTORS


@pytest.fixture(scope="module")
def run():
    base = PoseTrackingEnv("office", num_envs=6, num_cameras=4, seed=3, early_termination=False, max_steps=60)
    side = VirtualTracker.from_env(base, out_keys=[("agents", "pose_action")])
    policy = make_phase1_policy(base, side, switcher=RandomSwitcher(4, mode="episode", seed=4))
    frames = FrameSampler(every=20, key=("agents", "pose"))
    rollout = deterministic_rollout(base, policy, 60, observe=frames)
    rig = base.config.rig
    records = world_records(rollout, base.world.state.layout, generator="office", fov_h_deg=rig.fov_h_deg,
                            fov_v_deg=rig.fov_v_deg, seed=3)
    return rollout, records, frames


def test_records_hold_the_paper_metrics_and_consistent_gate_counts(run):
    rollout, records, frames = run
    assert sorted(frames.frames) == [0, 20, 40]
    assert len(records) == 6 and {r["world"] for r in records} == set(range(6))
    per_world = tracking_metrics(rollout)["per_world"]
    assert [r["mean_error_deg"] for r in records] == pytest.approx(per_world["mean_error_deg"])
    truth = rollout["agents", "gt_visible"].squeeze(-1)
    label = rollout["agents", "switch_label"].squeeze(-1) > 0.5
    for b, r in enumerate(records):
        assert r["gate_seeing"] == int(truth[b].sum()) and r["gate_hidden"] == int((~truth[b]).sum())
        assert r["gate_hits"] == int((truth[b] & label[b]).sum())
        assert sum(r[f"seeing_{n}"] for n in BIN_NAMES) == r["gate_seeing"]  # every seeing camera-step has a bin
        assert all(r[f"hits_{n}"] <= r[f"seeing_{n}"] for n in BIN_NAMES)
        assert 0 <= r["few_seeing_share"] <= 1 and 0 <= r["few_seeing_longest"] <= 60
        assert set(FACTORS) <= set(r)
    # a camera truly seeing the person sees most of its body most of the time
    seeing = sum(r["seeing_>50%"] for r in records) / sum(r["gate_seeing"] for r in records)
    assert seeing > 0.5


def test_summary_pools_counts_and_plots_are_written(run, tmp_path):
    _, records, _ = run
    for r in records:
        r["pose_env_mean_error_deg"] = r["mean_error_deg"] / 2
    two = records[:3] + [dict(r, generator="car_park") for r in records[3:]]
    s = summarize(two)
    assert set(s) == {"office", "car_park", "all"}
    hits, seeing = sum(r["gate_hits"] for r in two), sum(r["gate_seeing"] for r in two)
    assert s["all"]["gate_recall"] == pytest.approx(hits / seeing)
    assert s["office"]["rendered_over_pose_env"] == pytest.approx(2.0)
    assert s["all"]["worst_world_error_deg"] == max(r["mean_error_deg"] for r in two)
    path = write_records_csv(two, tmp_path / "records.csv")
    rows = list(csv.DictReader(open(path)))
    assert len(rows) == 6 and float(rows[0]["mean_error_deg"]) == pytest.approx(two[0]["mean_error_deg"])
    for plot in (plot_factor_curves, plot_factor_histograms, plot_gap):
        out = plot(two, tmp_path / f"{plot.__name__}.png")
        assert out.stat().st_size > 10_000
    assert not list(tmp_path.glob("*.tmp*"))


def test_frame_sampler_refuses_a_bad_period():
    with pytest.raises(ValueError, match="every=0"):
        FrameSampler(0)

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.evaluation import TrackingMetrics, tracking_metrics, valid_step_mask


def _rollout(errors, in_view, done):
    B, T, N = in_view.shape
    nxt = TensorDict(
        {"agents": TensorDict({"gt_error": errors, "gt_in_view": in_view[..., None]}, batch_size=[B, T, N]),
         "done": done[..., None]},
        batch_size=[B, T],
    )
    return TensorDict({"next": nxt}, batch_size=[B, T])


def test_mean_error_and_success_rate_by_hand():
    # 1 world, 3 steps, 2 cameras
    errors = torch.tensor([[[[2.0, -4.0], [10.0, 0.0]], [[0.0, 0.0], [-6.0, 6.0]], [[1.0, 1.0], [30.0, 50.0]]]])
    in_view = torch.tensor([[[True, True], [True, False], [True, False]]])
    done = torch.tensor([[False, False, True]])
    m = tracking_metrics(_rollout(errors, in_view, done))
    cam0 = (3.0 + 0.0 + 1.0) / 3
    cam1 = (5.0 + 6.0 + 40.0) / 3
    assert m["per_camera"]["mean_error_deg"] == pytest.approx([cam0, cam1])
    assert m["mean_error_deg"] == pytest.approx((cam0 + cam1) / 2)
    assert m["per_camera"]["success_rate"] == pytest.approx([1.0, 1 / 3])
    assert m["success_rate"] == pytest.approx((1.0 + 1 / 3) / 2)
    assert m["camera_steps"] == 6


def test_steps_after_first_done_are_left_out():
    done = torch.tensor([[False, True, False, True], [False, False, False, False]])
    assert valid_step_mask(done).tolist() == [[True, True, False, False], [True, True, True, True]]
    errors = torch.zeros(2, 4, 1, 2)
    errors[0, 2:] = 100.0  # after the first done: ignored
    m = tracking_metrics(_rollout(errors, torch.ones(2, 4, 1, dtype=torch.bool), done))
    assert m["mean_error_deg"] == 0.0 and m["camera_steps"] == 6


def test_per_controller_split():
    acc = TrackingMetrics(num_cameras=2)
    nxt = _rollout(torch.tensor([[[[2.0, 2.0], [8.0, 8.0]]]]), torch.tensor([[[True, False]]]),
                   torch.tensor([[False]]))["next"]
    acc.update(nxt, controller=torch.tensor([[[1, 0]]]))
    out = acc.compute()
    assert out["per_controller"]["vision"]["mean_error_deg"] == 2.0
    assert out["per_controller"]["pose"]["mean_error_deg"] == 8.0
    assert out["per_controller"]["pose"]["success_rate"] == 0.0
    assert out["per_controller"]["pose"]["fraction_of_steps"] == 0.5


def test_wrong_camera_count_is_an_error():
    acc = TrackingMetrics(num_cameras=3)
    with pytest.raises(ValueError, match="2 cameras"):
        acc.update(_rollout(torch.zeros(1, 1, 2, 2), torch.ones(1, 1, 2, dtype=torch.bool),
                            torch.zeros(1, 1, dtype=torch.bool))["next"])


def test_blind_metrics_by_seeing_groups_blind_camera_steps_by_seeing_count():
    from pamc_torchrl.evaluation import blind_metrics_by_seeing

    # 1 world, 3 steps, 3 cameras; labels: step 0 one camera sees, step 1 two see, step 2 (after done) ignored
    errors = torch.tensor([[[[1.0, 1.0], [3.0, 5.0], [7.0, 7.0]],
                            [[2.0, 2.0], [4.0, 4.0], [9.0, 11.0]],
                            [[0.0, 0.0], [100.0, 100.0], [100.0, 100.0]]]])
    in_view = torch.tensor([[[True, True, False], [True, True, True], [True, False, False]]])
    done = torch.tensor([[False, True, False]])
    rollout = _rollout(errors, in_view, done)
    label = torch.tensor([[[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]]])[..., None]
    rollout.set(("agents", "switch_label"), label)
    out = blind_metrics_by_seeing(rollout)
    assert sorted(out) == [1, 2]
    assert out[1] == {"mean_error_deg": pytest.approx((4.0 + 7.0) / 2), "success_rate": 0.5, "camera_steps": 2}
    assert out[2] == {"mean_error_deg": pytest.approx(10.0), "success_rate": 1.0, "camera_steps": 1}


def test_per_world_figures_average_to_the_map_figures_and_skip_steps_after_done():
    errors = torch.zeros(2, 4, 2, 2)
    errors[0] = 4.0  # world 0: 4 deg everywhere ...
    errors[0, 3] = 100.0  # ... but its last step is after its first done
    errors[1, :, 1] = 6.0  # world 1: camera 0 on target, camera 1 6 deg off
    in_view = torch.ones(2, 4, 2, dtype=torch.bool)
    in_view[1, :2, 1] = False
    done = torch.tensor([[False, False, True, False], [False, False, False, False]])
    m = tracking_metrics(_rollout(errors, in_view, done))
    assert m["per_world"]["mean_error_deg"] == pytest.approx([4.0, 3.0])
    assert m["per_world"]["success_rate"] == pytest.approx([1.0, 0.75])


def test_paired_comparison_reads_per_world_differences():
    from pamc_torchrl.evaluation import paired_comparison

    a = [2.0, 3.0, 40.0, 2.5, 3.5, 30.0]
    better = [x - 0.5 for x in a]  # 0.5 lower on every world: a tight interval, although the worlds spread widely
    r = paired_comparison(a, better, resamples=2000, seed=1)
    assert r["mean_difference"] == pytest.approx(0.5) and r["low"] == pytest.approx(0.5) and r["high"] == pytest.approx(0.5)
    assert (r["b_lower"], r["b_higher"], r["worlds"]) == (6, 0, 6)
    mixed = paired_comparison(a, [2.5, 2.5, 30.0, 3.0, 3.0, 40.0], resamples=2000, seed=1)
    assert mixed["low"] < 0.0 < mixed["high"]  # one world each way by 10 deg: no evidence either way
    assert paired_comparison(a, better, resamples=500, seed=3) == paired_comparison(a, better, resamples=500, seed=3)
    with pytest.raises(ValueError, match="same worlds"):
        paired_comparison(a, a[:-1])
    with pytest.raises(ValueError, match="level"):
        paired_comparison(a, a, level=1.5)


def test_switcher_scores_split_hidden_steps_into_slivers_and_fully_hidden():
    from pamc_torchrl.evaluation.metrics import switcher_scores

    truth = torch.tensor([True, False, False, False, False, False])
    fraction = torch.tensor([0.3, 0.0, 0.0, 0.0004, 0.0009, 0.0006])  # 3 slivers: some pixels, below the label's
    said = torch.tensor([True, True, False, True, False, False])
    counted = torch.tensor([True, True, True, True, True, False])  # the last step does not count
    plain = switcher_scores(said, truth, counted)
    scores = switcher_scores(said, truth, counted, fraction)
    assert {k: float(v) for k, v in plain.items()} == {k: float(scores[k]) for k in plain}
    assert float(scores["switcher_specificity"]) == 0.5
    assert float(scores["switcher_specificity_fully_hidden"]) == 0.5  # steps 1, 2
    assert float(scores["switcher_sliver_seeing"]) == 0.5  # steps 3, 4
    assert float(scores["sliver_share"]) == 0.5
    assert torch.isnan(switcher_scores(said, truth, None, torch.zeros(6))["switcher_sliver_seeing"])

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

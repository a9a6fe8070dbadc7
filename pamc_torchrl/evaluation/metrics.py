"""The paper's metrics: Mean Error and Success Rate, per camera and averaged.

* Mean Error (degrees) = mean over cameras of the mean over steps of
  ``(|d_pitch| + |d_yaw|) / 2``.
* Success Rate = mean over cameras of the fraction of steps with the target inside the
  camera's field of view.

Every step of an episode counts. In a rollout without resets the steps after a world's
first ``done`` are not part of its episode and are left out.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from tensordict import TensorDictBase

from pamc_torchrl.envs import keys

__all__ = ["TrackingMetrics", "blind_metrics_by_seeing", "paired_comparison", "switcher_scores", "tracking_metrics",
           "valid_step_mask"]


def switcher_scores(said: torch.Tensor, truth: torch.Tensor, counted: torch.Tensor | None = None,
                    fraction: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
    """How well a switcher's answers match the ground-truth visibility (0-d tensors; NaN when a
    class has no counted element).

    The one definition the switcher's loss (batch figures) and the evaluations (per rollout) share.

    Args:
        said: bool, the switcher's "visible" answers (its probability above its threshold).
        truth: bool, ``gt_visible``, the same shape.
        counted: bool mask of the elements that count (``None``: all), broadcastable to ``said``.
        fraction: the person's visible mask fraction (``gt_visible_fraction``), the same shape; with it
            the hidden elements are split in two: *slivers*, on which some pixels of the person are in
            view but no more than the label's threshold (a partly occluded or a far, small person), and
            the fully hidden rest.

    Returns:
        ``switcher_accuracy``, ``switcher_recall`` (visible elements answered visible),
        ``switcher_specificity`` (hidden elements answered hidden) and ``visible_fraction``; with
        ``fraction`` also ``switcher_specificity_fully_hidden``, ``switcher_sliver_seeing`` (slivers
        answered visible) and ``sliver_share`` (the slivers' share of the hidden elements).

    Examples:
        >>> s = switcher_scores(torch.tensor([True, False, True, False]), torch.tensor([True, True, False, False]))
        >>> [round(float(v), 2) for v in s.values()]
        [0.5, 0.5, 0.5, 0.5]
    """
    said, truth = said.bool(), truth.bool()
    counted = torch.ones_like(said) if counted is None else counted.bool().expand_as(said)
    nan = torch.tensor(float("nan"), device=said.device)

    def share(hit: torch.Tensor, among: torch.Tensor) -> torch.Tensor:
        n = among.sum()
        return (hit & among).sum() / n if n > 0 else nan

    scores = {"switcher_accuracy": share(said == truth, counted),
              "switcher_recall": share(said, truth & counted),
              "switcher_specificity": share(~said, ~truth & counted),
              "visible_fraction": share(truth, counted)}
    if fraction is not None:
        sliver = ~truth & counted & (fraction.reshape(said.shape) > 0)
        scores.update(switcher_specificity_fully_hidden=share(~said, ~truth & counted & ~sliver),
                      switcher_sliver_seeing=share(said, sliver), sliver_share=share(sliver, ~truth & counted))
    return scores


def valid_step_mask(done: torch.Tensor) -> torch.Tensor:
    """``(B, T)`` mask of the steps up to and including each world's first ``done``.

    Args:
        done: ``(B, T)`` or ``(B, T, 1)`` bool, the ``("next", "done")`` entries of a rollout.
    """
    done = done.reshape(done.shape[0], done.shape[1]).long()
    before = torch.cumsum(done, dim=1) - done
    return before == 0


class TrackingMetrics:
    """Streaming accumulator of per-camera Mean Error and Success Rate.

    Call :meth:`update` with the ``"next"`` TensorDict of each step (or of a whole rollout)
    and :meth:`compute` at the end. Optional ``controller`` ids (``("agents", "controller")``,
    1 = vision side, 0 = pose controller) split the figures by which controller acted.

    Examples:
        >>> m = TrackingMetrics(num_cameras=4)
        >>> m.update(rollout["next"])  # doctest: +SKIP
        >>> m.compute()["mean_error_deg"]  # doctest: +SKIP
    """

    def __init__(self, num_cameras: int) -> None:
        self.num_cameras = num_cameras
        self.error_sum = torch.zeros(num_cameras, dtype=torch.float64)
        self.in_view_sum = torch.zeros(num_cameras, dtype=torch.float64)
        self.steps = torch.zeros(num_cameras, dtype=torch.float64)
        self.by_controller: dict[int, list[torch.Tensor]] = {}

    def update(self, next_td: TensorDictBase, valid: torch.Tensor | None = None,
               controller: torch.Tensor | None = None) -> None:
        """Adds steps.

        Args:
            next_td: a TensorDict with ``("agents", "gt_error")`` ``(..., N, 2)`` and
                ``("agents", "gt_in_view")`` ``(..., N, 1)``.
            valid: bool mask over the leading dims (``next_td.batch_size``); ``None``: all.
            controller: ``(..., N)`` ids of the acting controller per camera-step.
        """
        error = next_td.get(keys.GT_ERROR)
        n = error.shape[-2]
        if n != self.num_cameras:
            raise ValueError(f"gt_error has {n} cameras, the accumulator was made for {self.num_cameras}")
        step_error = error.abs().mean(-1).reshape(-1, n).double()  # (steps, N)
        in_view = next_td.get(keys.GT_IN_VIEW).reshape(-1, n).double()
        w = torch.ones(step_error.shape[0], dtype=torch.float64) if valid is None else valid.reshape(-1).double()
        self.error_sum += (step_error * w[:, None]).sum(0).cpu()
        self.in_view_sum += (in_view * w[:, None]).sum(0).cpu()
        self.steps += w.sum().cpu()
        if controller is not None:
            ctrl = controller.reshape(-1, n)
            for k in ctrl.unique().tolist():
                sel = (ctrl == k).double() * w[:, None]
                acc = self.by_controller.setdefault(int(k), [torch.zeros(n, dtype=torch.float64)] * 3)
                self.by_controller[int(k)] = [acc[0] + (step_error * sel).sum(0).cpu(),
                                              acc[1] + (in_view * sel).sum(0).cpu(), acc[2] + sel.sum(0).cpu()]

    def compute(self) -> dict[str, Any]:
        """Figures as plain Python numbers (JSON-ready)."""
        steps = self.steps.clamp_min(1)
        err = self.error_sum / steps
        sr = self.in_view_sum / steps
        out: dict[str, Any] = {
            "mean_error_deg": float(err.mean()),
            "success_rate": float(sr.mean()),
            "per_camera": {"mean_error_deg": err.tolist(), "success_rate": sr.tolist()},
            "camera_steps": int(self.steps.sum()),
        }
        if self.by_controller:
            names = {0: "pose", 1: "vision"}
            out["per_controller"] = {}
            for k, (e, v, c) in sorted(self.by_controller.items()):
                total = float(c.sum())
                out["per_controller"][names.get(k, str(k))] = {
                    "mean_error_deg": float(e.sum() / max(total, 1.0)),
                    "success_rate": float(v.sum() / max(total, 1.0)),
                    "fraction_of_steps": total / max(float(self.steps.sum()), 1.0),
                }
        return out


def tracking_metrics(rollout: TensorDictBase, controller_key: Any = keys.CONTROLLER) -> dict[str, Any]:
    """Mean Error and Success Rate of a ``(B, T)`` rollout from ``env.rollout`` or a collector.

    Steps after a world's first ``done`` are left out (a rollout that auto-resets counts
    every step, since each episode's steps are all valid).

    Args:
        rollout: TensorDict with batch ``(B, T)`` and a ``"next"`` entry.
        controller_key: where the acting controller ids are, if the policy wrote them.
    """
    if rollout.batch_dims != 2:
        raise ValueError(f"expected a rollout with batch dims (B, T), got batch_size={tuple(rollout.batch_size)}")
    nxt = rollout.get("next")
    valid = valid_step_mask(nxt.get("done"))
    gt_error = nxt.get(keys.GT_ERROR)
    metrics = TrackingMetrics(gt_error.shape[-2])
    metrics.update(nxt, valid, rollout.get(controller_key, None))
    out = metrics.compute()
    # per world (= per episode of an evaluation): what a paired comparison of two policies on the same worlds reads
    counted = valid[..., None].double()
    camera_steps = (valid.sum(-1).double() * gt_error.shape[-2]).clamp(min=1)
    error = (gt_error.abs().mean(-1).double() * counted).sum((-1, -2)) / camera_steps
    in_view = (nxt.get(keys.GT_IN_VIEW)[..., 0].double() * counted).sum((-1, -2)) / camera_steps
    out["per_world"] = {"mean_error_deg": error.tolist(), "success_rate": in_view.tolist()}
    return out


def paired_comparison(a: Sequence[float], b: Sequence[float], *, resamples: int = 10_000, seed: int = 0,
                      level: float = 0.9) -> dict[str, float]:
    """How much lower ``b`` is than ``a`` on the same worlds (e.g. ``per_world`` Mean Errors of two policies).

    A map's Mean Error is heavy-tailed across worlds (one world where the person is lost for hundreds of
    steps moves a 30-world mean by a degree), but two policies on the *same* worlds share most of that
    spread; the per-world differences are what a choice between them should read.

    Args:
        a, b: one figure per world, same worlds in the same order.
        resamples: bootstrap resamples of the worlds.
        seed: the bootstrap's generator seed.
        level: coverage of the interval.

    Returns:
        ``mean_difference`` (mean of ``a - b``: positive when ``b`` is lower), ``low`` / ``high`` (the
        bootstrap percentile interval of it), ``b_lower`` / ``b_higher`` (worlds where ``b`` is lower /
        higher) and ``worlds``.

    Examples:
        >>> r = paired_comparison([3.0, 5.0, 40.0, 2.0], [2.5, 4.0, 39.0, 2.2])
        >>> round(r["mean_difference"], 3), r["b_lower"], r["b_higher"]
        (0.575, 3, 1)
    """
    if len(a) != len(b) or len(a) == 0:
        raise ValueError(f"need one figure per world for both, the same worlds: got {len(a)} and {len(b)}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level={level} must be in (0, 1)")
    difference = torch.tensor(a, dtype=torch.float64) - torch.tensor(b, dtype=torch.float64)
    generator = torch.Generator().manual_seed(seed)
    picks = torch.randint(0, len(difference), (int(resamples), len(difference)), generator=generator)
    means = difference[picks].mean(-1)
    tail = (1.0 - level) / 2.0
    low, high = torch.quantile(means, torch.tensor([tail, 1.0 - tail], dtype=torch.float64)).tolist()
    return {"mean_difference": float(difference.mean()), "low": low, "high": high,
            "b_lower": int((difference > 0).sum()), "b_higher": int((difference < 0).sum()), "worlds": len(difference)}


def blind_metrics_by_seeing(rollout: TensorDictBase, label_key: Any = keys.SWITCH_LABEL) -> dict[int, dict[str, Any]]:
    """Mean Error and Success Rate of the blind cameras, by how many cameras of the world see.

    A camera-step is blind when its switcher label is 0; it is grouped by the number of cameras
    of its world that have label 1 at that step. With one seeing camera only the ground plane
    and the zoom fix the target's depth along that camera's ray, so these groups separate what the pose
    controller can know from what it does with it. Figures pool the group's camera-steps
    (like ``per_controller`` of :func:`tracking_metrics`); steps after a world's first ``done``
    are left out.

    Args:
        rollout: ``(B, T)`` rollout with ``label_key`` ``(B, T, N, 1)`` and the ground truth.
        label_key: where the labels fed to the pose controller are.

    Returns:
        ``{seeing_count: {"mean_error_deg", "success_rate", "camera_steps"}}``, ascending.
    """
    nxt = rollout.get("next")
    valid = valid_step_mask(nxt.get("done"))
    seeing = rollout.get(label_key)[..., 0] > 0.5  # (B, T, N)
    error = nxt.get(keys.GT_ERROR).abs().mean(-1).double()
    in_view = nxt.get(keys.GT_IN_VIEW)[..., 0].double()
    blind = ~seeing & valid[..., None]
    count = seeing.sum(-1, keepdim=True).expand_as(seeing)
    out = {}
    for k in count[blind].unique().tolist():
        sel = blind & (count == k)
        n = int(sel.sum())
        out[int(k)] = {"mean_error_deg": float(error[sel].mean()), "success_rate": float(in_view[sel].mean()),
                       "camera_steps": n}
    return out

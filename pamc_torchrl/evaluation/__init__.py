"""Evaluation: the paper's Mean Error and Success Rate."""

from pamc_torchrl.evaluation.metrics import TrackingMetrics, tracking_metrics, valid_step_mask

__all__ = ["TrackingMetrics", "tracking_metrics", "valid_step_mask"]

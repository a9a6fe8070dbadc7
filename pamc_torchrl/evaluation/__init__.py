"""Evaluation: the paper's Mean Error and Success Rate."""

from pamc_torchrl.evaluation.metrics import (
    TrackingMetrics,
    blind_metrics_by_seeing,
    paired_comparison,
    switcher_scores,
    tracking_metrics,
    valid_step_mask,
)

__all__ = ["TrackingMetrics", "blind_metrics_by_seeing", "paired_comparison", "switcher_scores", "tracking_metrics",
           "valid_step_mask"]

from pamc_torchrl.evaluation.tables import TableRow, results_markdown, write_results  # noqa: E402

__all__ += ["TableRow", "results_markdown", "write_results"]

"""Evaluation: the paper's Mean Error and Success Rate, the validation protocol, and the runners that roll a policy out and score it."""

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

from pamc_torchrl.evaluation.rollouts import (  # noqa: E402
    IMAGE_KEYS,
    deterministic_rollout,
    make_base_env,
    make_tracking_env,
    rollout_without,
)
from pamc_torchrl.evaluation.runners import (  # noqa: E402
    evaluate_gated_system,
    evaluate_two_stage,
    evaluate_vision_system,
    switcher_accuracy,
)

__all__ += ["IMAGE_KEYS", "deterministic_rollout", "make_base_env", "make_tracking_env", "rollout_without",
            "evaluate_gated_system", "evaluate_two_stage", "evaluate_vision_system", "switcher_accuracy"]

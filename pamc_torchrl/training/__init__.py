"""Reusable parts of the training recipes: settings, checkpoints and system files, logs, plots (the evaluation runs: :mod:`pamc_torchrl.evaluation`)."""

from pamc_torchrl.training.checkpoint import (
    POSE_CONTROLLER_KIND,
    CheckpointError,
    TrainingState,
    check_model_config,
    export_pose_controller,
    load_checkpoint,
    load_pose_controller,
    resume_training,
    save_checkpoint,
    save_training_checkpoint,
)
from pamc_torchrl.training.config import EvaluateConfig, TrainPoseConfig, evaluate_config, train_pose_config
from pamc_torchrl.training.csvlog import CsvLogger, read_csv_log
from pamc_torchrl.training.rollouts import batch_statistics

__all__ = [
    "CheckpointError", "TrainingState", "check_model_config", "load_checkpoint", "save_checkpoint",
    "EvaluateConfig", "TrainPoseConfig", "evaluate_config", "train_pose_config",
    "CsvLogger", "read_csv_log",
    "POSE_CONTROLLER_KIND", "export_pose_controller", "load_pose_controller", "resume_training",
    "save_training_checkpoint",
    "batch_statistics",
]

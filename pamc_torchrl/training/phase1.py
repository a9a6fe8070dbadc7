"""Phase-1 artefacts, re-exported: the pose controller's files live in
:mod:`pamc_torchrl.training.checkpoint` with every other checkpoint function.

* :func:`save_training_checkpoint` / :func:`resume_training`: the full state of a run
  (model, optimiser, counters, generators, settings) in ``<output_dir>/checkpoint.pt``.
* :func:`export_pose_controller`: the slim file shipped in the repository
  (``checkpoints/pose_controller.pt``: weights, architecture, the training settings and a
  summary, no optimiser).
* :func:`load_pose_controller`: rebuilds a :class:`~pamc_torchrl.modules.pose.PoseController`
  from either kind of file, with the architecture stored in it.
"""

from pamc_torchrl.training.checkpoint import (
    POSE_CONTROLLER_KIND,
    export_pose_controller,
    load_pose_controller,
    resume_training,
    save_training_checkpoint,
)

__all__ = ["POSE_CONTROLLER_KIND", "save_training_checkpoint", "resume_training", "export_pose_controller",
           "load_pose_controller"]

"""Every TensorDict key of the project, defined once.

The camera group follows TorchRL's ``MarlGroupMapType.ALL_IN_ONE_GROUP`` convention: one
group named ``"agents"`` whose sub-TensorDict has shape ``(*batch, N)``; the agents are
``camera_0 .. camera_{N-1}``.

Keys under ``gt_*`` are privileged ground truth for rewards, labels, metrics and the
virtual tracker. A learned policy must never read them.
"""

from __future__ import annotations

GROUP = "agents"

# Observations
PIXELS = (GROUP, "pixels")
"""uint8 ``(*batch, N, H, W, 3)`` camera images (SAPIEN env only): TorchRL's pixel convention, so
``ToTensorImage(in_keys=[PIXELS])`` gives float ``(*batch, N, 3, H, W)`` in ``[0, 1]`` and TorchRL's other image
transforms (``Resize``, ``GrayScale``, ...) apply after it. The models permute to channels-first inside."""
CROP = (GROUP, "crop")
"""uint8 ``(*batch, N, H, W, 3)`` (as ``PIXELS``): the centre of each camera's view at ``crop_zoom`` times the pixels
(SAPIEN env with ``crop_zoom`` only; :class:`~pamc_torchrl.modules.switchers.CropSwitcher` reads it)."""
POSE = (GROUP, "pose")
"""float ``(*batch, N, 6)``: ``x_m, y_m, z_m, pitch_deg, yaw_deg, zoom`` (see ``POSE_FIELDS``)."""

# Action / reward / done
ACTION = (GROUP, "action")
"""int64 ``(*batch, N)`` ids ``0..10`` (see ``ACTION_NAMES``)."""
REWARD = (GROUP, "reward")
"""float ``(*batch, N, 1)``."""
DONE = "done"
TERMINATED = "terminated"
TRUNCATED = "truncated"
GROUP_DONE = (GROUP, "done")
GROUP_TERMINATED = (GROUP, "terminated")
GROUP_TRUNCATED = (GROUP, "truncated")

# Privileged ground truth (never fed to a learned policy)
GT_VISIBLE = (GROUP, "gt_visible")
"""bool ``(*batch, N, 1)``: the target's unoccluded mask covers > 0.1 % of the image."""
GT_IN_VIEW = (GROUP, "gt_in_view")
"""bool ``(*batch, N, 1)``: the target (its aim point) is inside the field of view."""
GT_ERROR = (GROUP, "gt_error")
"""float ``(*batch, N, 2)``: signed pitch and yaw error ``target - camera`` in degrees."""
GT_DISTANCE = (GROUP, "gt_distance")
"""float ``(*batch, N, 1)``: camera to target distance in metres."""
GT_EXPECTED_ZOOM = (GROUP, "gt_expected_zoom")
"""float ``(*batch, N, 1)``: the zoom scale the reward asks for."""
GT_VISIBLE_FRACTION = (GROUP, "gt_visible_fraction")
"""float ``(*batch, N, 1)``: fraction of the image covered by the visible target."""
GT_MASK = (GROUP, "gt_mask")
"""bool ``(*batch, N, H, W)``: the target's visible pixels in each camera's image (SAPIEN with ``target_mask``)."""
GT_TARGET_POSITION = "gt_target_position"
"""float ``(*batch, 3)``: the target's feet position in metres."""
GT_TARGET_VELOCITY = "gt_target_velocity"
"""float ``(*batch, 3)`` in metres per second."""

# Written by policies (see ``modules/policy.py``)
CONTROLLER = (GROUP, "controller")
"""int64 ``(*batch, N)``: which controller acted, 1 = vision side, 0 = pose controller."""
SWITCH_LABEL = (GROUP, "switch_label")
"""float ``(*batch, N, 1)``: the switcher's label g fed to the pose controller (1 = sees)."""
SWITCH_PROB = (GROUP, "switch_prob")
"""float ``(*batch, N, 1)``: the learned switcher's probability that the target is visible."""
LOGITS = (GROUP, "logits")
SAMPLE_LOG_PROB = (GROUP, "action_log_prob")
"""float ``(*batch, N)``: log-probability of the executed action under the acting controller."""
STATE_VALUE = (GROUP, "state_value")
"""float ``(*batch, N, 1)``."""
POSE_LOGITS = (GROUP, "pose_logits")
VISION_LOGITS = (GROUP, "vision_logits")
VISION_FEATURES = (GROUP, "vision_features")
"""float ``(*batch, N, F)``: psi, the vision controller's features the switcher reads."""

IS_INIT = "is_init"

# Written by the phase-1 modules (``modules/pose.py``, ``modules/policy.py``) and the gated loss
POSE_ACTION = (GROUP, "pose_action")
"""int64 ``(*batch, N)``: the pose controller's proposal ``a_i^p`` for every camera."""
POSE_LOG_PROB = (GROUP, "pose_action_log_prob")
"""float ``(*batch, N)``: log-probability of ``POSE_ACTION`` under the pose controller."""
POSE_STATE_VALUE = (GROUP, "pose_state_value")
"""float ``(*batch, N, 1)``: the pose controller's value head."""
VISION_ACTION = (GROUP, "vision_action")
"""int64 ``(*batch, N)``: the vision side's proposal ``a_i^v`` (VirtualTracker in phase 1)."""
VISION_LOG_PROB = (GROUP, "vision_action_log_prob")
"""float ``(*batch, N)``: log-probability of ``VISION_ACTION`` (0 for a deterministic vision side)."""
FALSE_SEEING_STATE = (GROUP, "false_seeing_state")
"""float ``(*batch, N, 3)``: the per-camera state of ``modules/switchers/labels.py``'s ``FalseSeeingSwitcher``
(in a false "seeing" episode, saw the target at the last step, the episode's per-step end probability)."""
VIEW_HISTORY = (GROUP, "view_history")
"""uint8 ``(*batch, N, L, H, W, 3)``: the last ``L`` images of every camera, newest first, kept by
``modules/switchers/gates/still_view.py``'s ``StillViewGate``."""
VIEW_HISTORY_STEPS = (GROUP, "view_history_steps")
"""float ``(*batch, N, 1)``: how many of ``VIEW_HISTORY``'s images are from this episode."""
SEEING_RUN = (GROUP, "seeing_run")
"""float ``(*batch, N, 1)``: consecutive steps each camera's switcher has said "seeing", kept by
``modules/switchers/gates/onset.py``'s ``OnsetGate``."""
LAST_SEEING = (GROUP, "last_seeing")
"""float ``(*batch, N, 1)``: each camera's label at the last step, kept by
``modules/switchers/gates/hysteresis.py``'s ``HysteresisGate``."""
MOTION_VIEW = (GROUP, "motion_view")
"""uint8 ``(*batch, N, H, W, 3)``: every camera's image at the last step, kept by ``modules/motion_cue.py``'s
``MotionCue``."""
MOTION_POSE = (GROUP, "motion_pose")
"""float ``(*batch, N, 6)``: every camera's pose at the last step (NaN at an episode start), kept by ``MotionCue``."""
MOTION_CUE = (GROUP, "motion_cue")
"""float ``(*batch, N, 1)``: 1 where a camera that did not move since the last step sees pixels change
(``MotionCue``)."""
MOTION_DIRECTION = (GROUP, "motion_direction")
"""float ``(*batch, N, 3)``: the unit world direction from a cued camera to the centre of its changed pixels (zeros
where there is no cue)."""
TARGET_MEMORY = "target_memory"
"""float ``(*batch, 9)``: the per-world state of ``modules/memory.py``'s ``LastSeenMemory`` (last target
estimate, its velocity, steps since seen, valid, start prior; ``memory.MEMORY_FIELDS``)."""
ADVANTAGE = (GROUP, "advantage")
"""float ``(*batch, N, 1)``: GAE advantage written by the gated A2C loss's value estimator."""
VALUE_TARGET = (GROUP, "value_target")
"""float ``(*batch, N, 1)``: GAE return target written by the value estimator."""
LOSS_MASK = (GROUP, "loss_mask")
"""bool ``(*batch, N, 1)``: camera-steps that count in the gated loss (driven by the trained controller)."""

# Written by the phase-2 modules (``modules/vision.py``, ``modules/switchers/``) and losses
VISION_STATE_VALUE = (GROUP, "vision_state_value")
"""float ``(*batch, N, 1)``: the vision controller's value head."""
VISION_HIDDEN = (GROUP, "vision_hidden")
"""float ``(*batch, N, H)``: the vision controller's LSTM hidden state at the input of a step."""
VISION_CELL = (GROUP, "vision_cell")
"""float ``(*batch, N, H)``: the vision controller's LSTM cell state at the input of a step."""
SWITCH_LOGIT = (GROUP, "switch_logit")
"""float ``(*batch, N, 1)``: the learned switcher's logit of "target visible"."""
SWITCH_SAMPLE_WEIGHT = (GROUP, "switch_sample_weight")
"""float ``(*batch, N, 1)``: a camera-step's weight within its class in the switcher's BCE
(:class:`~pamc_torchrl.objectives.SwitcherLoss`; absent: 1)."""
ORACLE_ACTION = (GROUP, "oracle_action")
"""int64 ``(*batch, N)``: the VirtualTracker's action, the imitation (DAgger) label. Privileged."""
REFERENCE_LOGITS = (GROUP, "reference_logits")
"""float ``(*batch, N, A)``: a frozen reference policy's logits, read by
:class:`~pamc_torchrl.objectives.ReferencePolicyLoss` when it has no reference network of its own."""

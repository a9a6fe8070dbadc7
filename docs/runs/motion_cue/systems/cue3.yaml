# Release 0.12's system (checkpoints/system.yaml) with its memory fed by a motion cue (docs/runs/motion_cue).
description: "release 0.12's system; a still camera whose view changed on >= 3 pixels gives the memory its estimate (MotionCue)"
vision: ../../../../checkpoints/vision_controller.pt
pose: ../../../../checkpoints/pose_controller.pt
switcher:
  file: ../../../../checkpoints/switcher.pt
  threshold: null
  exposure: {target_mean: 120, max_gain: 8}
gates:
  still_view: {max_changed_share: 0.0, lags: [1, 2, 3, 4, 5, 6, 7, 8], delta: 8.0}
memory:
  start_at_aim: true
  after_horizon: search
  search_amplitude_deg: 0
  search_period_steps: 20
  motion_cue_pixels: 3               # MotionCue (docs/runs/motion_cue)

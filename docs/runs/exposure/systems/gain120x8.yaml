# Release 0.11's system (checkpoints/system.yaml), its switcher reading dim views brightened (ExposedSwitcher).
description: "release 0.11's system; the switcher reads each view brightened toward a mean luminance of 120 (gain <= 8)"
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

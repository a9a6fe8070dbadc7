# Release 0.12's system (checkpoints/system.yaml); the search after the memory's horizon holds the last estimate at
# 0.75 times the zoom the reward expects at its distance, instead of the widest view (docs/runs/search_zoom).
description: "release 0.12's system; the search zooms to 0.75 x the expected zoom"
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
  search_zoom_scale: 0.75

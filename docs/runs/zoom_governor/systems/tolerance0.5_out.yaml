# Release 0.12's system (checkpoints/system.yaml) with the ZoomGovernor after the switch (docs/runs/zoom_governor).
description: "release 0.12's system; ZoomGovernor at 0.5, a lone seeing camera only zoomed out"
vision: ../../../../checkpoints/vision_controller.pt
pose: ../../../../checkpoints/pose_controller.pt
switcher:
  file: ../../../../checkpoints/switcher.pt
  threshold: null
  exposure: {target_mean: 120, max_gain: 8}
vision_zoom: {tolerance: 0.5, one_camera_zoom_in: false}   # ZoomGovernor; a lone seeing camera only zooms out
gates:
  still_view: {max_changed_share: 0.0, lags: [1, 2, 3, 4, 5, 6, 7, 8], delta: 8.0}
memory:
  start_at_aim: true
  after_horizon: search
  search_amplitude_deg: 0
  search_period_steps: 20

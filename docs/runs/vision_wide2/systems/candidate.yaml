# Release 0.12's system (checkpoints/system.yaml) with the second round's vision controller (docs/runs/vision_wide2).
# The weight is the run's final.pt under runs/ (not kept: weights live only under checkpoints/); its command is in
# the README beside this folder.
description: "release 0.12's system; the vision controller after a second round of wide DAgger"
vision: ../../../../runs/vision_wide2/stages/00_dagger_wide/final.pt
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

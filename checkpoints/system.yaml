# The shipped system ("Ours"): its parts and their settings. `from pamc_torchrl import load_system`, then
# `load_system("checkpoints/system.yaml", env)` builds it; recipes/evaluate.py policy=ours, make demo and make table
# run this file (evaluate.py system=YOUR_FILE runs yours). Schema: pamc_torchrl/training/system.py.
# Paths are relative to this file's folder. Each weight's command, budget and choice: its own .yaml beside it.
description: "release 0.15's system (0.14's parts, motion cue and track prior; the memory reads a seeing camera's zoom as how far the person is at least, not how far they are: a least range; docs/runs/min_range)"
vision: vision_controller.pt        # the vision controller (head=own) and the switcher it was trained with
pose: pose_controller.pt            # the phase-1 pose controller, frozen
switcher:
  # EnsembleSwitcher(reduce=min) of two MaskSwitchers (member 0: members/mask_switcher.pt; switcher.yaml)
  file: switcher.pt                 # or `own`: the vision file's switcher; or members: [a.pt, b.pt] with combine: min
  threshold: null                   # null: the threshold stored in the file
  exposure:                         # ExposedSwitcher: the switcher reads each view brightened to this mean luminance (since 0.12)
    target_mean: 120                # views brighter than this are read as rendered (docs/runs/exposure/README.md)
    max_gain: 8                     # the darkest views gain at most 8x
gates:                              # after the switcher, in this order; null: off
  still_view:                       # StillViewGate: a camera whose view is one of its last 8 is blind (since release 0.5)
    max_changed_share: 0.0          # still: no pixel changed (docs/runs/families/temporal/README.md)
    lags: [1, 2, 3, 4, 5, 6, 7, 8]  # rig cycles of 4 and 6 steps too (docs/runs/families/long_occlusion/README.md)
    delta: 8.0                      # a pixel changed: a channel moved by more than this (of 255)
  onset: null                       # {steps: N}: OnsetGate (not shipped)
  consensus: null                   # {threshold_deg: D}: ConsensusGate (not shipped)
memory:                             # LastSeenMemory on the pose side (docs/runs/families/memory/README.md); null: off
  start_at_aim: true
  after_horizon: search             # pose | vision | search: who drives once nobody has seen the person for its horizon
  search_amplitude_deg: 0           # search: hold the last estimate at the widest zoom (> 0: scan +- this; measured worse)
  search_period_steps: 20           # search: steps of one scan to and fro (with an amplitude)
  motion_cue_pixels: 3              # MotionCue: nobody called seeing, a still camera with >= 3 changed pixels gives the estimate (since 0.13; docs/runs/motion_cue)
  track_prior_weight: 0.3           # the estimate from the seeing cameras weighs the point the memory expected (since 0.14; docs/runs/track_prior)
  zoom_is_minimum_range: true       # a seeing camera's zoom says how far the person is at least: it lags a far person (since 0.15; docs/runs/min_range)

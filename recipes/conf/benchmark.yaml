# Throughput benchmark: `python recipes/benchmark.py` (hydra overrides, e.g. `pose.num_envs=[64,4096]`).
suites: [pose, sapien, collectors]   # which parts to run (also: phase2, the training loop, ~6 min; crop, ~2 min)
repeats: 5               # timed runs per row; the table reports the median
threads: 2               # torch intra-op threads (the CI machine has 2 cores)
keep_heap: true          # pamc_torchrl.runtime.keep_heap: freed memory stays in the process (no page faults)
output: docs/benchmark.json
scenario_modules: []     # modules (or .py files) that register your maps (pose.scenario=...)
pose:
  scenario: random_room
  num_cameras: 4
  num_envs: [1, 64, 1024, 4096]
  steps: 100             # env steps per timed run
  compile_geometry: [false, true]   # PoseTrackingEnv(compile_geometry=...): eager baseline, then torch.compile'd geometry
sapien:
  scenarios: [random_room, garden, urban_city]
  resolutions: [80, 160]
  shadows: [false, true]
  steps: 100
collectors:
  kinds: [pose, sapien]
  batches: 5             # timed batches per run
  pose_num_envs: 1024    # worlds per worker
  sapien_num_envs: 4
  rollout_steps: 20
phase2:                  # recipes/bench_phase2.py: short train_vision.py DAgger runs, baseline first
  variants: [baseline, fast_compute, async]
  iterations: 16         # batches per run (4 worlds x 20 steps each)
  warmup: 4              # first batches not timed
  num_envs: 4
  rollout_steps: 20
  updates_per_iteration: 4
  resolution: [80, 80]
  num_threads: 1
crop:                    # recipes/bench_crop.py: the full system without / with the crop switcher
  scenario: families
  num_envs: 4
  steps: 60
  crop_zoom: 2.0
phase2_repeats: 3        # runs per variant (null: repeats)
hydra:
  run:
    dir: outputs/benchmark/${now:%Y-%m-%d_%H-%M-%S}

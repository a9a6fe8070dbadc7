# `make demo`: the shipped system on the held-out garden map, one episode, SAPIEN-rendered.
# Schema and field docs: recipes/demo.py (DemoConfig).
system: auto            # auto | full | phase1 | oracle (auto: the best one whose checkpoints exist)
scenario: garden
num_cameras: 4
resolution: 80          # images are resolution x resolution (authors: 80x80)
max_steps: 500          # one full episode
seed: 0
shader: minimal         # minimal (fast on a CPU) | default
system_file: checkpoints/system.yaml   # the full system's parts and settings (pamc_torchrl.load_system)
vision_checkpoint: null  # a vision-system file in place of the system file's (its switcher kept when it can run beside it, else its own)
switcher_checkpoint: null   # a switcher file in place of the system file's; own: the vision file's own
pose_checkpoint: null    # the pose controller in place of the system file's (full, phase1)
output_dir: outputs/demo/${now:%Y-%m-%d_%H-%M-%S}
record: true            # demo_<map>.rrd (rerun)
video: true             # demo_<map>.mp4
video_fps: 10.0         # a step is 0.2 s: 10 fps plays at twice real time
num_threads: 2
scenario_modules: []     # modules (or .py files) that register your maps

hydra:
  run:
    dir: ${output_dir}
  output_subdir: .hydra
  job:
    chdir: false

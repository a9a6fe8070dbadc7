# Phase 2: vision controller + learned switcher on SapienTrackingEnv, pose controller frozen
# (recipes/train_vision.py). Schema and field docs: pamc_torchrl/training/vision_config.py.
# schedule=full runs the whole curriculum of recipes/conf/schedule/full.yaml (stages of these settings).
defaults:
  - schedule: none
  - _self_

seed: 0
output_dir: runs/train_vision
resume: false
device: cpu
num_threads: 1          # the machine is shared; SAPIEN's software renderer uses the other core
progress: true
scenario_modules: []     # modules (or .py files) that register your maps (imported here and in every worker)
pose_checkpoint: checkpoints/pose_controller.pt   # shipped phase-1 model, loaded and frozen
init_checkpoint: null   # warm start from a vision-system file where names/shapes fit (ablations: the shipped controller)

env:
  scenario: random_room
  num_envs: 4           # worlds per process (one SAPIEN scene each)
  num_cameras: 4
  max_steps: 500
  resolution: [80, 80]  # authors
  shader: minimal
  shadows: false
  early_termination: null   # null: the map's default (random_room ends episodes once < 2 cameras track)
  aim_kick_probability: 0.0  # per camera-step chance of a disturbance turning the camera away (0 = off)
  aim_kick_deg: [30.0, 90.0] # the kick's yaw turn, uniform, random sign

model:                  # VisionController (authors: conv 32-32-64-64 with max-pool, LSTM 256)
  image_size: [80, 80]
  channels: [32, 32, 64, 64]
  kernel_sizes: [5, 3, 3, 3]
  strides: [2, 1, 1, 1]  # stride-2 first conv: 80x80 affordable on 2 CPU cores
  pools: [2, 2, 2, 1]
  feature_size: 256
  hidden_size: 256
  head: own             # own | mv | sv_p: the paper's controller, or a Table-1 ablation (no switcher, vision on every camera)

switcher:
  hidden_sizes: [256, 256]   # authors: MLP 256-256-2 (one logit here)
  threshold: 0.5
  detach_features: false     # the BCE also shapes the vision encoder

switcher_loss:
  coeff: 1.0
  class_weighting: balanced  # or fixed (positive_weight / negative_weight)
  positive_weight: 1.0
  negative_weight: 1.0

dagger:                 # imitation warm start from the VirtualTracker (not in the paper)
  frames: 0             # world-steps of DAgger before A2C; 0 = the paper's A2C only
  beta_start: 1.0
  beta_end: 0.0
  only_visible: null    # null: true for head=own (hidden steps go to the pose side), false for mv / sv_p
  replay_batches: 32
  updates_per_iteration: 4
  coeff: 1.0
  lr: 3.0e-4
  class_weighting: none # or balanced: inverse label frequency (the oracle mostly says "keep still")
  photometric: 0.0      # > 0: brightness / contrast / colour / noise / blur augmentation of the views at this strength, one draw per camera sequence

a2c:                    # the A2C part (after dagger.frames; not in the paper): critic warm-up, then joint updates
  critic_warmup_frames: 0    # world-steps of value-head-only updates first (CNN, LSTM, action head, switcher frozen)
  critic_warmup_lr: 1.0e-3   # Adam's learning rate during the warm-up
  regularizer: none     # none | kl (KL(start || current), ReferencePolicyLoss) | imitation (DAgger's ImitationLoss) beside A2C
  regularizer_coeff: 1.0     # its weight at the first joint update
  regularizer_decay: linear  # linear (0 at regularizer_decay_frames) | exponential (halved every regularizer_decay_frames) | constant
  regularizer_decay_frames: 20000

loss:
  gamma: 0.95           # authors
  lmbda: 1.0
  entropy_coeff: 0.001  # authors
  critic_coeff: 0.5
  normalize_advantage: true
  loss_critic_type: l2

optim:
  lr: 1.0e-4            # authors
  lr_final_fraction: 1.0
  max_grad_norm: 50.0   # authors
  eps: 1.0e-5

collector:
  rollout_steps: 20     # authors
  total_frames: 200000  # world-steps (x num_cameras camera-steps)
  max_wall_time_s: null
  backend: multiprocess # single | multiprocess | ray (pamc_torchrl/training/collectors.py)
  num_workers: 1        # multiprocess / ray: SAPIEN workers, each rendering env.num_envs worlds
  worker_threads: 1     # torch threads per worker process
  ray_address: null     # null: start a local Ray cluster; "auto" or "ray://head:10001": join one
  ray_num_cpus: 1.0     # per Ray worker
  ray_num_gpus: 0.0     # per Ray worker: 1 puts each SAPIEN worker on a GPU of the cluster
  ray_memory_gib: 2.0   # per Ray worker
  sync: false           # false: the worker renders the next batch while the learner learns from this one

eval:                   # validation: best.pt and every choice are made on these, never on the test maps
  every_iters: 100
  scenarios: [random_room]   # rooms drawn from eval.seed: not the training rooms (their seeds are seed + iteration)
  episodes: 4
  max_steps: 300
  num_cameras: 4
  seed: 1000000

compute:                # how the CNN computes (speed only; checkpoints do not store it)
  channels_last: true
  autocast: auto        # auto | bf16 | none: bfloat16 CNN where the CPU has it natively (AVX-512 BF16 / AMX)

checkpoint:
  every_iters: 20
  export_path: null     # e.g. checkpoints/vision_controller.pt

hydra:
  run:
    dir: ${output_dir}
  output_subdir: .hydra
  job:
    chdir: false

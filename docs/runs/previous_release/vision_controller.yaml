settings:
  seed: 8
  output_dir: runs/p2_s8a
  resume: false
  device: cpu
  num_threads: 1
  progress: false
  pose_checkpoint: checkpoints/pose_controller.pt
  init_checkpoint: checkpoints/vision_controller.pt
  env:
    scenario: random_room
    num_envs: 4
    num_cameras: 4
    max_steps: 500
    resolution:
    - 80
    - 80
    shader: minimal
    shadows: false
    early_termination: false
    aim_kick_probability: 0.01
    aim_kick_deg:
    - 30.0
    - 90.0
  model:
    image_size:
    - 80
    - 80
    channels:
    - 32
    - 32
    - 64
    - 64
    kernel_sizes:
    - 5
    - 3
    - 3
    - 3
    strides:
    - 2
    - 1
    - 1
    - 1
    pools:
    - 2
    - 2
    - 2
    - 1
    feature_size: 256
    hidden_size: 256
    num_actions: 11
    head: own
  switcher:
    hidden_sizes:
    - 256
    - 256
    threshold: 0.5
    detach_features: false
  switcher_loss:
    coeff: 2.0
    class_weighting: balanced
    positive_weight: 1.0
    negative_weight: 1.0
  dagger:
    frames: 60000
    beta_start: 0.0
    beta_end: 0.0
    only_visible: true
    replay_batches: 32
    updates_per_iteration: 4
    coeff: 1.0
    lr: 0.0001
    class_weighting: balanced
  loss:
    gamma: 0.95
    lmbda: 1.0
    entropy_coeff: 0.001
    critic_coeff: 0.5
    normalize_advantage: true
    loss_critic_type: l2
  optim:
    lr: 0.0001
    lr_final_fraction: 1.0
    max_grad_norm: 50.0
    eps: 1.0e-05
  collector:
    backend: single
    num_workers: 2
    ray_address: null
    ray_num_cpus: 1.0
    ray_num_gpus: 0.0
    ray_memory_gib: 2.0
    rollout_steps: 20
    total_frames: 60000
    max_wall_time_s: 2100.0
    worker_threads: 1
  eval:
    every_iters: 1000
    scenarios:
    - garden
    - urban_city
    episodes: 2
    max_steps: 100
    num_cameras: 4
    seed: 1000
  checkpoint:
    every_iters: 20
    export_path: null
summary:
  source: '8 consecutive DAgger runs of recipes/train_vision.py, each warm-started from the previous one''s
    last checkpoint (init_checkpoint=...); shipped: the final checkpoint of the last run'
  stages:
  - 'p2_dagger up to iteration 360: from scratch: DAgger, the first release''s random_room (12-18 m rooms)'
  - 'p2_ft up to iteration 140: fine-tune: rooms up to 40 x 36 m, big boxes'
  - 'p2_g up to iteration 200: fine-tune: + grid texture'
  - 'p2_o up to iteration 375: fine-tune: + open rooms, thin poles, switcher BCE x2 (beta 0.2 -> 0.1,
    lr 3e-4)'
  - 'p2_s5 up to iteration 375: fine-tune: beta 0.1 -> 0 (the learner drives), lr 1e-4'
  - 'p2_s6 up to iteration 750: fine-tune: beta 0 throughout (the learner drives), lr 1e-4, 60k world-steps'
  - 'p2_s7b up to iteration 750: fine-tune: beta 0 throughout, lr 1e-4, 60k world-steps, training episodes
    run on after a loss (env.early_termination=false) and aim kicks (env.aim_kick_probability=0.01: a
    camera is turned 30-90 deg away about every 100 of its steps)'
  - 'p2_s8a up to iteration 750: stage 7 repeated (beta 0, lr 1e-4, 60k world-steps, no early termination,
    aim kicks 0.01), seed 8'
  frames: 296000
  camera_frames: 1184000
  pose_controller_during_training: 'stage 1: an early phase-1 checkpoint; stages 2-4: the previous shipped
    pose controller (without the triangulation readout); stage 5: checkpoints/pose_controller.pt; stage
    6: the same (the release before the zoom range readout). Evaluated and shipped with the retrained
    checkpoints/pose_controller.pt; stages 7 and 8: checkpoints/pose_controller.pt (the shipped one)'

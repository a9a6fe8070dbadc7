settings:
  seed: 7
  output_dir: runs/abl_sv_p_s7
  resume: false
  device: cpu
  num_threads: 1
  progress: false
  pose_checkpoint: checkpoints/pose_controller.pt
  init_checkpoint: checkpoints/ablation_sv_p.pt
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
    head: sv_p
  switcher:
    hidden_sizes:
    - 256
    - 256
    threshold: 0.5
    detach_features: false
  switcher_loss:
    coeff: 1.0
    class_weighting: balanced
    positive_weight: 1.0
    negative_weight: 1.0
  dagger:
    frames: 60000
    beta_start: 0.0
    beta_end: 0.0
    only_visible: false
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
    max_wall_time_s: 3000.0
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
  source: '5 DAgger runs of recipes/train_vision.py model.head=sv_p, each warm-started from the previous
    one''s last checkpoint: 28.8k world-steps from scratch on the first release''s random_room (seed 0);
    57.2k on the current random_room (beta 0.2 -> 0.1, lr 3e-4, seed 4); 30k with beta 0.1 -> 0 and lr
    1e-4 (seed 5); 60000 with beta 0 and lr 1e-4 (seed 6); 60000 with beta 0, lr 1e-4, episodes that run
    on after a loss and 1 % aim kicks (seed 7, env.early_termination=false env.aim_kick_probability=0.01):
    the full system''s budget and last three stages; shipped: the final checkpoint'
  frames: 236000
  stages:
  - iteration: 360
    frames: 28800
    camera_frames: 115200
    wall_time_s: 983.2
    frames_per_s: 29.29
    best_eval_error_deg: 19.72675532221794
  - 'stage 2: runs/abl_sv_p_ft (57.2k)'
  - 'stage 3: runs/abl_sv_p_s5 (30000)'
  - 'stage 4: runs/abl_sv_p_s6 (60000)'
  - 'stage 5: runs/abl_sv_p_s7 (60000)'

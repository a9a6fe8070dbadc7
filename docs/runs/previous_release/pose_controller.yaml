settings:
  seed: 0
  output_dir: runs/p1_zr
  resume: false
  device: cpu
  num_threads: 1
  progress: false
  env:
    kind: pose
    scenario: random_room
    num_envs: 64
    num_cameras: 4
    max_steps: 500
  switcher:
    mode: episode
    min_blind: 1
    max_blind: null
    see_probability: 0.5
  model:
    num_actions: 11
    embed_size: 128
    hidden_size: 128
    head_size: 128
    num_points: 8
    share_zoom: false
    ray_readout: true
    lean_policy_head: true
    triangulation_readout: true
    zoomed_readout: true
    zoom_range_readout: true
  loss:
    gamma: 0.9
    lmbda: 1.0
    entropy_coeff: 0.01
    critic_coeff: 0.5
    normalize_advantage: true
    loss_critic_type: l2
  imitation:
    coeff: 5.0
    final_coeff: 5.0
    decay_frames: 1000000
  auxiliary:
    target_coeff: 1.0
  optim:
    lr: 0.002
    lr_final_fraction: 0.1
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
    total_frames: 1000000
    max_wall_time_s: 900.0
    worker_threads: 1
  eval:
    every_iters: 100
    scenarios:
    - garden
    - urban_city
    episodes: 8
    max_steps: 500
    num_cameras: 4
    seed: 1000
  checkpoint:
    every_iters: 100
    export_path: runs/p1_zr/pose_controller.pt
summary:
  iteration: 782
  frames: 1000960
  camera_frames: 4003840
  wall_time_s: 404.5
  eval_time_s: 41.1
  frames_per_s: 2754.7
  eval_garden_error_pose_deg: 3.3161
  eval_garden_success_pose: 0.9904
  eval_urban_city_error_pose_deg: 3.144
  eval_urban_city_success_pose: 0.9992
  references:
    oracle:
      garden: 1.6852658471107482
      urban_city: 1.2750235707600912
    triangulation:
      garden: 3.2586504907608034
      urban_city: 2.7453105086008707
    hold_still:
      garden: 25.533463497638703
      urban_city: 19.74693030643463

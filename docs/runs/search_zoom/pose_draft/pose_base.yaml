command: python recipes/train_pose.py env.scenario=families switcher.mode=occlusion
  collector.max_wall_time_s=null eval.scenarios=[random_room,hall,square,street,courtyard]
  output_dir=/work/runsA/pose_base checkpoint.export_path=/work/runsA/pose_base/pose_controller.pt
  progress=false
commit: da062b85aca185c38b1b77cc85465448dd18898c
settings:
  seed: 0
  output_dir: /work/runsA/pose_base
  resume: false
  device: cpu
  num_threads: 1
  progress: false
  scenario_modules: []
  env:
    kind: pose
    scenario: families
    num_envs: 64
    num_cameras: 4
    max_steps: 500
  switcher:
    mode: occlusion
    min_blind: 1
    max_blind: null
    see_probability: 0.5
    false_seeing:
      enabled: false
      start_on_loss: 0.5
      start_probability: 0.03
      short_mean_steps: 2.0
      long_mean_steps: 60.0
      long_fraction: 0.1
      drift: 0.2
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
    sync: true
    rollout_steps: 20
    total_frames: 1000000
    max_wall_time_s: null
    worker_threads: 1
  eval:
    every_iters: 100
    scenarios:
    - random_room
    - hall
    - square
    - street
    - courtyard
    episodes: 8
    max_steps: 500
    num_cameras: 4
    seed: 1000000
  checkpoint:
    every_iters: 100
    export_path: /work/runsA/pose_base/pose_controller.pt
summary:
  iteration: 782
  frames: 1000960
  camera_frames: 4003840
  wall_time_s: 828.7
  eval_time_s: 140.5
  frames_per_s: 1454.5
  eval_random_room_error_pose_deg: 2.2369
  eval_random_room_success_pose: 1.0
  eval_hall_error_pose_deg: 2.1067
  eval_hall_success_pose: 0.9987
  eval_square_error_pose_deg: 2.2941
  eval_square_success_pose: 0.9975
  eval_street_error_pose_deg: 3.1748
  eval_street_success_pose: 0.9895
  eval_courtyard_error_pose_deg: 2.3061
  eval_courtyard_success_pose: 0.9992
  references:
    oracle:
      random_room: 1.6706182706832886
      hall: 1.3477039271990459
      square: 1.180345597775777
      street: 1.1865437689145406
      courtyard: 1.4899208023071289
    triangulation:
      random_room: 2.2284285490194957
      hall: 2.0544837624549865
      square: 2.1259693062464398
      street: 2.90556121412913
      courtyard: 2.162750939877828
    hold_still:
      random_room: 18.364348424688973
      hall: 15.4550924112161
      square: 23.336304889424643
      street: 23.682755723571777
      courtyard: 18.644810597133638

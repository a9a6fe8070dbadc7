# Shipped weight: how it was made (command + commit rebuild it) and how it was chosen.
release:
  what: pose controller of Ours, phase 1 on the families mix, blind cameras = the occluded ones (switcher.mode=occlusion)
  sha256: 3df215635b1aa771f662bbbe9820e57a6f5cb24b6210bdbdc63f37acff56300f
  rebuild: git checkout e2394c3ffb91 && <command below> (1M world-steps, 528 s)
  chosen_on: 'validation worlds only: with checkpoints/vision_controller.pt, 30 x 500-step episodes per validation
    world, mean Mean Error 2.88 deg against 3.10 with the previous pose controller (docs/runs/families/validation30.json)'
  validation:
    protocol: python recipes/eval_vision.py --policies ours --maps random_room hall square street courtyard --episodes
      30 --seed 1000000 --no-early-termination (500 steps, 4 cameras, 80x80)
    ours_mean_error_deg:
      random_room: 2.6
      hall: 2.13
      square: 2.08
      street: 4.49
      courtyard: 3.11
      mean: 2.88
    ours_success_rate:
      random_room: 0.984
      hall: 0.991
      square: 0.987
      street: 0.892
      courtyard: 0.982
    previous_release_mean_error_deg:
      random_room: 2.02
      hall: 2.13
      square: 4.88
      street: 5.67
      courtyard: 4.32
      mean: 3.8
    record: docs/runs/families/validation30.json
    with_pose_memory:
      note: 'the recipes run ours / gt_gate with LastSeenMemory (pose_memory: null = on); chosen on these figures'
      ours_mean_error_deg:
        random_room: 2.47
        hall: 2.19
        square: 2.35
        street: 3.29
        courtyard: 3.56
        mean: 2.77
      ours_success_rate:
        random_room: 0.991
        hall: 0.988
        square: 0.981
        street: 0.938
        courtyard: 0.968
  test_maps:
    protocol: make table at commit caebf9b (recipes/make_table.py; 10 x 500-step episodes per test map, seed 0, 4
      cameras, 80x80); evaluated once for this release, after every choice; docs/results.md
    superseded: the previous release's Ours, with the vision file's own switcher; this release's Ours reads
      checkpoints/switcher.pt (its yaml's release block has the figures)
    row: Ours (with vision_controller.pt and LastSeenMemory)
    record: docs/runs/families/table/own_switcher_test/ours_{map}/metrics.json
    mean_error_deg:
      garden: 5.97
      urban_city: 2.07
      parking_deck: 4.21
      atrium: 5.20
      mean: 4.36
    success_rate:
      garden: 0.843
      urban_city: 1.000
      parking_deck: 0.918
      atrium: 0.907
command: python recipes/train_pose.py env.scenario=families switcher.mode=occlusion collector.max_wall_time_s=null
  eval.scenarios=[random_room,hall,square,street,courtyard] output_dir=runs/pose_occlusion checkpoint.export_path=runs/pose_occlusion/pose_controller.pt
  progress=false
commit: e2394c3ffb919eb06f80d190f9867586391ca541
settings:
  seed: 0
  output_dir: runs/pose_occlusion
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
    export_path: runs/pose_occlusion/pose_controller.pt
summary:
  iteration: 782
  frames: 1000960
  camera_frames: 4003840
  wall_time_s: 527.7
  eval_time_s: 88.5
  frames_per_s: 2279.1
  eval_random_room_error_pose_deg: 2.1661
  eval_random_room_success_pose: 1.0
  eval_hall_error_pose_deg: 2.1312
  eval_hall_success_pose: 0.9987
  eval_square_error_pose_deg: 2.2461
  eval_square_success_pose: 0.9924
  eval_street_error_pose_deg: 3.1792
  eval_street_success_pose: 0.9895
  eval_courtyard_error_pose_deg: 2.3376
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

# Shipped weight: how it was made (command + commit rebuild it) and how it was chosen.
release:
  what: vision controller + learned switcher of Ours (head=own), phase 2 on the families mix
  sha256: e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
  rebuild: git checkout a50254505469 && python recipes/train_vision.py schedule=full env.scenario=families output_dir=runs/families
    progress=false (76 min on the 2-core machine, 296k world-steps)
  pose_side_during_training: checkpoints/pose_controller.pt at that commit (the previous release's random_room pose
    controller, sha256 1e088c2328e3814d...); the shipped pose controller (checkpoints/pose_controller.yaml) was
    trained later
  chosen_on: validation worlds only (no test map evaluated for this choice); as a system with checkpoints/pose_controller.pt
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
    row: Ours (with pose_controller.pt and LastSeenMemory)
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
command: python recipes/train_vision.py schedule=full env.scenario=families output_dir=runs/families progress=false
commit: a50254505469d3a48b22011a6abeffc71ef20a36
seed: 0
output_dir: runs/families
stages:
- name: dagger_oracle
  note: 'DAgger from scratch: the VirtualTracker drives most camera-steps (beta 1 -> 0.1)'
  changes:
    dagger:
      frames: 86000
      beta_start: 1.0
      beta_end: 0.1
      lr: 0.0003
      class_weighting: balanced
    switcher_loss:
      coeff: 2.0
    collector:
      total_frames: 86000
  seed: 0
  init_checkpoint: null
  summary:
    iteration: 1075
    frames: 86000
    camera_frames: 344000
    wall_time_s: 1906.6
    frames_per_s: 45.11
    best_eval_error_deg: 3.0060407340029878
- name: dagger_handover
  note: DAgger, the learner takes over (beta 0.1 -> 0), lr 1e-4
  changes:
    dagger:
      frames: 30000
      beta_start: 0.1
      beta_end: 0.0
      lr: 0.0001
      class_weighting: balanced
    switcher_loss:
      coeff: 2.0
    collector:
      total_frames: 30000
  seed: 1
  init_checkpoint: runs/families/stages/00_dagger_oracle/final.pt
  summary:
    iteration: 375
    frames: 30000
    camera_frames: 120000
    wall_time_s: 387.5
    frames_per_s: 77.43
    best_eval_error_deg: 2.2762772695968545
- name: dagger_learner
  note: DAgger with the learner driving (beta 0)
  changes:
    dagger:
      frames: 60000
      beta_start: 0.0
      beta_end: 0.0
      lr: 0.0001
      class_weighting: balanced
    switcher_loss:
      coeff: 2.0
    collector:
      total_frames: 60000
  seed: 2
  init_checkpoint: runs/families/stages/01_dagger_handover/final.pt
  summary:
    iteration: 750
    frames: 60000
    camera_frames: 240000
    wall_time_s: 692.6
    frames_per_s: 86.63
    best_eval_error_deg: 2.016560011059046
- name: dagger_recovery
  note: DAgger (beta 0) on episodes that run on after a loss, with aim kicks (a camera turned 30-90 deg away about
    every 100 of its steps)
  changes:
    env:
      early_termination: false
      aim_kick_probability: 0.01
    dagger:
      frames: 120000
      beta_start: 0.0
      beta_end: 0.0
      lr: 0.0001
      class_weighting: balanced
    switcher_loss:
      coeff: 2.0
    collector:
      total_frames: 120000
  seed: 3
  init_checkpoint: runs/families/stages/02_dagger_learner/final.pt
  summary:
    iteration: 1500
    frames: 120000
    camera_frames: 480000
    wall_time_s: 1473.9
    frames_per_s: 81.42
    best_eval_error_deg: 1.7868755993495384
frames: 296000
wall_time_s: 4460.6
export: runs/families/vision_system.pt

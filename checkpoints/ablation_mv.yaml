# Shipped weight: how it was made (command + commit rebuild it) and how it was chosen.
release:
  what: 'MV ablation (model.head=mv: the cameras'' features shared, vision only), same schedule and budget as Ours'
  sha256: e4f67d43846f976ecf5ebcaa9096bc153ef990a0b259cabf58f54afdf296f498
  rebuild: git checkout 52216ba81db0 && <command below> (296k world-steps; 5,445 s of training, partly under load)
  test_maps:
    protocol: make table at commit caebf9b (recipes/make_table.py; 10 x 500-step episodes per test map, seed 0, 4
      cameras, 80x80); evaluated once for this release, after every choice; docs/results.md
    row: MV
    record: docs/runs/families/table/mv_{map}/metrics.json
    mean_error_deg:
      garden: 9.75
      urban_city: 15.18
      parking_deck: 25.91
      atrium: 11.90
      mean: 15.69
    success_rate:
      garden: 0.758
      urban_city: 0.553
      parking_deck: 0.553
      atrium: 0.761
command: python recipes/train_vision.py schedule=full model.head=mv env.scenario=families output_dir=runs/families_mv
  progress=false resume=true
commit: 52216ba81db031f1f79aed6d793f07db1b5d0de3
seed: 0
output_dir: runs/families_mv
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
    wall_time_s: 1646.5
    frames_per_s: 52.23
    best_eval_error_deg: 9.46258448831737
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
  init_checkpoint: runs/families_mv/stages/00_dagger_oracle/final.pt
  summary:
    iteration: 375
    frames: 30000
    camera_frames: 120000
    wall_time_s: 543.2
    frames_per_s: 55.23
    best_eval_error_deg: 6.08561884097755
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
  init_checkpoint: runs/families_mv/stages/01_dagger_handover/final.pt
  summary:
    iteration: 750
    frames: 60000
    camera_frames: 240000
    wall_time_s: 1180.5
    frames_per_s: 50.83
    best_eval_error_deg: 3.3940461742008727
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
  init_checkpoint: runs/families_mv/stages/02_dagger_learner/final.pt
  summary:
    iteration: 1500
    frames: 120000
    camera_frames: 480000
    wall_time_s: 2075.2
    frames_per_s: 57.83
    best_eval_error_deg: 3.2394575755670667
frames: 296000
wall_time_s: 5445.4
export: runs/families_mv/vision_system.pt

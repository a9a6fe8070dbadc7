# Shipped weight: how it was made (command + commit rebuild it) and how it was chosen.
release:
  what: 'SV+P ablation (model.head=sv_p: the camera''s own features + all cameras'' poses, vision only), same schedule
    and budget as Ours'
  sha256: a5a458fdbf01b991ba552dbf76ce9cc8fed28956ccde735182a1bcdce88646be
  rebuild: git checkout 149e07d8f193 && <command below> (296k world-steps; 4400 s of training, partly under load)
  test_maps:
    protocol: make table at commit caebf9b (recipes/make_table.py; 10 x 500-step episodes per test map, seed 0, 4
      cameras, 80x80); evaluated once for this release, after every choice; docs/results.md
    row: SV+P
    record: docs/runs/families/table/sv_p_{map}/metrics.json
    mean_error_deg:
      garden: 8.94
      urban_city: 9.67
      parking_deck: 5.20
      atrium: 3.44
      mean: 6.81
    success_rate:
      garden: 0.686
      urban_city: 0.638
      parking_deck: 0.890
      atrium: 0.955
command: python recipes/train_vision.py schedule=full model.head=sv_p env.scenario=families output_dir=runs/families_sv_p
  progress=false
commit: 149e07d8f1933687bba1d25cf7e28c0bda3565ed
seed: 0
output_dir: runs/families_sv_p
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
    wall_time_s: 1590.6
    frames_per_s: 54.07
    best_eval_error_deg: 3.051026648816963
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
  init_checkpoint: runs/families_sv_p/stages/00_dagger_oracle/final.pt
  summary:
    iteration: 375
    frames: 30000
    camera_frames: 120000
    wall_time_s: 574.4
    frames_per_s: 52.23
    best_eval_error_deg: 3.5091944319133956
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
  init_checkpoint: runs/families_sv_p/stages/01_dagger_handover/final.pt
  summary:
    iteration: 750
    frames: 60000
    camera_frames: 240000
    wall_time_s: 834.9
    frames_per_s: 71.86
    best_eval_error_deg: 2.3150422422463697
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
  init_checkpoint: runs/families_sv_p/stages/02_dagger_learner/final.pt
  summary:
    iteration: 1500
    frames: 120000
    camera_frames: 480000
    wall_time_s: 1399.7
    frames_per_s: 85.73
    best_eval_error_deg: 2.0370307065173985
frames: 296000
wall_time_s: 4399.6
export: runs/families_sv_p/vision_system.pt

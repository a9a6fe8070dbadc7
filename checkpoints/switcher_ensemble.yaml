# Shipped weight: how it was made (command + commit rebuild it) and how it was chosen.
release:
  what: the switcher of Ours, the mean of checkpoints/vision_controller.pt's own switcher and a crop switcher
    (CropSwitcher, the view's centre at 2x, own CNN + psi), EnsembleSwitcher(reduce=mean)
  rebuild: python recipes/train_switcher.py collect.rounds=2 combine_with_own=mean export_path=checkpoints/switcher_ensemble.pt
    (about 40 min on the 2-core machine from scratch; this file was exported by that command at the commit below from
    round 2's kept data chunks and epoch checkpoint, collected and fitted at d1b25ea by the same code path; the crop
    member is byte-identical to docs/runs/families/crop_switcher/round2/crop_switcher.pt)
  budget: 128k world-steps (256 training worlds x 500 steps, families mix, seeds 20000+) of switcher-only supervision,
    the vision and pose controllers frozen as shipped; the controllers' phase-2 budget (296k) is that of MV and SV+P
  chosen_on: 'validation worlds only: 30 x 500-step episodes per validation map, seed 1000000, episodes running on
    after a loss (docs/runs/families/crop_switcher/README.md, session 12); the reduction (mean, not min) on corridor;
    no test map was evaluated before the choice'
  gate: 'since session 15 Ours runs this switcher followed by StillViewGate (pamc_torchrl/modules/motion.py; recipes:
    evaluate.py still_view=null, on for ours; still_view_share 0.0): a camera labelled seeing whose image is the
    same as one or two steps ago is relabelled blind. Chosen on the validation protocol only, paired per world
    against this switcher alone (docs/runs/families/temporal/README.md); no weight changed. The figures below are
    with the gate; those of session 12, without it, are kept as session12_*. Since session 16 the gate compares a
    view with each of its last 8 (SHIPPED_STILL_VIEW_LAGS) and the pose side''s LastSeenMemory starts each episode
    from the point the cameras are aimed at (start_at_aim=True), both chosen on the validation protocol only
    (docs/runs/families/long_occlusion/README.md); the figures below are with both, session 15''s as session15_*'
  validation:
    ours_mean_error_deg: {random_room: 2.37, hall: 2.08, square: 1.71, street: 1.89, courtyard: 2.71, corridor: 4.20,
      market: 2.28, mean: 2.46}
    ours_success_rate: {random_room: 0.993, hall: 0.993, square: 0.993, street: 0.989, courtyard: 0.990,
      corridor: 0.969, market: 0.995}
    session15_mean_error_deg: {random_room: 2.30, hall: 2.16, square: 1.71, street: 2.74, courtyard: 2.71, corridor: 4.39,
      market: 2.88, mean: 2.70}
    session15_success_rate: {random_room: 0.996, hall: 0.990, square: 0.993, street: 0.955, courtyard: 0.990,
      corridor: 0.966, market: 0.976}
    session12_mean_error_deg: {random_room: 2.36, hall: 2.26, square: 1.77, street: 2.76, courtyard: 3.02, corridor: 4.91,
      market: 3.32, mean: 2.91}
    session12_success_rate: {random_room: 0.994, hall: 0.986, square: 0.991, street: 0.954, courtyard: 0.979,
      corridor: 0.955, market: 0.960}
    previous_release_mean_error_deg: {random_room: 2.47, hall: 2.19, square: 2.35, street: 3.29, courtyard: 3.55,
      corridor: 5.75, market: 3.12, mean: 3.24}
  test_maps:
    protocol: make table (recipes/make_table.py resume=true; 10 x 500-step episodes per test map, seed 0, 4 cameras,
      80x80); evaluated once for this release, after every choice; docs/results.md
    row: Ours (vision_controller.pt + this switcher with StillViewGate + pose_controller.pt with LastSeenMemory)
    mean_error_deg: {garden: 2.59, urban_city: 3.26, parking_deck: 2.69, atrium: 2.15, mean: 2.67}
    success_rate: {garden: 0.977, urban_city: 0.935, parking_deck: 0.975, atrium: 0.989, mean: 0.969}
    session15_mean_error_deg: {garden: 2.64, urban_city: 3.67, parking_deck: 2.76, atrium: 2.16, mean: 2.80}
    session15_success_rate: {garden: 0.975, urban_city: 0.912, parking_deck: 0.971, atrium: 0.989, mean: 0.962}
    session12_mean_error_deg: {garden: 3.42, urban_city: 3.67, parking_deck: 2.92, atrium: 3.20, mean: 3.30}
    session12_success_rate: {garden: 0.938, urban_city: 0.912, parking_deck: 0.963, atrium: 0.962, mean: 0.944}
    previous_release_mean_error_deg: {garden: 5.97, urban_city: 2.07, parking_deck: 4.21, atrium: 5.20, mean: 4.36}
# What recipes/train_switcher.py wrote:
what: ensemble (mean of the vision file's own switcher and the crop switcher) (recipes/train_switcher.py) for the
  vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.rounds=2 combine_with_own=mean export_path=checkpoints/switcher_ensemble.pt
  progress=false
commit: 2a7ae569958741a2599ffdfa384a8dda60086f6e
seed: 20000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/train_switcher
  export_path: checkpoints/switcher_ensemble.pt
  seed: 20000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: true
  combine_with_own: mean
  collect:
    scenario: families
    worlds: 128
    rounds: 2
    num_envs: 8
    every: 2
    validation_scenarios:
    - random_room
    - hall
    - square
    - street
    - courtyard
    validation_worlds: 4
    num_cameras: 4
    max_steps: 500
    crop_zoom: 2.0
  fit:
    epochs: 6
    batch_size: 256
    lr: 0.0003
    flip: true
  num_threads: 2
  progress: false
summary:
  budget:
    training_world_steps: 128000
    training_worlds: 256
    rounds: 2
    training_camera_steps_kept: 256000
    validation_worlds_per_map: 4
    collect_s: 19.8
    fit_s: 0.0
    fit_s_all_epochs: 1393.7
  best_epoch: 11
  validation_camera_steps:
    random_room:
      recall: 0.9884
      specificity: 0.9858
      accuracy: 0.9883
      camera_steps: 4000
      visible_fraction: 0.9295
    hall:
      recall: 0.9709
      specificity: 0.9655
      accuracy: 0.9688
      camera_steps: 4000
      visible_fraction: 0.6018
    square:
      recall: 0.9481
      specificity: 0.8621
      accuracy: 0.9413
      camera_steps: 4000
      visible_fraction: 0.9202
    street:
      recall: 0.9554
      specificity: 0.9663
      accuracy: 0.9605
      camera_steps: 4000
      visible_fraction: 0.533
    courtyard:
      recall: 0.9572
      specificity: 0.7373
      accuracy: 0.917
      camera_steps: 4000
      visible_fraction: 0.8173
  own_switcher_validation:
    random_room:
      recall: 0.9876
      specificity: 0.9787
    hall:
      recall: 0.9796
      specificity: 0.9441
    square:
      recall: 0.9617
      specificity: 0.7335
    street:
      recall: 0.9334
      specificity: 0.9668
    courtyard:
      recall: 0.9838
      specificity: 0.7373
  exported_validation_camera_steps:
    random_room:
      recall: 0.9892
      specificity: 0.9858
      accuracy: 0.989
      camera_steps: 4000
      visible_fraction: 0.9295
    hall:
      recall: 0.9784
      specificity: 0.9605
      accuracy: 0.9712
      camera_steps: 4000
      visible_fraction: 0.6018
    square:
      recall: 0.9557
      specificity: 0.8119
      accuracy: 0.9442
      camera_steps: 4000
      visible_fraction: 0.9202
    street:
      recall: 0.9428
      specificity: 0.962
      accuracy: 0.9517
      camera_steps: 4000
      visible_fraction: 0.533
    courtyard:
      recall: 0.9749
      specificity: 0.7538
      accuracy: 0.9345
      camera_steps: 4000
      visible_fraction: 0.8173

what: ensemble (mean of the vision file's own switcher, the 2 crop switcher(s) of docs/runs/families/crop_switcher/round2/crop_switcher.pt,
  docs/runs/families/room/switcher_ensemble.pt and the crop switcher) (recipes/train_switcher.py) for the vision
  system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.rounds=2 combine_with_own=mean combine_with=[docs/runs/families/crop_switcher/round2/crop_switcher.pt,docs/runs/families/room/switcher_ensemble.pt]
  seed=30000 output_dir=runs/s19/switcher export_path=runs/s19/switcher/switcher_ensemble.pt progress=false
commit: 4dc35c6e5886f02e271a6e83d7f0efdd369d7f8f
seed: 30000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s19/switcher
  data_dir: null
  init_checkpoint: null
  export_path: runs/s19/switcher/switcher_ensemble.pt
  seed: 30000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: true
  combine_with_own: mean
  combine_with:
  - docs/runs/families/crop_switcher/round2/crop_switcher.pt
  - docs/runs/families/room/switcher_ensemble.pt
  collect:
    scenario: families
    worlds: 128
    rounds: 2
    dagger_driver: fitted
    still_view: false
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
    sliver_weight: 1.0
    false_seeing_weight: 1.0
  num_threads: 2
  progress: false
summary:
  budget:
    training_world_steps: 128000
    training_worlds: 256
    rounds: 2
    training_camera_steps_kept: 256000
    validation_worlds_per_map: 4
    collect_s: 1971.3
    fit_s: 1851.2
    fit_s_all_epochs: 1850.8
  best_epoch: 9
  validation_camera_steps:
    random_room:
      accuracy: 0.9862
      recall: 0.9863
      specificity: 0.986
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.954
      recall: 0.9556
      specificity: 0.9516
      visible_fraction: 0.602
      specificity_fully_hidden: 0.9932
      sliver_seeing: 0.25
      sliver_share: 0.1709
      camera_steps: 4000
    square:
      accuracy: 0.9302
      recall: 0.934
      specificity: 0.8875
      visible_fraction: 0.92
      specificity_fully_hidden: 0.9904
      sliver_seeing: 0.162
      sliver_share: 0.675
      camera_steps: 4000
    street:
      accuracy: 0.9557
      recall: 0.9404
      specificity: 0.9732
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9927
      sliver_seeing: 0.4111
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.926
      recall: 0.9667
      specificity: 0.7442
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9184
      sliver_seeing: 0.7448
      sliver_share: 0.2627
      camera_steps: 4000
  own_switcher_validation:
    random_room:
      recall: 0.9873
      specificity: 0.9825
    hall:
      recall: 0.9767
      specificity: 0.9428
    square:
      recall: 0.9622
      specificity: 0.7437
    street:
      recall: 0.9334
      specificity: 0.9668
    courtyard:
      recall: 0.9838
      specificity: 0.7373
  combined_with:
  - file: docs/runs/families/crop_switcher/round2/crop_switcher.pt
    sha256: 6ea310c24c3a0062e352fb7b824812b647e719c98ee69292017cb120f0e1cfe0
  - file: docs/runs/families/room/switcher_ensemble.pt
    sha256: b3e9748ba3d8cfd9a3b574654bbcfee339c93b82af4b6e5ff50a8f255b1039db
  exported_validation_camera_steps:
    random_room:
      accuracy: 0.9908
      recall: 0.9906
      specificity: 0.993
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.05
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9653
      recall: 0.9738
      specificity: 0.9523
      visible_fraction: 0.602
      specificity_fully_hidden: 0.9962
      sliver_seeing: 0.261
      sliver_share: 0.1709
      camera_steps: 4000
    square:
      accuracy: 0.9442
      recall: 0.9519
      specificity: 0.8562
      visible_fraction: 0.92
      specificity_fully_hidden: 0.9904
      sliver_seeing: 0.2083
      sliver_share: 0.675
      camera_steps: 4000
    street:
      accuracy: 0.9557
      recall: 0.947
      specificity: 0.9657
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9904
      sliver_seeing: 0.5222
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.9345
      recall: 0.9777
      specificity: 0.7415
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9351
      sliver_seeing: 0.8021
      sliver_share: 0.2627
      camera_steps: 4000

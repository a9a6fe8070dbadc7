what: crop switcher (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py output_dir=runs/s14/nopsi data_dir=runs/train_switcher/data use_psi=false
  collect.rounds=2 fit.epochs=3 combine_with_own=null export_path=runs/s14/nopsi/crop_switcher.pt progress=false
commit: 4f115ef275a2acfa4740d1de2e9f471f8d9373f0+dirty
seed: 20000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s14/nopsi
  data_dir: runs/train_switcher/data
  init_checkpoint: null
  export_path: runs/s14/nopsi/crop_switcher.pt
  seed: 20000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: false
  combine_with_own: null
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
    epochs: 3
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
    collect_s: 29.6
    fit_s: 769.9
    fit_s_all_epochs: 769.7
  best_epoch: 6
  validation_camera_steps:
    random_room:
      accuracy: 0.9935
      recall: 0.9957
      specificity: 0.9645
      visible_fraction: 0.9295
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.2564
      sliver_share: 0.1383
      camera_steps: 4000
    hall:
      accuracy: 0.9603
      recall: 0.9738
      specificity: 0.9397
      visible_fraction: 0.6018
      specificity_fully_hidden: 0.997
      sliver_seeing: 0.337
      sliver_share: 0.1714
      camera_steps: 4000
    square:
      accuracy: 0.953
      recall: 0.9783
      specificity: 0.6614
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.7905
      sliver_seeing: 0.4019
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.941
      recall: 0.9296
      specificity: 0.954
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9781
      sliver_seeing: 0.5222
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.936
      recall: 0.9786
      specificity: 0.7456
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9035
      sliver_seeing: 0.6979
      sliver_share: 0.2627
      camera_steps: 4000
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

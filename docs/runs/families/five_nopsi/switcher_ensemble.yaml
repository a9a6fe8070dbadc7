what: ensemble (mean of the vision file's own switcher, the 3 crop switcher(s) of docs/runs/families/four_members/switcher_ensemble.pt
  and the crop switcher) (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py use_psi=false seed=30000 collect.rounds=1 combine_with_own=mean combine_with=[docs/runs/families/four_members/switcher_ensemble.pt]
  data_dir=/work/main/runs/s19/switcher/data output_dir=runs/s20/nopsi export_path=runs/s20/nopsi/switcher_ensemble.pt
  progress=false
commit: 24dd53e72d0b40bd7e0b7d492157823098c8c5f3
seed: 30000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s20/nopsi
  data_dir: /work/main/runs/s19/switcher/data
  init_checkpoint: null
  export_path: runs/s20/nopsi/switcher_ensemble.pt
  seed: 30000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: false
  combine_with_own: mean
  combine_with:
  - docs/runs/families/four_members/switcher_ensemble.pt
  export_threshold: null
  collect:
    scenario: families
    worlds: 128
    rounds: 1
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
    training_world_steps: 64000
    training_worlds: 128
    rounds: 1
    training_camera_steps_kept: 128000
    validation_worlds_per_map: 4
    collect_s: 15.6
    fit_s: 1136.2
    fit_s_all_epochs: 1135.9
  best_epoch: 5
  validation_camera_steps:
    random_room:
      accuracy: 0.985
      recall: 0.9876
      specificity: 0.951
      visible_fraction: 0.9285
      specificity_fully_hidden: 0.9919
      sliver_seeing: 0.3
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.968
      recall: 0.9659
      specificity: 0.9711
      visible_fraction: 0.602
      specificity_fully_hidden: 0.9992
      sliver_seeing: 0.1654
      sliver_share: 0.1709
      camera_steps: 4000
    square:
      accuracy: 0.9277
      recall: 0.9399
      specificity: 0.7875
      visible_fraction: 0.92
      specificity_fully_hidden: 0.9135
      sliver_seeing: 0.2731
      sliver_share: 0.675
      camera_steps: 4000
    street:
      accuracy: 0.9302
      recall: 0.8973
      specificity: 0.9679
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9859
      sliver_seeing: 0.3889
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.9145
      recall: 0.9324
      specificity: 0.8345
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9833
      sliver_seeing: 0.5833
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
  - file: docs/runs/families/four_members/switcher_ensemble.pt
    sha256: 83f4e8011dc7d0f02aba6b12538fa9dd33b3dcd9795588a781af5f6593eaa89d
  exported_validation_camera_steps:
    random_room:
      accuracy: 0.9915
      recall: 0.9917
      specificity: 0.9895
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.075
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.969
      recall: 0.9755
      specificity: 0.9592
      visible_fraction: 0.602
      specificity_fully_hidden: 0.9985
      sliver_seeing: 0.2316
      sliver_share: 0.1709
      camera_steps: 4000
    square:
      accuracy: 0.9463
      recall: 0.9546
      specificity: 0.85
      visible_fraction: 0.92
      specificity_fully_hidden: 0.9904
      sliver_seeing: 0.2176
      sliver_share: 0.675
      camera_steps: 4000
    street:
      accuracy: 0.9528
      recall: 0.9418
      specificity: 0.9652
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9893
      sliver_seeing: 0.5111
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.9367
      recall: 0.9777
      specificity: 0.7538
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9481
      sliver_seeing: 0.7917
      sliver_share: 0.2627
      camera_steps: 4000

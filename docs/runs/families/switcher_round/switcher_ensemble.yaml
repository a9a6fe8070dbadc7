what: ensemble (mean of the vision file's own switcher and the crop switcher) (recipes/train_switcher.py) for the
  vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.rounds=2 combine_with_own=mean collect.dagger_driver=exported
  collect.still_view=true output_dir=runs/s17/switcher export_path=runs/s17/switcher/switcher_ensemble.pt progress=false
commit: 64f19d30d90dd4c80f47aae7d75e35e4bf069409
seed: 20000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s17/switcher
  data_dir: null
  init_checkpoint: null
  export_path: runs/s17/switcher/switcher_ensemble.pt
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
    dagger_driver: exported
    still_view: true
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
    collect_s: 3488.1
    fit_s: 1702.7
    fit_s_all_epochs: 1702.3
  best_epoch: 7
  validation_camera_steps:
    random_room:
      accuracy: 0.9847
      recall: 0.9841
      specificity: 0.993
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.05
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.967
      recall: 0.9749
      specificity: 0.9548
      visible_fraction: 0.607
      specificity_fully_hidden: 0.9947
      sliver_seeing: 0.25
      sliver_share: 0.1628
      camera_steps: 4000
    square:
      accuracy: 0.9457
      recall: 0.9547
      specificity: 0.8423
      visible_fraction: 0.9208
      specificity_fully_hidden: 0.9434
      sliver_seeing: 0.2085
      sliver_share: 0.6656
      camera_steps: 4000
    street:
      accuracy: 0.9575
      recall: 0.9536
      specificity: 0.9623
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9906
      sliver_seeing: 0.5417
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9373
      recall: 0.9744
      specificity: 0.7697
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9499
      sliver_seeing: 0.7527
      sliver_share: 0.2566
      camera_steps: 4000
  own_switcher_validation:
    random_room:
      recall: 0.9873
      specificity: 0.9825
    hall:
      recall: 0.9782
      specificity: 0.9599
    square:
      recall: 0.9614
      specificity: 0.7729
    street:
      recall: 0.934
      specificity: 0.9595
    courtyard:
      recall: 0.9853
      specificity: 0.7572
  exported_validation_camera_steps:
    random_room:
      accuracy: 0.9877
      recall: 0.9871
      specificity: 0.9965
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.025
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9718
      recall: 0.9782
      specificity: 0.9618
      visible_fraction: 0.607
      specificity_fully_hidden: 0.9992
      sliver_seeing: 0.2305
      sliver_share: 0.1628
      camera_steps: 4000
    square:
      accuracy: 0.9482
      recall: 0.9585
      specificity: 0.8297
      visible_fraction: 0.9208
      specificity_fully_hidden: 0.9623
      sliver_seeing: 0.237
      sliver_share: 0.6656
      camera_steps: 4000
    street:
      accuracy: 0.954
      recall: 0.949
      specificity: 0.9601
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9918
      sliver_seeing: 0.6042
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9427
      recall: 0.9817
      specificity: 0.7669
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9573
      sliver_seeing: 0.7849
      sliver_share: 0.2566
      camera_steps: 4000

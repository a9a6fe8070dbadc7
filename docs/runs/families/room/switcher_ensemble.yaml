what: ensemble (mean of the vision file's own switcher and the crop switcher) (recipes/train_switcher.py) for the
  vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.rounds=2 combine_with_own=mean collect.scenario=families_room
  output_dir=runs/s18/switcher export_path=runs/s18/switcher/switcher_ensemble.pt progress=false
commit: cdceefd64e1ef66d7d5dd921c52744bdb6b75a0f
seed: 20000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s18/switcher
  data_dir: null
  init_checkpoint: null
  export_path: runs/s18/switcher/switcher_ensemble.pt
  seed: 20000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: true
  combine_with_own: mean
  collect:
    scenario: families_room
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
    collect_s: 2473.6
    fit_s: 1589.3
    fit_s_all_epochs: 1589.0
  best_epoch: 10
  validation_camera_steps:
    random_room:
      accuracy: 0.989
      recall: 0.9887
      specificity: 0.993
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.05
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9565
      recall: 0.9771
      specificity: 0.9253
      visible_fraction: 0.6018
      specificity_fully_hidden: 0.978
      sliver_seeing: 0.3297
      sliver_share: 0.1714
      camera_steps: 4000
    square:
      accuracy: 0.9392
      recall: 0.9473
      specificity: 0.8464
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.9619
      sliver_seeing: 0.2103
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9485
      recall: 0.9325
      specificity: 0.9668
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9899
      sliver_seeing: 0.4889
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.9312
      recall: 0.9774
      specificity: 0.725
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.8905
      sliver_seeing: 0.7396
      sliver_share: 0.2627
      camera_steps: 4000
  own_switcher_validation:
    random_room:
      recall: 0.9873
      specificity: 0.9825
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
      accuracy: 0.9893
      recall: 0.9892
      specificity: 0.9895
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.075
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9668
      recall: 0.9805
      specificity: 0.946
      visible_fraction: 0.6018
      specificity_fully_hidden: 0.9962
      sliver_seeing: 0.2967
      sliver_share: 0.1714
      camera_steps: 4000
    square:
      accuracy: 0.9445
      recall: 0.9568
      specificity: 0.8025
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.9619
      sliver_seeing: 0.2757
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.949
      recall: 0.9339
      specificity: 0.9663
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9893
      sliver_seeing: 0.4889
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.938
      recall: 0.9829
      specificity: 0.7373
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9351
      sliver_seeing: 0.8177
      sliver_share: 0.2627
      camera_steps: 4000

what: ensemble (mean of the vision file's own switcher and the crop switcher) (recipes/train_switcher.py) for the
  vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.rounds=3 combine_with_own=mean export_path=runs/train_switcher/switcher_ensemble_r3.pt
  progress=false
commit: 3d5ba499d77ecd046bc07fe70871b119726bf2b8
seed: 20000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/train_switcher
  export_path: runs/train_switcher/switcher_ensemble_r3.pt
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
    rounds: 3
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
    training_world_steps: 192000
    training_worlds: 384
    rounds: 3
    training_camera_steps_kept: 384000
    validation_worlds_per_map: 4
    collect_s: 869.8
    fit_s: 1292.9
    fit_s_all_epochs: 2686.5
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

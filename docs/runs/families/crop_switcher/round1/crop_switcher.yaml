what: crop switcher (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py output_dir=runs/train_switcher progress=false
commit: 2d8aaec3dd14a5dc7c2b62b76c3bc181130112a0
seed: 20000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/train_switcher
  export_path: checkpoints/crop_switcher.pt
  seed: 20000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: true
  collect:
    scenario: families
    worlds: 128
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
    training_world_steps: 64000
    training_worlds: 128
    training_camera_steps_kept: 128000
    validation_worlds_per_map: 4
    collect_s: 1263.6
    fit_s: 495.8
  best_epoch: 4
  validation_camera_steps:
    random_room:
      recall: 0.979
      specificity: 0.9894
      accuracy: 0.9797
      camera_steps: 4000
      visible_fraction: 0.9295
    hall:
      recall: 0.9531
      specificity: 0.9517
      accuracy: 0.9525
      camera_steps: 4000
      visible_fraction: 0.6018
    square:
      recall: 0.9593
      specificity: 0.8056
      accuracy: 0.947
      camera_steps: 4000
      visible_fraction: 0.9202
    street:
      recall: 0.9371
      specificity: 0.9743
      accuracy: 0.9545
      camera_steps: 4000
      visible_fraction: 0.533
    courtyard:
      recall: 0.9602
      specificity: 0.7483
      accuracy: 0.9215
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

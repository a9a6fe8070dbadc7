what: ensemble (mean of the vision file's own switcher, the 3 crop switcher(s) of docs/runs/families/four_members/switcher_ensemble.pt
  and the crop switcher) (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.still_view=true combine_with_own=mean combine_with=[docs/runs/families/four_members/switcher_ensemble.pt]
  seed=50000 data_dir=/work/main/runs/s21/plain/data fit.fraction_weight=1.0 num_threads=1 output_dir=/work/main/runs/s21/aux_w1.0
  export_path=/work/main/runs/s21/aux_w1.0/switcher_ensemble.pt progress=false
commit: e24f2733e7a2d12c6ecfd13e29ce9d7682864ab9
seed: 50000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: /work/main/runs/s21/aux_w1.0
  data_dir: /work/main/runs/s21/plain/data
  init_checkpoint: null
  export_path: /work/main/runs/s21/aux_w1.0/switcher_ensemble.pt
  seed: 50000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: true
  combine_with_own: mean
  combine_with:
  - docs/runs/families/four_members/switcher_ensemble.pt
  export_threshold: null
  collect:
    scenario: families
    worlds: 128
    rounds: 1
    dagger_driver: fitted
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
    fraction_weight: 1.0
  num_threads: 1
  progress: false
summary:
  budget:
    training_world_steps: 64000
    training_worlds: 128
    rounds: 1
    training_camera_steps_kept: 128000
    validation_worlds_per_map: 4
    collect_s: 17.9
    fit_s: 1840.6
    fit_s_all_epochs: 1840.0
  best_epoch: 1
  validation_camera_steps:
    random_room:
      accuracy: 0.9862
      recall: 0.9868
      specificity: 0.979
      visible_fraction: 0.9285
      specificity_fully_hidden: 0.9919
      sliver_seeing: 0.1
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9635
      recall: 0.9654
      specificity: 0.9605
      visible_fraction: 0.6072
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.2431
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9342
      recall: 0.9383
      specificity: 0.8871
      visible_fraction: 0.9202
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1682
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9492
      recall: 0.9354
      specificity: 0.9662
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9936
      sliver_seeing: 0.5208
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9365
      recall: 0.974
      specificity: 0.7669
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9518
      sliver_seeing: 0.7688
      sliver_share: 0.2566
      camera_steps: 4000
  own_switcher_validation:
    random_room:
      recall: 0.9873
      specificity: 0.9825
    hall:
      recall: 0.9757
      specificity: 0.9586
    square:
      recall: 0.9612
      specificity: 0.768
    street:
      recall: 0.934
      specificity: 0.9595
    courtyard:
      recall: 0.9853
      specificity: 0.7572
  combined_with:
  - file: docs/runs/families/four_members/switcher_ensemble.pt
    sha256: 83f4e8011dc7d0f02aba6b12538fa9dd33b3dcd9795588a781af5f6593eaa89d
  exported_validation_camera_steps:
    random_room:
      accuracy: 0.99
      recall: 0.9895
      specificity: 0.9965
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.025
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9705
      recall: 0.9728
      specificity: 0.9669
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.997
      sliver_seeing: 0.1882
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9457
      recall: 0.9519
      specificity: 0.8746
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.981
      sliver_seeing: 0.1776
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9557
      recall: 0.9545
      specificity: 0.9573
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9889
      sliver_seeing: 0.6042
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.94
      recall: 0.9817
      specificity: 0.7517
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9388
      sliver_seeing: 0.7903
      sliver_share: 0.2566
      camera_steps: 4000

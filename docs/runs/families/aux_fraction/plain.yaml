what: ensemble (mean of the vision file's own switcher, the 3 crop switcher(s) of docs/runs/families/four_members/switcher_ensemble.pt
  and the crop switcher) (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.still_view=true combine_with_own=mean combine_with=[docs/runs/families/four_members/switcher_ensemble.pt]
  seed=50000 output_dir=/work/main/runs/s21/plain export_path=/work/main/runs/s21/plain/switcher_ensemble.pt progress=false
commit: d7e4ec429f6985087ad4e17a8a6e149cc5c201e8
seed: 50000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: /work/main/runs/s21/plain
  data_dir: null
  init_checkpoint: null
  export_path: /work/main/runs/s21/plain/switcher_ensemble.pt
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
  num_threads: 2
  progress: false
summary:
  budget:
    training_world_steps: 64000
    training_worlds: 128
    rounds: 1
    training_camera_steps_kept: 128000
    validation_worlds_per_map: 4
    collect_s: 1765.6
    fit_s: 1824.3
    fit_s_all_epochs: 1824.1
  best_epoch: 1
  validation_camera_steps:
    random_room:
      accuracy: 0.9843
      recall: 0.9836
      specificity: 0.993
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.05
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.959
      recall: 0.9543
      specificity: 0.9663
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.9992
      sliver_seeing: 0.2039
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9275
      recall: 0.928
      specificity: 0.9216
      visible_fraction: 0.9202
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1168
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.945
      recall: 0.9208
      specificity: 0.9745
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9994
      sliver_seeing: 0.4688
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9365
      recall: 0.9704
      specificity: 0.7834
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9555
      sliver_seeing: 0.7151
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
      accuracy: 0.9898
      recall: 0.9892
      specificity: 0.9965
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.025
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9697
      recall: 0.9708
      specificity: 0.9682
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.997
      sliver_seeing: 0.1804
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9455
      recall: 0.9516
      specificity: 0.8746
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.981
      sliver_seeing: 0.1776
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9553
      recall: 0.9527
      specificity: 0.9584
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9889
      sliver_seeing: 0.5833
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9402
      recall: 0.9814
      specificity: 0.7545
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9388
      sliver_seeing: 0.7796
      sliver_share: 0.2566
      camera_steps: 4000

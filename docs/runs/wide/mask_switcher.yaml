what: mask switcher (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py output_dir=runs/switcher_wide collect.scenario=families_wide collect.worlds=64
  collect.views=true collect.still_view=true seed=70000 model=mask fit.epochs=10 fit.batch_size=64 fit.lr=0.002
  fit.subsample=0.5 fit.photometric=1.0 collect.validation_scenarios=[random_room,hall,square,street,courtyard,low_room,open_lot,tall_rows]
  export_path=runs/switcher_wide/mask_switcher.pt progress=false
commit: a0ba0bd90c1d7c63d056409e08f85caa841890f8
seed: 70000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/switcher_wide
  data_dir: null
  init_checkpoint: null
  export_path: runs/switcher_wide/mask_switcher.pt
  seed: 70000
  model: mask
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: true
  mask_channels:
  - 8
  - 16
  - 32
  combine_with_own: null
  combine_with: []
  own_member: true
  export_threshold: null
  collect:
    scenario: families_wide
    worlds: 64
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
    - low_room
    - open_lot
    - tall_rows
    validation_worlds: 4
    num_cameras: 4
    max_steps: 500
    crop_zoom: 2.0
    views: true
  fit:
    epochs: 10
    batch_size: 64
    lr: 0.002
    flip: true
    sliver_weight: 1.0
    false_seeing_weight: 1.0
    fraction_weight: 0.0
    mask_weight: 0.1
    count_weight: 0.0
    subsample: 0.5
    photometric: 1.0
  num_threads: 2
  progress: false
summary:
  budget:
    training_world_steps: 32000
    training_worlds: 64
    rounds: 1
    training_camera_steps_kept: 64000
    validation_worlds_per_map: 4
    collect_s: 901.3
    fit_s: 589.1
    fit_s_all_epochs: 589.0
  best_epoch: 10
  validation_camera_steps:
    random_room:
      accuracy: 0.9875
      recall: 0.989
      specificity: 0.9685
      visible_fraction: 0.9285
      specificity_fully_hidden: 0.9959
      sliver_seeing: 0.2
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9712
      recall: 0.9835
      specificity: 0.9523
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.9894
      sliver_seeing: 0.2392
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9405
      recall: 0.9527
      specificity: 0.7994
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.9333
      sliver_seeing: 0.2664
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9247
      recall: 0.9117
      specificity: 0.9407
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9566
      sliver_seeing: 0.3438
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9275
      recall: 0.935
      specificity: 0.8938
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9833
      sliver_seeing: 0.3656
      sliver_share: 0.2566
      camera_steps: 4000
    low_room:
      accuracy: 0.9495
      recall: 0.9491
      specificity: 0.9524
      visible_fraction: 0.8898
      specificity_fully_hidden: 0.9968
      sliver_seeing: 0.1562
      sliver_share: 0.2902
      camera_steps: 4000
    open_lot:
      accuracy: 0.796
      recall: 0.8181
      specificity: 0.7239
      visible_fraction: 0.7655
      specificity_fully_hidden: 0.6772
      sliver_seeing: 0.1143
      sliver_share: 0.2239
      camera_steps: 4000
    tall_rows:
      accuracy: 0.9643
      recall: 0.9439
      specificity: 0.9809
      visible_fraction: 0.45
      specificity_fully_hidden: 0.9937
      sliver_seeing: 0.1908
      sliver_share: 0.0691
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
    low_room:
      recall: 0.7269
      specificity: 0.9683
    open_lot:
      recall: 0.7786
      specificity: 0.967
    tall_rows:
      recall: 0.7539
      specificity: 0.9941

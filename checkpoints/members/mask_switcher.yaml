what: mask switcher (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py output_dir=runs/s24/mask10 data_dir=runs/s22/maskdata/data collect.views=true
  collect.still_view=true seed=60000 model=mask fit.epochs=10 fit.batch_size=64 fit.lr=0.002 fit.subsample=0.5 export_path=runs/s24/mask10/mask_switcher.pt
  progress=false
commit: 3ee6f48026c1d65c1d59199ec1dec120e13865d5
seed: 60000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s24/mask10
  data_dir: runs/s22/maskdata/data
  init_checkpoint: null
  export_path: runs/s24/mask10/mask_switcher.pt
  seed: 60000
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
    subsample: 0.5
  num_threads: 2
  progress: false
summary:
  budget:
    training_world_steps: 64000
    training_worlds: 128
    rounds: 1
    training_camera_steps_kept: 128000
    validation_worlds_per_map: 4
    collect_s: 18.3
    fit_s: 0.0
    fit_s_all_epochs: 1968.7
  best_epoch: 9
  validation_camera_steps:
    random_room:
      accuracy: 0.9958
      recall: 0.9962
      specificity: 0.9895
      visible_fraction: 0.9285
      specificity_fully_hidden: 0.9919
      sliver_seeing: 0.025
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9722
      recall: 0.9769
      specificity: 0.965
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.9802
      sliver_seeing: 0.1137
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9718
      recall: 0.9788
      specificity: 0.8903
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.9905
      sliver_seeing: 0.1589
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9488
      recall: 0.9272
      specificity: 0.975
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9889
      sliver_seeing: 0.2708
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.94
      recall: 0.9515
      specificity: 0.8883
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9425
      sliver_seeing: 0.2688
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

what: ensemble (mean of the 1 crop switcher(s) of docs/runs/families/crop_switcher/round2/crop_switcher.pt and the
  mask switcher) (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py output_dir=/work/main/runs/s22/mask data_dir=/work/main/runs/s22/maskdata/data
  collect.views=true collect.still_view=true seed=60000 model=mask fit.epochs=5 fit.batch_size=64 fit.lr=0.002 fit.subsample=0.5
  combine_with_own=mean combine_with=[docs/runs/families/crop_switcher/round2/crop_switcher.pt] own_member=false
  export_path=/work/main/runs/s23/pair/switcher_ensemble.pt progress=false
commit: 9ab7e0df066a187a27276788f9903879f884085f+dirty
seed: 60000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: /work/main/runs/s22/mask
  data_dir: /work/main/runs/s22/maskdata/data
  init_checkpoint: null
  export_path: /work/main/runs/s23/pair/switcher_ensemble.pt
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
  combine_with_own: mean
  combine_with:
  - docs/runs/families/crop_switcher/round2/crop_switcher.pt
  own_member: false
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
    epochs: 5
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
    collect_s: 52.8
    fit_s: 0.1
    fit_s_all_epochs: 988.2
  best_epoch: 5
  validation_camera_steps:
    random_room:
      accuracy: 0.9948
      recall: 0.9962
      specificity: 0.9755
      visible_fraction: 0.9285
      specificity_fully_hidden: 0.9959
      sliver_seeing: 0.15
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9728
      recall: 0.9856
      specificity: 0.9529
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.9772
      sliver_seeing: 0.1725
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.962
      recall: 0.9712
      specificity: 0.8558
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.9429
      sliver_seeing: 0.1869
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.961
      recall: 0.9527
      specificity: 0.9712
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9924
      sliver_seeing: 0.4062
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9513
      recall: 0.9875
      specificity: 0.7876
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9481
      sliver_seeing: 0.6774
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
  - file: docs/runs/families/crop_switcher/round2/crop_switcher.pt
    sha256: 6ea310c24c3a0062e352fb7b824812b647e719c98ee69292017cb120f0e1cfe0
  exported_validation_camera_steps:
    random_room:
      accuracy: 0.995
      recall: 0.9952
      specificity: 0.993
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.05
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9753
      recall: 0.9852
      specificity: 0.9599
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.9894
      sliver_seeing: 0.1922
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9595
      recall: 0.9639
      specificity: 0.9091
      visible_fraction: 0.9202
      specificity_fully_hidden: 0.9905
      sliver_seeing: 0.1308
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9643
      recall: 0.9622
      specificity: 0.9667
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9936
      sliver_seeing: 0.5104
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9467
      recall: 0.9841
      specificity: 0.7779
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9536
      sliver_seeing: 0.7312
      sliver_share: 0.2566
      camera_steps: 4000

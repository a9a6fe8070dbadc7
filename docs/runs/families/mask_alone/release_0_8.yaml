# Shipped weight: how it was made (the command + commit rebuild it) and how it was chosen.
release:
  what: 'the switcher of Ours since release 0.8: one MaskSwitcher (pamc_torchrl/modules/switcher.py), a 34k-weight
    encoder-decoder on the camera''s own 80x80 view that predicts the person''s pixels per 2x2 cell and says "visible"
    from their expected count; it reads no psi and no crop (the env renders no crop for it)'
  rebuild: 'one command at commit 432094c or later, from scratch: python recipes/train_switcher.py output_dir=runs/switcher
    collect.views=true collect.still_view=true seed=60000 model=mask fit.epochs=10 fit.batch_size=64 fit.lr=0.002
    fit.subsample=0.5 export_path=runs/switcher/switcher.pt (about 37 min of collection, 16 chunks of 363 MB, and
    33 min of fit on the 2-core machine). The committed file was made in steps that are the same run: the mask_switcher study
    collected the chunks (runs/s22/maskdata, the same command''s collection) and fitted epochs 1-5
    (docs/runs/families/mask_switcher/), release 0.8 resumed that epoch checkpoint for epochs 6-10 and exported
    with the command below (data_dir: the chunks; nothing collected). Not rebuilt from scratch byte for byte.'
  budget: 'switcher-only supervision, the vision and pose controllers frozen as shipped: 64k world-steps (128
    families worlds, seeds 60000-60127, x 500 steps, every 2nd step kept: 128,000 camera-steps with views and
    masks), driven by the vision file''s own switcher with StillViewGate; 10 epochs of half the camera-steps each;
    the controllers'' phase-2 budget (296k) is that of MV and SV+P, which have no switcher'
  chosen_on: 'validation worlds only. Open loop on the run''s selection camera-steps (4 worlds per map of
    random_room, hall, square, street, courtyard), by a rule written first; then the validation protocol (7 maps x
    30 x 500-step episodes, episodes running on after a loss) on seed 1000000 and on seed 1000001, against the
    release 0.7 under the rule in docs/runs/families/mask_alone/README.md (committed in 432094c, before
    either closed loop): fewer validation bars fail on both seeds (1 against 3 on each) and the 7-map mean Mean
    Error does not rise by more than 0.05 deg (2.28 -> 2.27 and 2.41 -> 2.31). No test map was evaluated before
    the choice'
  gate: Ours runs this switcher followed by StillViewGate (pamc_torchrl/modules/motion.py, 8 lags) and the pose
    side's LastSeenMemory with start_at_aim=True, as in releases 0.4-0.7; nothing else changed
  validation:
    ours_mean_error_deg:
      random_room: 2.37
      hall: 1.98
      square: 1.71
      street: 1.87
      courtyard: 2.73
      corridor: 3.07
      market: 2.2
      mean: 2.27
    ours_success_rate:
      random_room: 0.995
      hall: 0.998
      square: 0.994
      street: 0.99
      courtyard: 0.991
      corridor: 0.982
      market: 0.991
    gate_specificity:
      random_room: 0.975
      hall: 0.978
      square: 0.864
      street: 0.988
      courtyard: 0.925
      corridor: 0.925
      market: 0.909
    gate_recall:
      random_room: 0.971
      hall: 0.972
      square: 0.979
      street: 0.972
      courtyard: 0.974
      corridor: 0.914
      market: 0.973
    release_0_7_mean_error_deg:
      random_room: 2.3
      hall: 1.96
      square: 1.62
      street: 2.2
      courtyard: 2.61
      corridor: 3.08
      market: 2.2
      mean: 2.28
  confirmation_seed1000001:
    ours_mean_error_deg:
      random_room: 2.32
      hall: 2.17
      square: 1.61
      street: 1.71
      courtyard: 2.48
      corridor: 3.95
      market: 1.96
      mean: 2.31
    ours_success_rate:
      random_room: 0.996
      hall: 0.991
      square: 0.998
      street: 0.998
      courtyard: 0.994
      corridor: 0.969
      market: 0.996
    gate_specificity:
      random_room: 0.974
      hall: 0.976
      square: 0.849
      street: 0.983
      courtyard: 0.919
      corridor: 0.953
      market: 0.906
    gate_recall:
      random_room: 0.976
      hall: 0.979
      square: 0.983
      street: 0.966
      courtyard: 0.977
      corridor: 0.938
      market: 0.975
    release_0_7_mean_error_deg:
      random_room: 2.21
      hall: 2.1
      square: 1.6
      street: 2.91
      courtyard: 2.21
      corridor: 3.84
      market: 2.03
      mean: 2.41
  test_maps:
    protocol: make table (recipes/make_table.py resume=true; 10 x 500-step episodes per test map, seed 0, 4 cameras,
      80x80); evaluated once for this release, after every choice; docs/results.md
    row: Ours (vision_controller.pt + this switcher with StillViewGate + pose_controller.pt with LastSeenMemory)
    mean_error_deg:
      garden: 2.33
      urban_city: 2.06
      parking_deck: 2.79
      atrium: 3.71
      mean: 2.72
    success_rate:
      garden: 0.989
      urban_city: 0.999
      parking_deck: 0.965
      atrium: 0.956
      mean: 0.977
    gate_specificity:
      garden: 0.977
      urban_city: 0.992
      parking_deck: 0.978
      atrium: 0.819
    release_0_7_mean_error_deg:
      garden: 2.4
      urban_city: 3.3
      parking_deck: 2.46
      atrium: 2.31
      mean: 2.62
    release_0_7_success_rate:
      garden: 0.986
      urban_city: 0.93
      parking_deck: 0.983
      atrium: 0.988
      mean: 0.972
    release_0_7_gate_specificity:
      garden: 0.868
      urban_city: 0.996
      parking_deck: 0.901
      atrium: 0.671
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

# Shipped weight: how it was made (the command + commit rebuild it) and how it was chosen.
release:
  what: 'the switcher of Ours since release 0.9: EnsembleSwitcher(reduce=''min'') of two MaskSwitchers (pamc_torchrl/modules/switchers/;
    68k weights), each an encoder-decoder on the camera''s own 80x80 view that predicts the person''s pixels per 2x2 cell
    and says "visible" from their expected count; it says "visible" only when both do. Member 0: release 0.8''s switcher
    (checkpoints/members/mask_switcher.pt, byte for byte); member 1: the same fit with fit.count_weight=1.0
    (the count''s own log error in the loss). It reads no psi and no crop'
  moved_files:
    # The export (command, settings and summary below) records where member 0's file lay when it was made; the file
    # has since moved, the same bytes (summary.combined_with's sha256). To run the command again, name the new path.
    docs/runs/families/mask_alone/mask_switcher.pt: checkpoints/members/mask_switcher.pt
  rebuild: 'two commands at commit ec3b002 or later, from scratch: (1) release 0.8''s member, python recipes/train_switcher.py
    output_dir=runs/switcher collect.views=true collect.still_view=true seed=60000 model=mask fit.epochs=10 fit.batch_size=64
    fit.lr=0.002 fit.subsample=0.5 export_path=runs/switcher/mask_switcher.pt (docs/runs/families/mask_alone/release_0_8.yaml;
    about 70 min); (2) python recipes/train_switcher.py output_dir=runs/switcher_count data_dir=runs/switcher/data collect.views=true
    collect.still_view=true seed=60000 model=mask fit.epochs=10 fit.batch_size=64 fit.lr=0.002 fit.subsample=0.5 fit.count_weight=1.0
    combine_with_own=min combine_with=[runs/switcher/mask_switcher.pt] own_member=false export_path=runs/switcher_count/switcher.pt
    (the same camera-steps; 33 min of fit). The committed file: the command below, on the chunks of command (1)''s
    collection (runs/s22/maskdata) and the committed member 0; member 1 was fitted by that command without the
    combine_with arguments (runs/s25/count), and the command below re-exported it (nothing fitted again). Not rebuilt
    from scratch byte for byte.'
  budget: 'switcher-only supervision, the vision and pose controllers frozen as shipped: 64k world-steps (128 families
    worlds, seeds 60000-60127, x 500 steps, every 2nd step kept: 128,000 camera-steps with views and masks), driven by
    the vision file''s own switcher with StillViewGate, shared by both members; each member 10 epochs of half the camera-steps;
    the controllers'' phase-2 budget (296k) is that of MV and SV+P, which have no switcher'
  chosen_on: 'validation worlds only (docs/runs/families/count_loss/README.md). The count-loss member alone was run first
    under a rule committed before its fit (2c145eb) and failed it (square 0.867, mean +0.06). The min of the two was chosen
    open loop on the selection camera-steps (4 worlds per map of random_room, hall, square, street, courtyard), and its
    rule committed (6bfe25b) before its closed loop: on seeds 1000000 and 1000001 (7 maps x 30 x 500-step episodes, running
    on after a loss), no validation bar fails and the 7-map mean Mean Error rises by no more than 0.05 deg over release
    0.8. No test map was evaluated before the choice'
  gate: Ours runs this switcher followed by StillViewGate (pamc_torchrl/modules/switchers/gates/still_view.py, 8 lags) and the pose side's
    LastSeenMemory with start_at_aim=True, as in releases 0.5-0.8; nothing else changed
  validation:
    # each figure is its map's metrics.json (the mean: of the 7 maps' unrounded figures); tests/test_checkpoint_figures.py
    # checks them. make table's docs/runs/families/table/validation/ours_{map}/metrics.json reproduce the record
    record: docs/runs/families/count_loss/min_closed_loop/{map}.json
    previous_release_record: docs/runs/families/table/release_0_8_validation/ours_{map}/metrics.json
    ours_mean_error_deg:
      random_room: 2.38
      hall: 1.95
      square: 1.48
      street: 2.17
      courtyard: 2.54
      corridor: 2.84
      market: 2.27
      mean: 2.23
    ours_success_rate:
      random_room: 0.993
      hall: 0.998
      square: 1.0
      street: 0.979
      courtyard: 0.992
      corridor: 0.987
      market: 0.989
    gate_specificity:
      random_room: 0.988
      hall: 0.989
      square: 0.931
      street: 0.995
      courtyard: 0.967
      corridor: 0.96
      market: 0.954
    gate_recall:
      random_room: 0.964
      hall: 0.964
      square: 0.971
      street: 0.956
      courtyard: 0.97
      corridor: 0.894
      market: 0.963
    previous_release_mean_error_deg:
      random_room: 2.37
      hall: 1.98
      square: 1.71
      street: 1.87
      courtyard: 2.73
      corridor: 3.07
      market: 2.2
      mean: 2.27
  confirmation_seed1000001:
    record: docs/runs/families/count_loss/min_seed1000001/{map}.json
    previous_release_record: docs/runs/families/mask_alone/seed1000001/mask_{map}.json
    ours_mean_error_deg:
      random_room: 2.26
      hall: 2.22
      square: 1.67
      street: 2.5
      courtyard: 2.14
      corridor: 3.64
      market: 1.87
      mean: 2.33
    ours_success_rate:
      random_room: 0.998
      hall: 0.987
      square: 0.996
      street: 0.966
      courtyard: 1.0
      corridor: 0.977
      market: 0.999
    gate_specificity:
      random_room: 0.987
      hall: 0.985
      square: 0.927
      street: 0.993
      courtyard: 0.96
      corridor: 0.974
      market: 0.955
    gate_recall:
      random_room: 0.968
      hall: 0.969
      square: 0.974
      street: 0.949
      courtyard: 0.973
      corridor: 0.917
      market: 0.965
    previous_release_mean_error_deg:
      random_room: 2.32
      hall: 2.17
      square: 1.61
      street: 1.71
      courtyard: 2.48
      corridor: 3.95
      market: 1.96
      mean: 2.31
  test_maps:
    protocol: make table (recipes/make_table.py resume=true; 10 x 500-step episodes per test map, seed 0, 4 cameras, 80x80);
      evaluated once for this release, after every choice; docs/results.md
    row: Ours (vision_controller.pt + this switcher with StillViewGate + pose_controller.pt with LastSeenMemory)
    record: docs/runs/families/table/ours_{map}/metrics.json
    previous_release_record: docs/runs/families/mask_alone/test_maps/ours_{map}/metrics.json
    mean_error_deg:
      garden: 2.25
      urban_city: 2.0
      parking_deck: 2.66
      atrium: 2.4
      mean: 2.33
    success_rate:
      garden: 0.991
      urban_city: 1.0
      parking_deck: 0.966
      atrium: 0.985
      mean: 0.985
    gate_specificity:
      garden: 0.982
      urban_city: 0.998
      parking_deck: 0.989
      atrium: 0.919
    previous_release_mean_error_deg:
      garden: 2.33
      urban_city: 2.06
      parking_deck: 2.79
      atrium: 3.71
      mean: 2.72
    previous_release_success_rate:
      garden: 0.989
      urban_city: 0.999
      parking_deck: 0.965
      atrium: 0.956
      mean: 0.977
    previous_release_gate_specificity:
      garden: 0.977
      urban_city: 0.992
      parking_deck: 0.978
      atrium: 0.819
what: ensemble (min of the 1 learned switcher(s) of docs/runs/families/mask_alone/mask_switcher.pt and the mask
  switcher) (recipes/train_switcher.py) for the vision system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py output_dir=runs/s25/count data_dir=runs/s22/maskdata/data collect.views=true
  collect.still_view=true seed=60000 model=mask fit.epochs=10 fit.batch_size=64 fit.lr=0.002 fit.subsample=0.5 fit.count_weight=1.0
  combine_with_own=min combine_with=[docs/runs/families/mask_alone/mask_switcher.pt] own_member=false export_path=runs/s25/release/switcher.pt
commit: c38bf5fe618baaee7dbda4b06f901365fa9911ec
seed: 60000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s25/count
  data_dir: runs/s22/maskdata/data
  init_checkpoint: null
  export_path: runs/s25/release/switcher.pt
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
  combine_with_own: min
  combine_with:
  - docs/runs/families/mask_alone/mask_switcher.pt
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
    epochs: 10
    batch_size: 64
    lr: 0.002
    flip: true
    sliver_weight: 1.0
    false_seeing_weight: 1.0
    fraction_weight: 0.0
    mask_weight: 0.1
    count_weight: 1.0
    subsample: 0.5
  num_threads: 2
  progress: true
summary:
  budget:
    training_world_steps: 64000
    training_worlds: 128
    rounds: 1
    training_camera_steps_kept: 128000
    validation_worlds_per_map: 4
    collect_s: 96.9
    fit_s: 0.6
    fit_s_all_epochs: 1966.5
  best_epoch: 6
  validation_camera_steps:
    random_room:
      accuracy: 0.9923
      recall: 0.9927
      specificity: 0.986
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9805
      recall: 0.9839
      specificity: 0.9752
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.9977
      sliver_seeing: 0.1412
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9605
      recall: 0.9679
      specificity: 0.8746
      visible_fraction: 0.9202
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1869
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9557
      recall: 0.9367
      specificity: 0.9789
      visible_fraction: 0.5493
      specificity_fully_hidden: 0.9965
      sliver_seeing: 0.3333
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.9515
      recall: 0.9789
      specificity: 0.8276
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9629
      sliver_seeing: 0.5645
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
  - file: docs/runs/families/mask_alone/mask_switcher.pt
    sha256: a6a829d13408cf0ae501dfbee8d13257abce1790e59a9a466a6c9c85ffb672d9
  exported_validation_camera_steps:
    random_room:
      accuracy: 0.9918
      recall: 0.9911
      specificity: 1.0
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.0
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9762
      recall: 0.9704
      specificity: 0.9854
      visible_fraction: 0.6072
      specificity_fully_hidden: 0.9985
      sliver_seeing: 0.0824
      sliver_share: 0.1623
      camera_steps: 4000
    square:
      accuracy: 0.9578
      recall: 0.9606
      specificity: 0.9248
      visible_fraction: 0.9202
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1121
      sliver_share: 0.6708
      camera_steps: 4000
    street:
      accuracy: 0.9455
      recall: 0.9085
      specificity: 0.9906
      visible_fraction: 0.5493
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1771
      sliver_share: 0.0532
      camera_steps: 4000
    courtyard:
      accuracy: 0.94
      recall: 0.9432
      specificity: 0.9255
      visible_fraction: 0.8188
      specificity_fully_hidden: 0.9777
      sliver_seeing: 0.2258
      sliver_share: 0.2566
      camera_steps: 4000

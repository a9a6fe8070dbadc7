# The shipped switcher of release 0.7 (moved here from checkpoints/switcher_ensemble.yaml by release 0.8; its file, switcher_ensemble.pt, is no longer kept: the command below rebuilds it, see README.md).
# Shipped weight: how it was made (the command + commit rebuild it) and how it was chosen.
release:
  what: 'the switcher of Ours since release 0.7, the mean of four switchers (EnsembleSwitcher(reduce=mean)): checkpoints/vision_controller.pt''s
    own switcher (psi), 0.3''s round-2 crop switcher (families, seed 20000), 0.6''s room-run crop
    member (families_room, seed 20000) and this run''s crop switcher (families, seed 30000); each crop member a
    CropSwitcher (the view''s centre at 2x, own CNN + psi)'
  rebuild: 'one command at commit 4dc35c6 or later, the `command` below (about 64 min on the 2-core machine: collection
    1,971 s, fit 1,851 s; the committed file was exported to runs/s19/switcher and copied, its history and curve
    in docs/runs/families/four_members/); it reads the two combine_with files, which are committed (docs/runs/families/crop_switcher/round2/crop_switcher.yaml
    and docs/runs/families/room/switcher_ensemble.yaml say how each was made)'
  budget: 'switcher-only supervision, the vision and pose controllers frozen as shipped: 128k world-steps for each
    crop member (256 training worlds x 500 steps: seeds 20000+ on families and on families_room, seeds 30000+ on
    families), 384k in all; the controllers'' phase-2 budget (296k) is that of MV and SV+P, which have no switcher'
  chosen_on: 'validation worlds only: 30 x 500-step episodes per validation map, seed 1000000, episodes running
    on after a loss, paired per world against 0.6''s mean of three (docs/runs/families/four_members/README.md);
    no test map was evaluated before the choice'
  gate: Ours runs this switcher followed by StillViewGate (pamc_torchrl/modules/motion.py, 8 lags) and the pose
    side's LastSeenMemory with start_at_aim=True, as in releases 0.4-0.6; nothing else changed
  validation:
    ours_mean_error_deg:
      random_room: 2.3
      hall: 1.96
      square: 1.62
      street: 2.2
      courtyard: 2.61
      corridor: 3.08
      market: 2.2
      mean: 2.28
    ours_success_rate:
      random_room: 0.997
      hall: 0.998
      square: 0.998
      street: 0.979
      courtyard: 0.992
      corridor: 0.982
      market: 0.996
    gate_specificity:
      random_room: 0.95
      hall: 0.967
      square: 0.786
      street: 0.983
      courtyard: 0.864
      corridor: 0.925
      market: 0.851
    gate_recall:
      random_room: 0.965
      hall: 0.958
      square: 0.976
      street: 0.961
      courtyard: 0.984
      corridor: 0.887
      market: 0.96
    release_0_6_mean_error_deg:
      random_room: 2.3
      hall: 1.97
      square: 1.77
      street: 1.95
      courtyard: 2.73
      corridor: 3.87
      market: 2.25
      mean: 2.41
    release_0_6_success_rate:
      random_room: 0.997
      hall: 0.997
      square: 0.991
      street: 0.988
      courtyard: 0.991
      corridor: 0.964
      market: 0.996
  test_maps:
    protocol: make table (recipes/make_table.py resume=true; 10 x 500-step episodes per test map, seed 0, 4 cameras,
      80x80); evaluated once for this release, after every choice; docs/results.md
    row: Ours (vision_controller.pt + this switcher with StillViewGate + pose_controller.pt with LastSeenMemory)
    mean_error_deg:
      garden: 2.4
      urban_city: 3.3
      parking_deck: 2.46
      atrium: 2.31
      mean: 2.62
    success_rate:
      garden: 0.986
      urban_city: 0.93
      parking_deck: 0.983
      atrium: 0.988
      mean: 0.972
    gate_specificity:
      garden: 0.868
      urban_city: 0.996
      parking_deck: 0.901
      atrium: 0.671
    release_0_6_mean_error_deg:
      garden: 2.58
      urban_city: 3.22
      parking_deck: 2.49
      atrium: 2.31
      mean: 2.65
    release_0_6_success_rate:
      garden: 0.977
      urban_city: 0.935
      parking_deck: 0.984
      atrium: 0.986
      mean: 0.97
    release_0_6_gate_specificity:
      garden: 0.845
      urban_city: 0.997
      parking_deck: 0.904
      atrium: 0.732
members:
- what: the vision file's own switcher (LearnedSwitcher on psi)
  file: checkpoints/vision_controller.pt (head own)
- what: 0.3's round-2 crop switcher, trained on families
  file: docs/runs/families/crop_switcher/round2/crop_switcher.pt
  how_made: docs/runs/families/crop_switcher/round2/crop_switcher.yaml
- what: 0.6's crop member, trained on families_room
  file: docs/runs/families/room/switcher_ensemble.pt (members[1])
  how_made: docs/runs/families/room/switcher_ensemble.yaml
- what: this run's crop switcher, trained on families (seed 30000)
  file: this file (members[3])
  how_made: the command below
what: ensemble (mean of the vision file's own switcher, the 2 crop switcher(s) of docs/runs/families/crop_switcher/round2/crop_switcher.pt,
  docs/runs/families/room/switcher_ensemble.pt and the crop switcher) (recipes/train_switcher.py) for the vision
  system with SHA-256 e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413
command: python recipes/train_switcher.py collect.rounds=2 combine_with_own=mean combine_with=[docs/runs/families/crop_switcher/round2/crop_switcher.pt,docs/runs/families/room/switcher_ensemble.pt]
  seed=30000 output_dir=runs/s19/switcher export_path=runs/s19/switcher/switcher_ensemble.pt progress=false
commit: 4dc35c6e5886f02e271a6e83d7f0efdd369d7f8f
seed: 30000
settings:
  vision_checkpoint: checkpoints/vision_controller.pt
  pose_checkpoint: checkpoints/pose_controller.pt
  output_dir: runs/s19/switcher
  data_dir: null
  init_checkpoint: null
  export_path: runs/s19/switcher/switcher_ensemble.pt
  seed: 30000
  crop_feature_size: 256
  hidden_sizes:
  - 256
  - 256
  use_psi: true
  combine_with_own: mean
  combine_with:
  - docs/runs/families/crop_switcher/round2/crop_switcher.pt
  - docs/runs/families/room/switcher_ensemble.pt
  collect:
    scenario: families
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
    collect_s: 1971.3
    fit_s: 1851.2
    fit_s_all_epochs: 1850.8
  best_epoch: 9
  validation_camera_steps:
    random_room:
      accuracy: 0.9862
      recall: 0.9863
      specificity: 0.986
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.1
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.954
      recall: 0.9556
      specificity: 0.9516
      visible_fraction: 0.602
      specificity_fully_hidden: 0.9932
      sliver_seeing: 0.25
      sliver_share: 0.1709
      camera_steps: 4000
    square:
      accuracy: 0.9302
      recall: 0.934
      specificity: 0.8875
      visible_fraction: 0.92
      specificity_fully_hidden: 0.9904
      sliver_seeing: 0.162
      sliver_share: 0.675
      camera_steps: 4000
    street:
      accuracy: 0.9557
      recall: 0.9404
      specificity: 0.9732
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9927
      sliver_seeing: 0.4111
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.926
      recall: 0.9667
      specificity: 0.7442
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9184
      sliver_seeing: 0.7448
      sliver_share: 0.2627
      camera_steps: 4000
  own_switcher_validation:
    random_room:
      recall: 0.9873
      specificity: 0.9825
    hall:
      recall: 0.9767
      specificity: 0.9428
    square:
      recall: 0.9622
      specificity: 0.7437
    street:
      recall: 0.9334
      specificity: 0.9668
    courtyard:
      recall: 0.9838
      specificity: 0.7373
  combined_with:
  - file: docs/runs/families/crop_switcher/round2/crop_switcher.pt
    sha256: 6ea310c24c3a0062e352fb7b824812b647e719c98ee69292017cb120f0e1cfe0
  - file: docs/runs/families/room/switcher_ensemble.pt
    sha256: b3e9748ba3d8cfd9a3b574654bbcfee339c93b82af4b6e5ff50a8f255b1039db
  exported_validation_camera_steps:
    random_room:
      accuracy: 0.9908
      recall: 0.9906
      specificity: 0.993
      visible_fraction: 0.9285
      specificity_fully_hidden: 1.0
      sliver_seeing: 0.05
      sliver_share: 0.1399
      camera_steps: 4000
    hall:
      accuracy: 0.9653
      recall: 0.9738
      specificity: 0.9523
      visible_fraction: 0.602
      specificity_fully_hidden: 0.9962
      sliver_seeing: 0.261
      sliver_share: 0.1709
      camera_steps: 4000
    square:
      accuracy: 0.9442
      recall: 0.9519
      specificity: 0.8562
      visible_fraction: 0.92
      specificity_fully_hidden: 0.9904
      sliver_seeing: 0.2083
      sliver_share: 0.675
      camera_steps: 4000
    street:
      accuracy: 0.9557
      recall: 0.947
      specificity: 0.9657
      visible_fraction: 0.533
      specificity_fully_hidden: 0.9904
      sliver_seeing: 0.5222
      sliver_share: 0.0482
      camera_steps: 4000
    courtyard:
      accuracy: 0.9345
      recall: 0.9777
      specificity: 0.7415
      visible_fraction: 0.8173
      specificity_fully_hidden: 0.9351
      sliver_seeing: 0.8021
      sliver_share: 0.2627
      camera_steps: 4000

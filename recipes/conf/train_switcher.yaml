# A crop switcher for the shipped vision system (recipes/train_switcher.py).
# Schema and field docs: pamc_torchrl/training/switcher_training.py (TrainSwitcherConfig).
vision_checkpoint: checkpoints/vision_controller.pt   # psi comes from it; its own switcher drives while collecting
pose_checkpoint: checkpoints/pose_controller.pt
output_dir: runs/train_switcher
data_dir: null          # the data chunks' folder (null: output_dir/data); another run's: refit on its data
init_checkpoint: null   # a crop-switcher file to start the fit from (null: a fresh switcher)
export_path: checkpoints/crop_switcher.pt
seed: 20000             # training worlds seed + k * num_envs: none of phase 2's, far from the validation seed
model: crop             # crop: a CropSwitcher (the crop and psi) | mask: a MaskSwitcher (finds and counts the person's pixels in the view; needs collect.views=true)
crop_feature_size: 256
hidden_sizes: [256, 256]
use_psi: true           # the MLP reads psi (detached) beside the crop's features; false: the crop only
mask_channels: [8, 16, 32]   # model=mask: the widths of its full-, half- and quarter-resolution stages
combine_with_own: null  # mean | min | max: export an ensemble of the vision file's own switcher and the crop switcher
combine_with: []        # switcher files whose crop / mask switchers join that ensemble (between the own and this run's)
own_member: true        # false: leave the vision file's own switcher out of that ensemble (needs combine_with)
export_threshold: null  # the exported file's threshold (null: 0.5, at which the epoch is chosen); chosen closed loop on the validation protocol
num_threads: 2
progress: true

collect:
  scenario: families    # hall / square / street worlds, as phase 2 (families_room: with small rooms, the person close; the shipped third member)
  worlds: 128           # per round, one 500-step episode each
  rounds: 1             # > 1: round r is driven by the switcher fitted on rounds 0..r-1 (DAgger), then fit.epochs more
  dagger_driver: fitted # rounds > 0 driven by: fitted (the crop switcher so far) | exported (with combine_with_own: the ensemble)
  still_view: false     # the driving system with StillViewGate after its switcher (as in the shipped system); false: as the shipped switcher was collected
  num_envs: 8
  every: 2              # keep every 2nd step
  validation_scenarios: [random_room, hall, square, street, courtyard]   # the epoch is chosen here (a subset of the protocol's validation set; the round-2 switcher was chosen on it)
  validation_worlds: 4  # per validation map (seed 1000000)
  num_cameras: 4
  max_steps: 500
  crop_zoom: 2.0        # the crop: the centre half of the view at twice the pixels
  views: false          # true: also keep the full view and the person's mask per camera-step (a mask switcher's data; ~3.5x the disk)

fit:
  epochs: 6
  batch_size: 256
  lr: 0.0003
  flip: true            # mirror half of each batch left-right
  sliver_weight: 1.0    # weight of a hidden camera-step with some of the person's pixels in view (fully hidden: 1)
  false_seeing_weight: 1.0   # weight of a fully hidden camera-step the driving switcher called seeing
  fraction_weight: 0.0  # > 0: a fraction head regresses log(1 + mask fraction / label's line) beside the BCE, with this weight
  mask_weight: 0.1      # model=mask: weight of the per-cell BCE against the person's mask (summed over a view's cells), beside the label's BCE
  count_weight: 0.0     # model=mask: > 0 adds this times |log(1 + expected pixel count) - log(1 + true count)| (the count its label is read from)
  subsample: 1.0        # the share of the training camera-steps each epoch draws (anew each epoch)
  photometric: 0.0      # > 0: brightness / contrast / colour / noise / blur augmentation of the images at this strength (1: PhotometricAugment's ranges)

hydra:
  run:
    dir: ${output_dir}
  output_subdir: null
  job:
    chdir: false

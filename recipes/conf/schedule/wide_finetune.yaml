# Widening the shipped vision controller: DAgger (the learner drives, beta 0) from its weights on
# families_wide (the training families + low_room, open_lot, tall_rows: low ceilings, parked cars and
# partitions, rows of identical racks, dim light, low-contrast clothes), with photometric augmentation
# of the views (one draw per camera sequence) and the recovery stage's episodes (they run on after a
# loss, with aim kicks). Start it from weights:
#   python recipes/train_vision.py schedule=wide_finetune init_checkpoint=checkpoints/vision_controller.pt \
#       output_dir=runs/vision_wide
# best.pt is chosen on validation only: random_room and the validation generators office and car_park.
name: wide_finetune
stages:
  - name: dagger_wide
    note: "DAgger (beta 0) on families_wide with photometric augmentation, lr 5e-5, episodes that run on after a loss, aim kicks"
    settings:
      env: {scenario: families_wide, early_termination: false, aim_kick_probability: 0.01}
      dagger: {frames: 120000, beta_start: 0.0, beta_end: 0.0, lr: 5.0e-5, class_weighting: balanced, photometric: 1.0}
      switcher_loss: {coeff: 2.0}
      collector: {total_frames: 120000}
      eval: {scenarios: [random_room, office, car_park], every_iters: 300}

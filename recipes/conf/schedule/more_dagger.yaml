# The control of schedule=a2c_warmup: the same extra budget (72k world-steps) spent on more DAgger from the same
# weights, as the shipped controller's last stage (schedule=wide_finetune: the learner drives, beta 0, on
# families_wide with photometric augmentation, episodes that run on after a loss, aim kicks, lr 5e-5), with the
# same evaluation (validation only: random_room, office, car_park, every 150 updates):
#   .venv/bin/python recipes/train_vision.py schedule=more_dagger init_checkpoint=checkpoints/vision_controller.pt \
#       output_dir=runs/more_dagger progress=false
# The validation block that compares the two: recipes/conf/schedule/a2c_warmup.yaml's header.
name: more_dagger
stages:
  - name: dagger_more
    note: "DAgger (beta 0) on families_wide with photometric augmentation, lr 5e-5, 72k world-steps: a2c_warmup's budget"
    settings:
      env: {scenario: families_wide, early_termination: false, aim_kick_probability: 0.01}
      dagger: {frames: 72000, beta_start: 0.0, beta_end: 0.0, lr: 5.0e-5, class_weighting: balanced, photometric: 1.0}
      switcher_loss: {coeff: 2.0}
      collector: {rollout_steps: 20, total_frames: 72000}
      eval: {scenarios: [random_room, office, car_park], every_iters: 150}

# The phase-2 curriculum: `python recipes/train_vision.py schedule=full` (`make train-vision`).
# Each stage starts from the previous stage's final weights with a fresh optimiser; `settings`
# replace recipes/conf/train_vision.yaml's for that stage only. The budget (296k world-steps of
# DAgger) is that of the eight hand-chained runs behind the shipped weights, in four stages on
# today's random_room. The paper's gated A2C stage is not in it: from these weights it degraded
# the validation figures (Mean Error 1.99 -> 13.82 deg; docs/recipes.md), so it is a schedule of
# its own (schedule=a2c_finetune init_checkpoint=...).
name: full
stages:
  - name: dagger_oracle
    note: "DAgger from scratch: the VirtualTracker drives most camera-steps (beta 1 -> 0.1)"
    settings:
      dagger: {frames: 86000, beta_start: 1.0, beta_end: 0.1, lr: 3.0e-4, class_weighting: balanced}
      switcher_loss: {coeff: 2.0}
      collector: {total_frames: 86000}
  - name: dagger_handover
    note: "DAgger, the learner takes over (beta 0.1 -> 0), lr 1e-4"
    settings:
      dagger: {frames: 30000, beta_start: 0.1, beta_end: 0.0, lr: 1.0e-4, class_weighting: balanced}
      switcher_loss: {coeff: 2.0}
      collector: {total_frames: 30000}
  - name: dagger_learner
    note: "DAgger with the learner driving (beta 0)"
    settings:
      dagger: {frames: 60000, beta_start: 0.0, beta_end: 0.0, lr: 1.0e-4, class_weighting: balanced}
      switcher_loss: {coeff: 2.0}
      collector: {total_frames: 60000}
  - name: dagger_recovery
    note: "DAgger (beta 0) on episodes that run on after a loss, with aim kicks (a camera turned 30-90 deg away about every 100 of its steps)"
    settings:
      env: {early_termination: false, aim_kick_probability: 0.01}
      dagger: {frames: 120000, beta_start: 0.0, beta_end: 0.0, lr: 1.0e-4, class_weighting: balanced}
      switcher_loss: {coeff: 2.0}
      collector: {total_frames: 120000}

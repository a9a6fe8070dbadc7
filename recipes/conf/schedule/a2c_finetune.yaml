# The paper's phase 2 on top of a trained system: gated A2C on the vision-driven camera-steps + the
# switcher's BCE, one CNN pass per update. Start it from weights, e.g.
#   python recipes/train_vision.py schedule=a2c_finetune init_checkpoint=runs/train_vision_full/vision_system.pt \
#       output_dir=runs/a2c_finetune
# Measured from the DAgger weights of schedule=full (24k world-steps, lr 3e-5, validation set): Mean Error
# 1.99 -> 13.82 deg, Success Rate 0.997 -> 0.788, switcher accuracy 0.973 -> 0.605 (docs/recipes.md).
name: a2c_finetune
stages:
  - name: a2c
    note: "the paper's gated A2C + switcher BCE, lr 3e-5, on episodes that run on after a loss, with aim kicks"
    settings:
      env: {early_termination: false, aim_kick_probability: 0.01}
      dagger: {frames: 0}
      switcher_loss: {coeff: 2.0}
      optim: {lr: 3.0e-5}
      collector: {total_frames: 24000}

# The paper's phase 2 as a stage on top of the DAgger weights, with a critic warm-up and a decaying pull toward
# the start policy (issue 42). From checkpoints/vision_controller.pt, the value head has never been trained
# (DAgger does not train it); the plain A2C stage (schedule=a2c_finetune) sent its critic loss of about 15 through
# the shared LSTM and CNN and degraded validation 1.99 -> 13.82 deg. Here:
#   stage 0 (critic_warmup): the value head alone learns from the critic loss on the current policy's rollouts
#     (CNN, LSTM, action head and switcher frozen; the switcher's BCE is logged, not trained);
#   stage 1 (a2c): the paper's gated A2C (gamma 0.95, 20-step rollouts, entropy 0.001, gradient norm clipped at 50,
#     counted where the switcher chose vision) + SwitcherLoss on the same pass (reduced by TorchRL's _reduce_loss)
#     + ReferencePolicyLoss (a2c.regularizer=kl): KL(start || current) on the vision-driven camera-steps, start =
#     the policy as the joint updates begin, weight 1 decaying linearly to 0 over the first 24k of its 48k
#     world-steps (a2c.regularizer=imitation: DAgger's ImitationLoss instead).
# The reward is the env's, the paper's (clipped to [-1, 1]); the policy, value and entropy terms count where the
# switcher chose vision (the loss mask), GAE's returns sum each camera's rewards over all its steps.
# Both train on families_wide (the shipped controller's last training mix) with episodes that run on after a
# loss and aim kicks; eval and best.pt on validation only (random_room, office, car_park), never a test map.
#
# Measured (docs/runs/a2c_warmup/README.md): validation block 1.94 -> 1.96 deg, more_dagger 1.99; not shipped.
# The measured comparison, at equal extra budget (72k world-steps each) from the shipped vision controller:
#   .venv/bin/python recipes/train_vision.py schedule=a2c_warmup init_checkpoint=checkpoints/vision_controller.pt \
#       output_dir=runs/a2c_warmup progress=false
#   .venv/bin/python recipes/train_vision.py schedule=more_dagger init_checkpoint=checkpoints/vision_controller.pt \
#       output_dir=runs/more_dagger progress=false
# then the validation block (7 maps x 30 worlds, seed 1,000,000) for RUN in a2c_warmup more_dagger, the shipped
# system with only its vision controller replaced (the shipped switcher and gates; switcher_checkpoint=own instead
# scores the switcher this stage trained):
#   for MAP in random_room hall square street courtyard corridor market; do
#     .venv/bin/python recipes/evaluate.py env=sapien policy=ours system=checkpoints/system.yaml \
#         vision_checkpoint=runs/$RUN/vision_system.pt switcher_checkpoint=checkpoints/switcher.pt \
#         scenario=$MAP episodes=30 seed=1000000 early_termination=false max_steps=500 num_cameras=4 \
#         output_dir=runs/$RUN/validation/$MAP
#   done
# The baseline: the same loop without vision_checkpoint= and switcher_checkpoint= (output_dir=runs/shipped/validation/$MAP),
# on today's system file (checkpoints/vision_controller.yaml records mean 1.99 deg under release 0.10's). The curves over
# the stage (reward_vision, loss_critic, entropy, loss_switcher, reference_kl, eval_*_error_deg) are the columns
# of runs/a2c_warmup/metrics.csv.
name: a2c_warmup
stages:
  - name: critic_warmup
    note: "the value head alone on the DAgger policy's rollouts (everything else frozen), lr 2e-3, 24k world-steps"
    settings:
      env: {scenario: families_wide, early_termination: false, aim_kick_probability: 0.01}
      dagger: {frames: 0}
      a2c: {critic_warmup_frames: 24000, critic_warmup_lr: 2.0e-3, regularizer: none}
      loss: {gamma: 0.95, entropy_coeff: 0.001}
      optim: {max_grad_norm: 50.0}
      switcher_loss: {coeff: 2.0}
      collector: {rollout_steps: 20, total_frames: 24000}
      eval: {scenarios: [random_room, office, car_park], every_iters: 150}
  - name: a2c
    note: "gated A2C + switcher BCE + KL to the start policy (weight 1 -> 0 over 24k world-steps), lr 3e-5, 48k world-steps"
    settings:
      env: {scenario: families_wide, early_termination: false, aim_kick_probability: 0.01}
      dagger: {frames: 0}
      a2c: {critic_warmup_frames: 0, regularizer: kl, regularizer_coeff: 1.0, regularizer_decay: linear,
            regularizer_decay_frames: 24000}
      loss: {gamma: 0.95, entropy_coeff: 0.001}
      optim: {lr: 3.0e-5, max_grad_norm: 50.0}
      switcher_loss: {coeff: 2.0}
      collector: {rollout_steps: 20, total_frames: 48000}
      eval: {scenarios: [random_room, office, car_park], every_iters: 150}

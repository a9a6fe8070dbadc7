command: python recipes/train_vision.py schedule=a2c_warmup init_checkpoint=checkpoints/vision_controller.pt
  output_dir=/work/main/runs/a2c_warmup progress=false
commit: 85fc9a73facaa2c477bd78c5c91773dca4b7afcb
seed: 0
output_dir: /work/main/runs/a2c_warmup
stages:
- name: critic_warmup
  note: the value head alone on the DAgger policy's rollouts (everything else frozen),
    lr 2e-3, 24k world-steps
  changes:
    env:
      scenario: families_wide
      early_termination: false
      aim_kick_probability: 0.01
    dagger:
      frames: 0
    a2c:
      critic_warmup_frames: 24000
      critic_warmup_lr: 0.002
      regularizer: none
    loss:
      gamma: 0.95
      entropy_coeff: 0.001
    optim:
      max_grad_norm: 50.0
    switcher_loss:
      coeff: 2.0
    collector:
      rollout_steps: 20
      total_frames: 24000
    eval:
      scenarios:
      - random_room
      - office
      - car_park
      every_iters: 150
  seed: 0
  init_checkpoint: checkpoints/vision_controller.pt
  summary:
    iteration: 300
    frames: 24000
    camera_frames: 96000
    wall_time_s: 315.7
    frames_per_s: 76.02
    best_eval_error_deg: 6.775950449204278
- name: a2c
  note: gated A2C + switcher BCE + KL to the start policy (weight 1 -> 0 over 24k
    world-steps), lr 3e-5, 48k world-steps
  changes:
    env:
      scenario: families_wide
      early_termination: false
      aim_kick_probability: 0.01
    dagger:
      frames: 0
    a2c:
      critic_warmup_frames: 0
      regularizer: kl
      regularizer_coeff: 1.0
      regularizer_decay: linear
      regularizer_decay_frames: 24000
    loss:
      gamma: 0.95
      entropy_coeff: 0.001
    optim:
      lr: 3.0e-05
      max_grad_norm: 50.0
    switcher_loss:
      coeff: 2.0
    collector:
      rollout_steps: 20
      total_frames: 48000
    eval:
      scenarios:
      - random_room
      - office
      - car_park
      every_iters: 150
  seed: 1
  init_checkpoint: /work/main/runs/a2c_warmup/stages/00_critic_warmup/final.pt
  summary:
    iteration: 600
    frames: 48000
    camera_frames: 192000
    wall_time_s: 555.9
    frames_per_s: 86.35
    best_eval_error_deg: 7.075953396695357
frames: 72000
wall_time_s: 871.6
export: /work/main/runs/a2c_warmup/vision_system.pt

command: python recipes/train_vision.py schedule=more_dagger init_checkpoint=checkpoints/vision_controller.pt
  output_dir=/work/main/runs/more_dagger progress=false
commit: ee9b76aa65f12e26001c49d92d041d3d3cc5af8d
seed: 0
output_dir: /work/main/runs/more_dagger
stages:
- name: dagger_more
  note: 'DAgger (beta 0) on families_wide with photometric augmentation, lr 5e-5,
    72k world-steps: a2c_warmup''s budget'
  changes:
    env:
      scenario: families_wide
      early_termination: false
      aim_kick_probability: 0.01
    dagger:
      frames: 72000
      beta_start: 0.0
      beta_end: 0.0
      lr: 5.0e-05
      class_weighting: balanced
      photometric: 1.0
    switcher_loss:
      coeff: 2.0
    collector:
      rollout_steps: 20
      total_frames: 72000
    eval:
      scenarios:
      - random_room
      - office
      - car_park
      every_iters: 150
  seed: 0
  init_checkpoint: checkpoints/vision_controller.pt
  summary:
    iteration: 900
    frames: 72000
    camera_frames: 288000
    wall_time_s: 2161.2
    frames_per_s: 33.32
    best_eval_error_deg: 6.894262087792158
frames: 72000
wall_time_s: 2161.2
export: /work/main/runs/more_dagger/vision_system.pt

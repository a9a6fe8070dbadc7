command: python recipes/train_vision.py schedule=wide_finetune init_checkpoint=checkpoints/vision_controller.pt
  output_dir=/work/main/runs/vision_wide progress=false
commit: 9884da83ea18f2b3b1bfe88d146e14c92d2fdb3c
seed: 0
output_dir: /work/main/runs/vision_wide
stages:
- name: dagger_wide
  note: DAgger (beta 0) on families_wide with photometric augmentation, lr 5e-5, episodes
    that run on after a loss, aim kicks
  changes:
    env:
      scenario: families_wide
      early_termination: false
      aim_kick_probability: 0.01
    dagger:
      frames: 120000
      beta_start: 0.0
      beta_end: 0.0
      lr: 5.0e-05
      class_weighting: balanced
      photometric: 1.0
    switcher_loss:
      coeff: 2.0
    collector:
      total_frames: 120000
    eval:
      scenarios:
      - random_room
      - office
      - car_park
      every_iters: 300
  seed: 0
  init_checkpoint: checkpoints/vision_controller.pt
  summary:
    iteration: 1500
    frames: 120000
    camera_frames: 480000
    wall_time_s: 2239.1
    frames_per_s: 53.59
    best_eval_error_deg: 5.288495751428935
frames: 120000
wall_time_s: 2239.1
export: /work/main/runs/vision_wide/vision_system.pt

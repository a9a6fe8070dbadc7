# Shipped weight: how it was made (command + commit rebuild it) and how it was chosen.
release:
  what: 'vision controller + learned switcher of Ours (head=own): the families'' controller widened on families_wide'
  sha256: bc947fbd5658ee6f0cdc422c7b3d92b5fb22b80cfa89e3b58d5d348612214329
  rebuild: git checkout 9884da83ea18 && python recipes/train_vision.py schedule=wide_finetune init_checkpoint=checkpoints/vision_controller.pt
    output_dir=runs/vision_wide progress=false (37 min of training on the 2-core machine under load, 120k world-steps; make
    train's vision_wide stage)
  start_sha256: e334ef61908c2e6d4b47cc645f0247715da83a1d4ace9a819122104cf1e1f413  # the switcher's driver too
  start: 'checkpoints/vision_controller.pt at 9884da83ea18 (sha256 e334ef61908c2e6d..., the families'' controller of release
    0.9: schedule=full env.scenario=families at a50254505469)'
  chosen_on: 'validation only: final.pt over best.pt on the failure finder''s 80 validation worlds (office, car_park and
    six validation families, seed 4242: 3.91 -> 2.78 deg; docs/runs/vision_wide/README.md), then this validation block;
    no test map and no held-out generator read before the choice'
  validation:
    protocol: python recipes/evaluate.py env=sapien policy=ours system=<this system> scenario={map} episodes=30 seed=1000000
      early_termination=false (make table's validation block, the ours row; 500 steps, 4 cameras, 80x80)
    record: docs/runs/vision_wide/validation/{map}/metrics.json
    previous_release: 'release 0.9: 2.23 deg / 99.1 % (docs/results.md, validation worlds)'
    ours_mean_error_deg:
      random_room: 2.07
      hall: 1.79
      square: 1.46
      street: 2.11
      courtyard: 2.22
      corridor: 2.36
      market: 1.95
      mean: 1.99
    ours_success_rate:
      random_room: 1.0
      hall: 0.999
      square: 1.0
      street: 0.979
      courtyard: 0.994
      corridor: 0.997
      market: 0.996
  test_maps:
    protocol: make table's ours row alone at commit 8a4fa27 (recipes/make_table.py 'only=[ours]'
      'validation.scenarios=[]' 'fresh_draw.generators=[]'; 10 x 500-step episodes per test map, seed 0, 4 cameras,
      80x80); evaluated once for this release, after every choice
    record: docs/runs/vision_wide/test_maps/{map}/metrics.json
    previous_release: 'release 0.9: 2.33 deg / 98.5 % (docs/results.md)'
    ours_mean_error_deg:
      garden: 2.16
      urban_city: 2.07
      parking_deck: 2.04
      atrium: 1.90
      mean: 2.04
    ours_success_rate:
      garden: 0.995
      urban_city: 1.0
      parking_deck: 0.992
      atrium: 0.995
command: python recipes/train_vision.py schedule=wide_finetune init_checkpoint=checkpoints/vision_controller.pt output_dir=runs/vision_wide
  progress=false
commit: 9884da83ea18f2b3b1bfe88d146e14c92d2fdb3c
seed: 0
output_dir: runs/vision_wide
stages:
- name: dagger_wide
  note: DAgger (beta 0) on families_wide with photometric augmentation, lr 5e-5, episodes that run on after a loss, aim
    kicks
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
export: runs/vision_wide/vision_system.pt

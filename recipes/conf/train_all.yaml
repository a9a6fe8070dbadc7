# `make train` (recipes/train_all.py): every shipped weight from scratch, in order, resumable, one manifest.
# Each stage is the command of the shipped file's yaml (checkpoints/*.yaml), with this run's earlier exports
# as its inputs; {out} is output_dir. took_s: the stage's time here (2-core CPU, from those yamls).
output_dir: runs/train_all
python: .venv/bin/python
only: []                # run only these stages (their inputs must exist in output_dir)
export: false           # true: copy each stage's export (and its .yaml) to ships_as once all are done

stages:
  - name: pose          # phase 1: the pose controller (gated A2C + DAgger on the pose env), 1M world-steps
    recipe: train_pose
    args: [env.scenario=families, switcher.mode=occlusion, collector.max_wall_time_s=null, "output_dir={out}/pose",
           "checkpoint.export_path={out}/pose_controller.pt", progress=false]
    export: pose_controller.pt
    ships_as: checkpoints/pose_controller.pt
    took_s: 620
  - name: vision        # phase 2: vision controller + its own switcher, the four-stage DAgger curriculum, 296k world-steps
    recipe: train_vision
    args: [schedule=full, env.scenario=families, "pose_checkpoint={out}/pose_controller.pt", "output_dir={out}/vision",
           "checkpoint.export_path={out}/vision_families.pt", progress=false]
    export: vision_families.pt   # the families' controller: the switcher stages' driver and the start of vision_wide
    took_s: 4460
  - name: vision_wide   # the same controller widened: DAgger on families_wide with photometric views, 120k world-steps
    recipe: train_vision
    args: [schedule=wide_finetune, "init_checkpoint={out}/vision_families.pt", "pose_checkpoint={out}/pose_controller.pt",
           "output_dir={out}/vision_wide", "checkpoint.export_path={out}/vision_controller.pt", progress=false]
    export: vision_controller.pt
    ships_as: checkpoints/vision_controller.pt
    took_s: 2240
  - name: ablation_mv   # Table 1's MV row, same schedule and budget
    recipe: train_vision
    args: [schedule=full, model.head=mv, env.scenario=families, "pose_checkpoint={out}/pose_controller.pt",
           "output_dir={out}/ablation_mv", "checkpoint.export_path={out}/ablation_mv.pt", progress=false]
    export: ablation_mv.pt
    ships_as: checkpoints/ablation_mv.pt
    took_s: 5445
  - name: ablation_sv_p # Table 1's SV+P row
    recipe: train_vision
    args: [schedule=full, model.head=sv_p, env.scenario=families, "pose_checkpoint={out}/pose_controller.pt",
           "output_dir={out}/ablation_sv_p", "checkpoint.export_path={out}/ablation_sv_p.pt", progress=false]
    export: ablation_sv_p.pt
    ships_as: checkpoints/ablation_sv_p.pt
    took_s: 4400
  - name: switcher_member   # the shipped switcher's member 0: a MaskSwitcher on 64k world-steps of views and masks
    recipe: train_switcher
    args: ["vision_checkpoint={out}/vision_families.pt", "pose_checkpoint={out}/pose_controller.pt",
           "output_dir={out}/switcher", collect.views=true, collect.still_view=true, seed=60000, model=mask,
           fit.epochs=10, fit.batch_size=64, fit.lr=0.002, fit.subsample=0.5,
           "export_path={out}/switcher_member.pt", progress=false]
    export: switcher_member.pt
    ships_as: checkpoints/members/mask_switcher.pt
    took_s: 4100
  - name: switcher      # member 1 (the pixel-count loss) on the same camera-steps, exported as the min of the two
    recipe: train_switcher
    args: ["vision_checkpoint={out}/vision_families.pt", "pose_checkpoint={out}/pose_controller.pt",
           "output_dir={out}/switcher_count", "data_dir={out}/switcher/data", collect.views=true,
           collect.still_view=true, seed=60000, model=mask, fit.epochs=10, fit.batch_size=64, fit.lr=0.002,
           fit.subsample=0.5, fit.count_weight=1.0, combine_with_own=min, "combine_with=[{out}/switcher_member.pt]",
           own_member=false, "export_path={out}/switcher.pt", progress=false]
    export: switcher.pt
    ships_as: checkpoints/switcher.pt
    took_s: 1970

hydra:
  run:
    dir: ${output_dir}
  output_subdir: null
  job:
    chdir: false

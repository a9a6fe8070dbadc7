# `make table`: every row of the paper's Table 1 (and the extra rows) on the four held-out test maps,
# and the learned rows on the validation worlds, reported apart (pamc_torchrl/evaluation/protocol.py).
# Schema and field docs: recipes/make_table.py (MakeTableConfig, RowSpec, ValidationSettings).
maps: [garden, urban_city, parking_deck, atrium]   # held-out test maps: evaluated once per release, never for a choice
episodes: 10            # parallel worlds per (row, map), one episode each, same seed for every row
max_steps: 500          # the paper's episode length
seed: 0
num_cameras: 4
workers: 2              # evaluations running at once (one process each)
output: docs/results    # writes docs/results.md, .csv, .png
runs_dir: runs/make_table
heartbeat_s: 30         # progress line while evaluations run
python: .venv/bin/python
resume: false           # reuse runs_dir/<row>_<map>/metrics.json when its settings and the row's weight files (SHA-256) match
skip: {}                # rows not run, name: reason (listed as not available)
only: []                # run only these rows (e.g. only=[tld,oracle]); empty: all
scenario_modules: []     # modules (or .py files) that register extra maps: maps=[garden,urban_city,my_map]

validation:             # where choices are made: seeds training never draws, three families (courtyard, corridor, market) it never draws
  scenarios: [random_room, hall, square, street, courtyard, corridor, market]   # empty: no validation part
  seed: 1000000
  episodes: 30          # as the selection protocol (10 moved a world's figure by up to 1.8x)
  early_termination: false  # episodes run on after a loss, as on the test maps
  rows: [ours, sv, gt_gate]   # what the release bars read; add mv, sv_p for the ablations (25 more evaluations)

fresh_draw:             # the test of generalisation: new worlds each release from held-out generators, evaluated once after the choice
  generators: [container_yard, hedge_park, platform, rack_hall, shop_floor, wood]   # pamc_torchrl.world.generators.HELD_OUT; empty: no block
  worlds: 120           # in all (20 per generator), 500 steps, running on after a loss
  seed: null            # null: derived from the release commit (protocol.fresh_draw_seed); a number: those worlds again
  batch_worlds: 10      # SAPIEN worlds at a time

rows:
  - {name: ours, label: Ours, env: sapien,
     requires: [checkpoints/system.yaml, checkpoints/vision_controller.pt, checkpoints/pose_controller.pt, checkpoints/switcher.pt],
     args: {system: checkpoints/system.yaml},
     note: "the full system as checkpoints/system.yaml names it: vision controller + switcher + pose controller with LastSeenMemory; the switcher is the min of two mask switchers that count the person's pixels in the camera's own view (checkpoints/switcher.yaml), reading dim views brightened (auto gain), followed by StillViewGate (a camera whose view is the same as one of its last 8 is blind); with nobody called seeing, a still camera whose pixels change gives the memory its estimate (MotionCue)"}
  - {name: sv, label: SV, env: sapien, requires: [checkpoints/system.yaml, checkpoints/vision_controller.pt, checkpoints/switcher.pt],
     args: {system: checkpoints/system.yaml},
     note: "single view: each camera's own vision controller only (the full system's vision controller, not trained separately)"}
  - {name: mv, label: MV, env: sapien, requires: [checkpoints/ablation_mv.pt],
     note: "multi view: all cameras' vision features fused by a one-layer Bi-GRU, no switcher; the full system's phase-2 schedule (train_vision.py schedule=full env.scenario=families model.head=mv, 296k world-steps, equal budget) but imitating on every camera-step"}
  - {name: sv_p, label: SV+P, env: sapien, requires: [checkpoints/ablation_sv_p.pt],
     note: "own vision features + the other cameras' poses (one-layer Bi-GRU), fused by an FC layer, no switcher; trained as MV"}
  - {name: tld, episodes: 4, label: TLD, env: sapien,
     note: "OpenCV TLD (the paper's) + heuristic controller, ground-truth box at the first frame only"}
  - {name: csrt, episodes: 4, label: CSRT, env: sapien,
     note: "OpenCV CSRT (closest available to the paper's BACF) + heuristic controller"}
  - {name: kcf, episodes: 4, label: KCF, env: sapien, note: "OpenCV KCF + heuristic controller"}
  - {name: mil, episodes: 4, label: MIL, env: sapien, note: "OpenCV MIL + heuristic controller"}
  - {name: dasiamrpn, label: DaSiam, env: sapien, evaluable: false,
     unavailable: "OpenCV's DaSiamRPN needs ONNX weight files that cannot be downloaded on these machines"}
  - {name: gt_gate, label: "Ours (GT gate)", env: sapien, reference: true,
     requires: [checkpoints/system.yaml, checkpoints/vision_controller.pt, checkpoints/pose_controller.pt, checkpoints/switcher.pt],
     args: {system: checkpoints/system.yaml},
     note: "ours with the ground-truth visibility as the switcher (with LastSeenMemory, as Ours; the system's switcher runs for its accuracy)"}
  - {name: oracle, label: Oracle, env: pose, reference: true,
     note: "VirtualTracker (ground truth) on every camera: the upper bound"}
  - {name: triangulation, label: Triangulation, env: pose, reference: true,
     note: "phase-1 gate: 1-3 random blind cameras steer to the least-squares intersection of the seeing cameras' rays (with the aim-height plane and the distance their zoom implies); seeing cameras follow the VirtualTracker"}
  - {name: random, label: Random, env: pose, reference: true,
     note: "phase-1 gate: 1-3 random blind cameras act uniformly at random; seeing cameras follow the VirtualTracker"}

hydra:
  run:
    dir: ${runs_dir}
  output_subdir: null
  job:
    chdir: false

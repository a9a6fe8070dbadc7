# Failure finder (recipes/find_failures.py): the shipped system on many worlds over wide factor ranges.
# Schema: recipes/find_failures.py (FindFailuresConfig).
generators: [office, car_park,                           # validation generators: never trained on, chosen on
             low_room, open_lot, tall_rows,                 # wide generators training may draw
             hall, square, street, courtyard, corridor, market]   # the validation families
             # the held-out generators (shop_floor, hedge_park, platform, rack_hall, container_yard, wood) are left
             # out: reading them would make them validation; make table's fresh-draw block runs them once a release
worlds: 110             # in all, split evenly over the generators (at least one each)
max_steps: 500
seed: 4242              # batch i of a generator runs with seed + i
num_cameras: 4
batch_worlds: 10        # SAPIEN worlds in parallel (one process; each batch is cached in output_dir/runs/)
output_dir: runs/find_failures
scenario: null          # your map (a name or a .yaml/.json file): sweep perturb around it instead of generators
perturb: {}             # factor: [values] (camera_height_scale, light_scale, sun_elevation_deg, clothing_contrast, person_height_m)
pose_env: true          # also the pose env on the same worlds (occlusion labels, pose controller + LastSeenMemory)
gt_gate: false          # also ours with the ground-truth gate (one more SAPIEN run of the same worlds)
sv: false               # also SV, the vision controller alone on every camera (one more SAPIEN run)
worst: 6                # worst worlds drawn in worst_worlds.png
frame_every: 25         # steps between the kept camera images (the worst worlds' pictures are drawn from them)
system: checkpoints/system.yaml   # the system that runs (its parts and settings; pamc_torchrl.load_system)
num_threads: 2
progress: true
scenario_modules: []     # modules (or .py files) that register your maps

hydra:
  run:
    dir: ${output_dir}
  output_subdir: null
  job:
    chdir: false

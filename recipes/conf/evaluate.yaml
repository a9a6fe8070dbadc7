# Evaluation of the phase-1 gated system (recipes/evaluate.py).
# Schema and field docs: pamc_torchrl/training/config.py (EvaluateConfig).
policy: pose            # pose | oracle | hold_still | random | triangulation (what drives the blind cameras); ours | sv | gt_gate | mv | sv_p (env=sapien)
                        # or tld | csrt | kcf | mil (env=sapien): a two-stage tracker drives every camera
env: pose               # pose | sapien
scenario: garden        # garden | urban_city | random_room
episodes: 20            # parallel worlds, one episode each
seed: 0
num_cameras: 4
max_steps: 500
system: checkpoints/system.yaml   # policy=ours / gt_gate / sv: the system file (its parts and settings); the null settings below take its values, set ones override them
checkpoint: null        # the pose controller (policy=pose, ours, gt_gate); null: the system file's
vision_checkpoint: null # a vision-system file in place of the system file's (its own switcher then, unless switcher_checkpoint); mv / sv_p: null = checkpoints/ablation_{policy}.pt
switcher_checkpoint: null   # a switcher file (recipes/train_switcher.py) in place of the system file's; own: the vision file's own
output_dir: runs/evaluate/${policy}_${env}_${map_label:${scenario}}_n${num_cameras}_s${seed}   # map_label: a map file's stem
device: cpu
num_threads: 1
record: null            # PATH.rrd: rerun recording of the first episode (world 0); open with `rerun PATH.rrd`
video: null             # PATH.mp4: camera mosaic of the first episode
early_termination: null # null: the map's default (random_room ends episodes once < 2 cameras track; test maps never)
scenario_modules: []     # modules (or .py files) that register your maps; scenario= may also be a map file (.yaml/.json)
pose_memory: null       # true: when no camera has seen for 3 steps, aim all at the last seen target moved on (pose side only); null: the system file's for ours / gt_gate, off otherwise
consensus_deg: null     # policy=ours: a camera called seeing this many degrees off the other seeing cameras' target estimate is relabelled blind; null: off
still_view: null        # policy=ours: a camera called seeing whose view is the same as one of its last still_view_lags is relabelled blind (StillViewGate); null: the system file's, false: off, true: on
still_view_share: null  # the view counts as the same when at most this share of its pixels changed; null: the system file's (else 0.0)
still_view_lags: null   # the steps back the view is compared with, e.g. [1, 2]; null: the system file's (else 1 to 8)
memory_start_at_aim: null # with pose_memory: start each episode from the point the cameras aim at (false: from nothing); null: the system file's (else true)
onset_steps: null        # policy=ours: a camera is seeing only from this many consecutive seeing labels on (OnsetGate, after the still-view gate); null: off
memory_after_horizon: null # with pose_memory: who drives once nobody has seen the person for longer than the memory's horizon: pose (the pose controller) | vision (ours / gt_gate) | search (zoom out, level, pan); null: the system file's (else pose)
memory_motion_cue_pixels: null # ours / gt_gate: nobody called seeing, a still camera with this many changed pixels gives the memory its estimate (MotionCue); 0: off; null: the system file's
memory_track_prior_weight: null # with the memory: the weight of the point it expected in its estimate (a lone far ray's depth); 0: off; null: the system file's (phase-1 policies: 0)
memory_zoom_is_minimum_range: null # with the memory: a seeing camera's zoom says how far the person is at least (true) or how far they are (false); null: the system file's (phase-1 policies: false)
switcher_threshold: null # env=sapien: the learned switcher says visible above this probability; null: the system file's (else the one in the switcher's file)

switcher:
  mode: episode         # at each reset 1..N-1 random cameras are blind
  min_blind: 1
  max_blind: null       # null = num_cameras - 1
  see_probability: 0.5

hydra:
  run:
    dir: ${output_dir}
  sweep:
    dir: runs/evaluate/multirun
    subdir: ${hydra.job.num}
  output_subdir: null
  job:
    chdir: false

# Phase 1: pose controller on PoseTrackingEnv with gated A2C (recipes/train_pose.py).
# Schema and field docs: pamc_torchrl/training/config.py (TrainPoseConfig).
seed: 0
output_dir: runs/train_pose
resume: false
device: cpu
num_threads: 1          # torch CPU threads; the machine is shared, 1 thread avoids oversubscription
progress: true
scenario_modules: []     # modules (or .py files) that register your maps (imported here and in every worker)

env:
  kind: pose
  scenario: random_room
  num_envs: 64          # parallel worlds: small batches, many updates (what matters on 2 CPU cores)
  num_cameras: 4
  max_steps: 500

switcher:
  mode: episode         # authors' scheme: at each reset 1..N-1 random cameras are blind
  min_blind: 1
  max_blind: null       # null = num_cameras - 1
  see_probability: 0.5  # step mode only
  false_seeing:          # occlusion mode only: false "seeing" episodes as a learned switcher makes them
    enabled: false
    start_on_loss: 0.5    # probability of one on the step a camera loses the target (the label lags)
    start_probability: 0.03   # on any other hidden camera-step
    short_mean_steps: 2.0
    long_mean_steps: 60.0     # a vision controller staring at a distractor
    long_fraction: 0.1
    drift: 0.2            # per-step probability of a random action (else keep still)

model:
  embed_size: 128
  hidden_size: 128      # Bi-GRU hidden size per direction (authors: 128)
  head_size: 128
  num_points: 8         # egocentric readout points (0 = heads on the Bi-GRU features only)
  share_zoom: false     # keep the cameras' zoom (a depth cue in metres) out of the Bi-GRU
  ray_readout: true     # target estimate from the seeing cameras' optical axes, read out by every camera
  lean_policy_head: true   # action head on the readouts + own label/pitch/zoom only (generalises better)
  triangulation_readout: true  # least-squares intersection of the seeing cameras' axes, read out by every camera
  zoomed_readout: true  # readout angles also times the zoom (a turn is a fixed angle divided by the zoom)
  zoom_range_readout: true  # the triangulation readout reads a seeing camera's zoom as its range (the reward's zoom rule)

loss:
  gamma: 0.9            # authors
  lmbda: 1.0            # n-step returns over the 20-step rollout, as the authors' A3C
  entropy_coeff: 0.01   # authors
  critic_coeff: 0.5
  normalize_advantage: true
  loss_critic_type: l2

imitation:              # DAgger term (not in the paper): NLL of the VirtualTracker's action on the
  coeff: 5.0            # blind cameras, decaying linearly to final_coeff. 0 = plain gated A2C, which
  final_coeff: 5.0      # stays at "keep still" for the whole 10-minute budget (see the issue note)
  decay_frames: 1000000

auxiliary:              # not in the paper: regress the ray readout's target estimate on gt_target_position
  target_coeff: 1.0     # (privileged ground truth in the loss only, never an input)

optim:
  lr: 2.0e-3            # authors: 1e-3; 2e-3 learns faster with the small batches
  lr_final_fraction: 0.1  # linear decay to 2e-4 at the end
  max_grad_norm: 50.0
  eps: 1.0e-5

collector:
  rollout_steps: 20     # authors
  total_frames: 1000000 # world-steps (x num_cameras camera-steps)
  max_wall_time_s: 600  # the 10-minute budget (training + periodic evaluation)
  backend: single       # single | multiprocess | ray (pamc_torchrl/training/collectors.py)
  num_workers: 2        # multiprocess / ray: env workers, each with env.num_envs worlds
  worker_threads: 1     # torch threads per worker process
  ray_address: null     # null: start a local Ray cluster; "auto" or "ray://head:10001": join one
  ray_num_cpus: 1.0     # per Ray worker
  ray_num_gpus: 0.0     # per Ray worker (1 for a SAPIEN worker on a GPU node)
  ray_memory_gib: 2.0   # per Ray worker

eval:                   # validation: best.pt is chosen here, never on the test maps (garden, urban_city)
  every_iters: 100
  scenarios: [random_room]   # worlds drawn from eval.seed, not the training worlds (seed + iteration)
  episodes: 8
  max_steps: 500
  num_cameras: 4
  seed: 1000000

checkpoint:
  every_iters: 100
  export_path: null     # e.g. checkpoints/pose_controller.pt

hydra:
  run:
    dir: ${output_dir}
  output_subdir: .hydra
  job:
    chdir: false

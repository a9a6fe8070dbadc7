# `make demo`: the virtual tracker (ground-truth upper bound) on the held-out maps, pose env.
scenarios: [garden, urban_city]
num_envs: 8        # episodes per map, run as parallel worlds
num_cameras: 4
max_steps: 500
seed: 0
hydra:
  run:
    dir: outputs/demo/${now:%Y-%m-%d_%H-%M-%S}

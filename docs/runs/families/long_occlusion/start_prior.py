"""Where the cameras point at an episode start: the point their axes meet against the person and the set's middle.

The pose env draws the same worlds as the rendered one for a seed and batch size; 30 validation worlds per map,
seed 1e6 (the protocol's). Errors as the Mean Error's, (|pitch| + |yaw|) / 2, averaged over the cameras.
python docs/runs/families/long_occlusion/start_prior.py
"""
import torch

from pamc_torchrl.envs import PoseTrackingEnv, keys as K
from pamc_torchrl.evaluation.protocol import VALIDATION_SCENARIOS, VALIDATION_SEED
from pamc_torchrl.modules.baselines import TYPICAL_AIM_HEIGHT_M, triangulate_poses
from pamc_torchrl.world.geometry import direction_angles_deg, wrap_deg

for scenario in VALIDATION_SCENARIOS:
    env = PoseTrackingEnv(scenario, num_envs=30, num_cameras=4, seed=VALIDATION_SEED)
    td = env.reset()
    pose = td[K.POSE]
    truth = td[K.GT_TARGET_POSITION].clone()
    truth[..., 2] = TYPICAL_AIM_HEIGHT_M
    cams = pose[..., :3]

    def error(point):
        p_true, y_true = direction_angles_deg(cams, truth[..., None, :])
        p_guess, y_guess = direction_angles_deg(cams, point[..., None, :])
        return (((p_true - p_guess).abs() + wrap_deg(y_true - y_guess).abs()) / 2).mean(-1)

    met = triangulate_poses(pose, torch.ones(pose.shape[:-1]), reward=env.config.reward,
                            zoom_range=env.config.rig.zoom_range)
    middle = cams.mean(-2).clone()
    middle[..., 2] = TYPICAL_AIM_HEIGHT_M
    print(f"{scenario:12s} cameras' own start error {float(td[K.GT_ERROR].abs().mean(-1).mean()):.1f} deg; "
          f"aimed at where their axes meet {float(error(met).mean()):.1f} ({float((met - truth).norm(dim=-1).median()):.1f} m "
          f"off, median); at the set's middle {float(error(middle).mean()):.1f}; person hidden from every camera at "
          f"the start: {int((~td[K.GT_VISIBLE][..., 0].any(-1)).sum())} of 30")

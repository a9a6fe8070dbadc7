import json, sys, time, torch
from pamc_torchrl.training.phase2 import load_vision_system
from pamc_torchrl.evaluation import (make_base_env, make_tracking_env, tracking_metrics, switcher_accuracy,
                                     valid_step_mask)
from pamc_torchrl.training.checkpoint import load_pose_controller
from pamc_torchrl.modules.systems import make_vision_actor, make_pose_actor, freeze
from pamc_torchrl.modules import SwitchGatedPolicy, LastSeenMemory, GroundTruthSwitcher
from tensordict.nn import set_interaction_type, InteractionType, TensorDictSequential
torch.set_num_threads(1)
vision, switcher, data = load_vision_system("/work/run14/runs/families/vision_system.pt", head="own")
pose, _ = load_pose_controller("/work/run14o/runs/pose_occlusion/pose_controller.pt"); freeze(pose)
variants = json.loads(sys.argv[3])
for scen in sys.argv[2].split(","):
  for name, kw in variants.items():
    gate = kw.pop("gate", "ours")
    base = make_base_env("sapien", scen, num_envs=int(sys.argv[1]), num_cameras=4, max_steps=500, seed=1000000,
                         resolution=tuple(vision.config.image_size), shader=data["config"]["env"].get("shader", "minimal"), shadows=bool(data["config"]["env"].get("shadows", False)), early_termination=False)
    side = make_pose_actor(pose)
    if kw.get("memory", True):
        kw.pop("memory", None); side = LastSeenMemory.from_env(base, side, **kw)
    vis = make_vision_actor(vision)
    policy = SwitchGatedPolicy(vis, switcher, side) if gate == "ours" else SwitchGatedPolicy(TensorDictSequential(vis, switcher), GroundTruthSwitcher(), side)
    env = make_tracking_env(base, policy); t = time.time()
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        ro = env.rollout(500, policy, break_when_any_done=False)
    env.close()
    m = tracking_metrics(ro)
    print(scen, name, round(m["mean_error_deg"], 3), round(m["success_rate"], 3), {k: round(v["mean_error_deg"], 2) for k, v in m["per_controller"].items()}, round(time.time()-t), flush=True)
    from pamc_torchrl.envs import keys as K
    lab = ro[K.SWITCH_LABEL][..., 0] > 0.5
    none_ = ~lab.any(-1)
    err = ro[K.GT_ERROR].abs().amax(-1)  # B,T,N
    vis = ro[K.GT_VISIBLE][..., 0]
    print("  all-zero world-steps", round(none_.float().mean().item(), 3), "err there", round(err[none_].mean().item(), 2),
          "err elsewhere", round(err[~none_].mean().item(), 2), "gt any visible there", round(vis.any(-1)[none_].float().mean().item(), 3))
    if "target_memory" in ro.keys():
        mem = ro["target_memory"]; tgt = ro["gt_target_position"]
        d = (mem[..., :2] - tgt[..., :2]).norm(dim=-1)
        seen = ~none_
        print("  memory pos error m: seen", round(d[seen].mean().item(), 2), "unseen", round(d[none_].mean().item(), 2))

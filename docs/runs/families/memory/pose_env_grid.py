import json, sys, torch
from pamc_torchrl.evaluation.runners import evaluate_gated_system
from pamc_torchrl.training.checkpoint import load_pose_controller
from pamc_torchrl.modules import make_pose_actor, TriangulationController
from pamc_torchrl.modules.memory import LastSeenMemory
torch.set_num_threads(1)
P = {"occl": "/work/run14o/runs/pose_occlusion/pose_controller.pt", "shipped": "checkpoints/pose_controller.pt"}
def side(name, mem, **kw):
    def f(env):
        s = make_pose_actor(load_pose_controller(P[name])[0])
        return LastSeenMemory.from_env(env, s, **kw) if mem else s
    return f
configs = {"occl": side("occl", False)}
for a in (0.3, 0.1):
    for h in (25, 50, 150):
        configs[f"a{a}_h{h}"] = side("occl", True, smoothing=a, horizon_steps=h)
eps = int(sys.argv[1])
for scen in sys.argv[2:]:
    row = {}
    for name, f in configs.items():
        m = evaluate_gated_system(f, scen, episodes=eps, num_cameras=4, seed=1000000, max_steps=500, env_kind="pose",
                                  switcher_mode="occlusion", early_termination=False)
        pc = m["per_controller"]["pose"]
        row[name] = (round(pc["mean_error_deg"], 2), round(m["blind_by_seeing"].get(0, {}).get("mean_error_deg", float("nan")), 1))
    print(scen, eps, json.dumps(row), flush=True)

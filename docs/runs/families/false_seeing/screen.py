"""Screen: Ours on the first N validation worlds of a map (seed 1e6), a pose file, a consensus threshold (or none).

python docs/runs/families/false_seeing/screen.py N MAP POSE DEG|none
"""
import sys, json, torch
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import ConsensusGateSpec, GatesSpec, MemorySpec, SwitcherSpec, SystemSpec
torch.set_num_threads(1)
n, scen, pose, cons = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
cons = None if cons == "none" else float(cons)
# the study's switcher file (no longer shipped; docs/runs/families/four_members/README.md rebuilds it),
# ConsensusGate at cons degrees (none: off), LastSeenMemory on the pose side
system = SystemSpec(vision="checkpoints/vision_controller.pt", pose=pose,
                    switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"),
                    gates=GatesSpec(consensus=None if cons is None else ConsensusGateSpec(threshold_deg=cons)),
                    memory=MemorySpec())
m = evaluate_system("ours", system, scen, episodes=n, seed=1000000, max_steps=500, num_cameras=4,
                    early_termination=False)
print(json.dumps({"map": scen, "pose": pose, "consensus": cons, "n": n, "me": round(m["mean_error_deg"], 3),
                  "sr": round(m["success_rate"], 4), "spec": round(m["switcher_specificity"], 3),
                  "gate_spec": round(m["gate_specificity"], 3), "gate_recall": round(m["gate_recall"], 3)}), flush=True)

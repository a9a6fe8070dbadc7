"""The shipped system on MAP's 30 validation worlds; light keys for all worlds, images for WORLDS (frames.py draws them).
python docs/runs/families/search/rollout_worlds.py MAP 25,16 OUT.pt"""
import sys, torch
sys.path.insert(0, "docs/runs/families/temporal")
from _rollout import shipped_rollout
from pamc_torchrl.envs import keys as K
from pamc_torchrl.modules.memory import MEMORY_KEY
scen = sys.argv[1]; worlds = [int(w) for w in sys.argv[2].split(",")]; out = sys.argv[3]
metrics, ro = shipped_rollout(30, scen)
light = ro.select(("next", "done"), K.SWITCH_LABEL, K.SWITCH_PROB, K.GT_VISIBLE, K.GT_VISIBLE_FRACTION, K.GT_IN_VIEW, MEMORY_KEY,
                  ("next", K.GT_TARGET_POSITION), K.POSE, ("next", *K.POSE), ("next", *K.GT_ERROR), K.CONTROLLER, K.ACTION, K.GT_DISTANCE, strict=False)
pix = ro[K.PIXELS][worlds].clone()
torch.save({"metrics": metrics, "ro": light, "pixels": pix, "worlds": worlds}, out)
print(metrics["mean_error_deg"], [metrics["per_world"]["mean_error_deg"][w] for w in worlds])

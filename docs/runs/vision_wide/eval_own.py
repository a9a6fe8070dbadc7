"""The in-training validation of train_vision (random_room, office, car_park; 4 worlds x 300 steps, seed 1,000,000;
the vision file's own switcher) for any vision-system file:  python eval_own.py FILE"""
import sys
from pamc_torchrl.training.checkpoint import load_vision_system
from pamc_torchrl.training import load_pose_controller
from pamc_torchrl.training.phase2 import evaluate_vision_system
from pamc_torchrl.runtime import configure_cpu
configure_cpu(1)
vision, switcher, _ = load_vision_system(sys.argv[1])
pose, _ = load_pose_controller("checkpoints/pose_controller.pt")
out = {}
for scenario in ["random_room", "office", "car_park"]:
    m = evaluate_vision_system("ours", vision, switcher, pose, scenario, episodes=4, seed=1_000_000, max_steps=300,
                               num_cameras=4, env_kwargs={"resolution": (80, 80), "shader": "minimal", "shadows": False, "early_termination": False})
    out[scenario] = (round(m["mean_error_deg"], 3), round(m["success_rate"], 4), round(m["switcher_accuracy"], 4))
    print(scenario, out[scenario], flush=True)

"""Ours with an ensemble of pose controllers (their action probabilities averaged), validation worlds.

python docs/runs/families/pose_ensemble/evaluate_ensemble.py MAP OUT_DIR POSE POSE [POSE ...]
(30 worlds, seed 1e6, 500 steps, 4 cameras, the shipped vision controller and switcher, LastSeenMemory on: the
protocol of recipes/evaluate.py env=sapien policy=ours ... early_termination=false; writes OUT_DIR/metrics.json)
"""
import json
import sys
from pathlib import Path

import torch

import pamc_torchrl.training.checkpoint as checkpoint


class MeanPoseNet(torch.nn.Module):
    """The members' nets side by side: log of the mean action probabilities, mean value."""

    def __init__(self, nets):
        super().__init__()
        self.nets = torch.nn.ModuleList(nets)
        self.config = nets[0].config

    def forward(self, pose, label):
        outs = [net(pose, label) for net in self.nets]
        log_probs = torch.stack([torch.log_softmax(logits, -1) for logits, _ in outs])
        logits = torch.logsumexp(log_probs, 0) - torch.log(torch.tensor(float(len(outs))))
        return logits, torch.stack([value for _, value in outs]).mean(0)


def ensemble(*paths):
    """A PoseController whose net is the MeanPoseNet of the pose files' nets."""
    members = [checkpoint.load_pose_controller(p)[0] for p in paths]
    members[0].module = MeanPoseNet([m.module for m in members])
    return members[0]


if __name__ == "__main__":
    from pamc_torchrl.evaluation.runners import evaluate_vision_system
    from pamc_torchrl.modules.systems import freeze
    from pamc_torchrl.training.system import MemorySpec, SwitcherSpec, SystemSpec, load_system_parts, policy_settings

    torch.set_num_threads(1)
    scenario, out, paths = sys.argv[1], Path(sys.argv[2]), sys.argv[3:]
    pose = freeze(ensemble(*paths))
    # the shipped vision controller, LastSeenMemory, the ensemble as the pose side, with
    # the study's switcher file (no longer shipped; docs/runs/families/four_members/README.md rebuilds it)
    spec = SystemSpec(vision="checkpoints/vision_controller.pt", pose=paths[0],
                      switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"), memory=MemorySpec())
    parts = load_system_parts(spec, with_pose=False)
    m = evaluate_vision_system("ours", parts.vision, parts.switcher, pose, scenario, episodes=30, seed=1000000,
                               max_steps=500, num_cameras=4,
                               env_kwargs={**parts.env_kwargs, "early_termination": False},
                               **policy_settings(spec))
    out.mkdir(parents=True, exist_ok=True)
    keep = ("mean_error_deg", "success_rate", "switcher_recall", "switcher_specificity", "per_controller")
    (out / "metrics.json").write_text(json.dumps({"members": paths, "scenario": scenario,
                                                  **{k: m[k] for k in keep}}, indent=1))
    print(f"{scenario}: {m['mean_error_deg']:.2f} / {m['success_rate']:.3f}")

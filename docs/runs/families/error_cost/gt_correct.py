"""What each kind of false "seeing" costs, measured directly: the shipped system with one kind corrected by the truth.

A diagnostic, not a deployable system (it reads the env's privileged ``gt_visible_fraction``, as the GT-gate row
does). The shipped switcher's labels are corrected on one kind of hidden camera-step only, before StillViewGate
(which only ever turns "seeing" into "blind", so a corrected label stays corrected):

* ``fully_hidden``: none of the person in view, labelled seeing -> blind;
* ``slivers``: a few of the person's pixels in view, below the label's line, labelled seeing -> blind.

Everything else is the shipped system's (the release's switcher file, LastSeenMemory, StillViewGate), on the
validation protocol (30 worlds x 500 steps, seed 1,000,000, episodes running on after a loss):

    python docs/runs/families/error_cost/gt_correct.py KIND MAP OUT.json [EPISODES MAX_STEPS]
"""
from __future__ import annotations

import json
import sys
from dataclasses import replace

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.protocol import VALIDATION_SEED
from pamc_torchrl.modules.systems import freeze
from pamc_torchrl.runtime import configure_cpu
from pamc_torchrl.training.phase2 import evaluate_vision_system
from pamc_torchrl.training.system import SYSTEM_FILE, SwitcherSpec, load_system_parts, load_system_spec, policy_settings

KINDS = ("fully_hidden", "slivers")


class TruthOnOneKind(TensorDictModuleBase):
    """The wrapped switcher's labels, with "seeing" on the hidden camera-steps of one kind set to blind."""

    def __init__(self, switcher: TensorDictModuleBase, kind: str) -> None:
        super().__init__()
        if kind not in KINDS:
            raise ValueError(f"kind={kind!r}; valid: {KINDS}")
        self.switcher, self.kind = switcher, kind
        self.threshold, self.crop_zoom = switcher.threshold, getattr(switcher, "crop_zoom", None)
        self.in_keys = [*switcher.in_keys, keys.GT_VISIBLE, keys.GT_VISIBLE_FRACTION]
        self.out_keys = list(switcher.out_keys)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.switcher(tensordict)
        label = tensordict.get(keys.SWITCH_LABEL)
        hidden = ~tensordict.get(keys.GT_VISIBLE).bool()
        none_in_view = tensordict.get(keys.GT_VISIBLE_FRACTION).reshape(label.shape) <= 0
        kind = hidden & (none_in_view if self.kind == "fully_hidden" else ~none_in_view)
        return tensordict.set(keys.SWITCH_LABEL, torch.where(kind, torch.zeros_like(label), label))


def main(kind: str, scenario: str, out: str, episodes: int = 30, max_steps: int = 500) -> dict:
    configure_cpu(1)
    # the system file's vision and pose controllers, StillViewGate and LastSeenMemory, with
    # the study's switcher file (no longer shipped; docs/runs/families/four_members/README.md rebuilds it)
    spec = replace(load_system_spec(SYSTEM_FILE), switcher=SwitcherSpec(file="checkpoints/switcher_ensemble.pt"))
    parts = load_system_parts(spec)
    env_kwargs = {**parts.env_kwargs, "early_termination": False}
    metrics = evaluate_vision_system("ours", freeze(parts.vision), TruthOnOneKind(freeze(parts.switcher), kind),
                                     parts.pose, scenario, episodes=episodes, seed=VALIDATION_SEED,
                                     max_steps=max_steps, env_kwargs=env_kwargs, **policy_settings(spec))
    result = {k: metrics[k] for k in ("mean_error_deg", "success_rate", "per_controller", "camera_steps", "per_world")}
    result["switcher"] = {k: v for k, v in metrics.items()  # as recipes/evaluate.py groups them
                          if k.startswith("switcher_") or k in ("visible_fraction", "sliver_share")}
    result["gate"] = {k: v for k, v in metrics.items() if k.startswith("gate_")}
    result["settings"] = {"scenario": scenario, "seed": VALIDATION_SEED, "episodes": episodes, "max_steps": max_steps,
                          "corrected": kind, "switcher_checkpoint": "checkpoints/switcher_ensemble.pt"}
    with open(out, "w") as f:
        json.dump(result, f, indent=1, default=float)
    print(f"{kind} {scenario}: Mean Error {metrics['mean_error_deg']:.2f} deg, Success {metrics['success_rate']:.3f}, "
          f"gate specificity {metrics['gate_specificity']:.3f}")
    return result


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], *map(int, sys.argv[4:6]))  # [EPISODES MAX_STEPS]: a short check

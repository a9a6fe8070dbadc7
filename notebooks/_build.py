"""Writes the notebooks from the cell sources below (outputs are not committed; CI runs them).

    .venv/bin/python notebooks/_build.py
"""

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent

SMALL = '''import os
# CI sets PAMC_NOTEBOOK_SMALL=1 to run every notebook at a small size.
SMALL = os.environ.get("PAMC_NOTEBOOK_SMALL") == "1"'''

QUICKSTART = [
    new_markdown_cell("""# 01 Quickstart: the camera network as TorchRL environments

Two environments share one world (`pamc_torchrl.world`):

* `PoseTrackingEnv`: no rendering, thousands of worlds at once (phase-1 training, fast evaluation);
* `SapienTrackingEnv`: the same world rendered by SAPIEN (camera images).

Both use TorchRL's multi-agent layout: one group `"agents"` with `N` cameras."""),
    new_code_cell(SMALL + '''
import torch
from torchrl.envs.utils import check_env_specs
from pamc_torchrl.envs import PoseTrackingEnv, keys

env = PoseTrackingEnv("garden", num_envs=4 if SMALL else 32, num_cameras=4, seed=0)
check_env_specs(env)
print(env.full_observation_spec[keys.GROUP].keys())
print(env.full_action_spec)'''),
    new_markdown_cell("## The virtual tracker (ground-truth upper bound) against random actions"),
    new_code_cell('''from pamc_torchrl.evaluation import tracking_metrics
from pamc_torchrl.modules import VirtualTracker

steps = 100 if SMALL else 500
results = {}
for name, policy in {"virtual tracker": VirtualTracker.from_env(env), "random": None}.items():
    env.set_seed(0)
    rollout = env.rollout(steps, policy)
    results[name] = tracking_metrics(rollout)
    print(f"{name:16s} Mean Error {results[name]['mean_error_deg']:6.2f} deg   "
          f"Success Rate {results[name]['success_rate']:.3f}")
assert results["virtual tracker"]["mean_error_deg"] < results["random"]["mean_error_deg"]'''),
    new_markdown_cell("## A top-down view: obstacles, route, the target and each camera's field of view"),
    new_code_cell('''import matplotlib.pyplot as plt
from pamc_torchrl.viz import TopDownRenderer, step_frame

env.set_seed(0)
rollout = env.rollout(60, VirtualTracker.from_env(env))
renderer = TopDownRenderer(env.world.state.layout, env.config.rig, world=0)
for t in range(rollout.shape[1]):
    image = renderer.draw(step_frame(rollout[:, t], world=0, step=t))
plt.figure(figsize=(7, 6)); plt.imshow(image[..., ::-1]); plt.axis("off"); plt.title("garden, step 60");'''),
    new_markdown_cell("""## The same world rendered by SAPIEN

On a machine without a GPU, SAPIEN renders through the software Vulkan driver that `make setup`
installs; the package finds it by itself. The first picture compiles shaders (a few seconds)."""),
    new_code_cell('''from pamc_torchrl.envs import SapienTrackingEnv

size = 64 if SMALL else 160
sapien_env = SapienTrackingEnv("garden", num_cameras=4, resolution=(size, size), seed=0)
td = sapien_env.rollout(5, VirtualTracker.from_env(sapien_env))
pixels = td["next", keys.PIXELS][0, -1]  # (N, 3, H, W) uint8
visible = td["next", keys.GT_VISIBLE][0, -1, :, 0]
fig, axes = plt.subplots(1, 4, figsize=(14, 3.8))
for i, ax in enumerate(axes):
    ax.imshow(pixels[i].permute(1, 2, 0).numpy()); ax.axis("off")
    ax.set_title(f"camera_{i} ({'sees' if visible[i] else 'blind'})")
print("poses identical to the pose env's world step:", td[keys.POSE].shape)'''),
    new_code_cell('''sapien_env.close()'''),
]


def write(name: str, cells: list) -> None:
    nb = new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                            "language": "python"}})
    nbformat.write(nb, HERE / name)


if __name__ == "__main__":
    write("01_quickstart.ipynb", QUICKSTART)

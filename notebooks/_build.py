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
pixels = td["next", keys.PIXELS][0, -1]  # (N, H, W, 3) uint8: TorchRL's pixel layout
visible = td["next", keys.GT_VISIBLE][0, -1, :, 0]
fig, axes = plt.subplots(1, 4, figsize=(14, 3.8))
for i, ax in enumerate(axes):
    ax.imshow(pixels[i].numpy()); ax.axis("off")
    ax.set_title(f"camera_{i} ({'sees' if visible[i] else 'blind'})")
print("poses identical to the pose env's world step:", td[keys.POSE].shape)'''),
    new_code_cell('''sapien_env.close()'''),
    new_markdown_cell("""## TorchRL's image transforms apply unchanged

`("agents", "pixels")` is uint8 `(..., N, H, W, 3)`, the layout of TorchRL's pixel envs, so `ToTensorImage`
turns it into float `(..., N, 3, H, W)` in [0, 1], and `Resize` (it needs `torchvision`) works on that. The
project's controllers read the uint8 pixels as the env emits them; transforms like these feed your own models."""),
    new_code_cell('''from torchrl.envs import Compose, Resize, ToTensorImage, TransformedEnv

pixels_key = ("agents", "pixels")
small = TransformedEnv(SapienTrackingEnv("garden", num_cameras=4, resolution=(48, 64), seed=0),
                       Compose(ToTensorImage(in_keys=[pixels_key]), Resize(32, 32, in_keys=[pixels_key])))
check_env_specs(small)
view = small.rollout(3)["next", pixels_key]
print(view.shape, view.dtype, f"in [{view.min():.2f}, {view.max():.2f}]")  # (1, 3, 4, 3, 32, 32) float32
assert view.shape[-3:] == (3, 32, 32) and view.dtype == torch.float32 and 0 <= view.min() <= view.max() <= 1
small.close()'''),
]

RECIPE = '''import json, subprocess, sys
from pathlib import Path

REPO = Path.cwd().resolve().parent if Path.cwd().name == "notebooks" else Path.cwd().resolve()


def recipe(name, *overrides):
    """Runs recipes/<name>.py with hydra overrides, as one would from a shell."""
    cmd = [sys.executable, str(REPO / "recipes" / f"{name}.py"), *overrides]
    print("$", " ".join(cmd[1:]))
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    print(done.stdout[-2000:])
    if done.returncode:
        raise RuntimeError(done.stderr[-3000:])'''

PHASE1 = [
    new_markdown_cell("""# 02 Phase 1: the pose controller

The paper trains the pose controller first, in the numerical simulator: at each reset a random
switcher makes 1..N-1 cameras blind; the seeing cameras follow the `VirtualTracker`, the blind
ones the `PoseController` (a bidirectional GRU over all cameras' poses and switcher labels), and
the A2C loss counts only the blind cameras. This notebook runs the recipe for a short while,
plots its log, and evaluates the result beside the baselines."""),
    new_code_cell(SMALL + "\n" + RECIPE),
    new_code_cell('''run = REPO / "runs" / "notebook_phase1"
frames = 2_000 if SMALL else 400_000
recipe("train_pose", f"output_dir={run}", f"env.num_envs={16 if SMALL else 256}", f"collector.total_frames={frames}",
       f"eval.every_iters={0 if SMALL else 25}", f"eval.episodes={2 if SMALL else 8}",
       f"eval.max_steps={50 if SMALL else 500}", "progress=false", f"checkpoint.export_path={run / 'pose.pt'}")'''),
    new_code_cell('''import matplotlib.pyplot as plt
from pamc_torchrl.training import read_csv_log

log = read_csv_log(run / "metrics.csv")
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.5))
a.plot(log["frames"], log["reward_pose"]); a.set_xlabel("frames"); a.set_title("reward of the blind cameras")
b.plot(log["frames"], log["error_pose_deg"]); b.set_xlabel("frames"); b.set_title("error of the blind cameras (deg)")
plt.tight_layout()'''),
    new_markdown_cell("""## Evaluation on a held-out map

`policy=pose` is the trained gated system; the others drive the blind cameras with the
ground-truth oracle (upper bound), a least-squares triangulation of the seeing cameras' rays,
or by holding still. The figures of the blind (pose-controlled) cameras are the ones that
matter: the seeing cameras follow the oracle in every row."""),
    new_code_cell('''shipped = REPO / "checkpoints" / "pose_controller.pt"
rows = {}
for policy in ["pose", "oracle", "triangulation", "hold_still"]:
    out = run / "eval" / policy
    checkpoint = run / "pose.pt" if SMALL or not shipped.exists() else shipped
    recipe("evaluate", f"policy={policy}", "scenario=garden", f"episodes={2 if SMALL else 20}",
           f"max_steps={40 if SMALL else 500}", f"checkpoint={checkpoint}", f"output_dir={out}")
    rows[policy] = json.loads((out / "metrics.json").read_text())["per_controller"]["pose"]
for policy, m in rows.items():
    print(f"{policy:14s} blind cameras: Mean Error {m['mean_error_deg']:6.2f} deg  Success Rate {m['success_rate']:.3f}")'''),
]

EVALUATE = [
    new_markdown_cell("""# 03 Evaluate and record the shipped system

`recipes/evaluate.py` runs a policy on a held-out map and writes `metrics.json`; with
`record=PATH.rrd` and `video=PATH.mp4` it also writes a rerun recording (3D world, camera
frustums and images, which controller acted: vision red, pose blue) and an MP4 mosaic of the
first episode. Open the recording with `rerun PATH.rrd`."""),
    new_code_cell(SMALL + "\n" + RECIPE),
    new_code_cell('''checkpoints = REPO / "checkpoints"
if (checkpoints / "system.yaml").exists() and (checkpoints / "vision_controller.pt").exists():
    policy = "ours"          # the system checkpoints/system.yaml names: vision + switcher + pose controller
elif (checkpoints / "pose_controller.pt").exists():
    policy = "pose"          # phase-1 system: oracle on the seeing cameras, pose controller on the blind ones
else:
    policy = "oracle"
out = REPO / "runs" / "notebook_evaluate"
recipe("evaluate", f"policy={policy}", "env=sapien", "scenario=garden", f"episodes={1 if SMALL else 4}",
       f"max_steps={20 if SMALL else 500}", f"output_dir={out}", f"record={out / 'episode.rrd'}",
       f"video={out / 'episode.mp4'}")
metrics = json.loads((out / "metrics.json").read_text())
print(policy, "Mean Error", round(metrics["mean_error_deg"], 2), "deg, Success Rate", round(metrics["success_rate"], 3))
print("per camera:", [round(e, 1) for e in metrics["per_camera"]["mean_error_deg"]])'''),
    new_markdown_cell("""The same system in your own loop: `checkpoints/system.yaml` names its parts and settings, and
`load_system` builds the policy for an env (`evaluate.py system=my.yaml` runs a file of yours)."""),
    new_code_cell('''from pamc_torchrl import load_system, load_system_spec
from pamc_torchrl.envs import SapienTrackingEnv
from pamc_torchrl.evaluation import make_tracking_env

if policy == "ours":
    print(load_system_spec(checkpoints / "system.yaml").describe())
    env = SapienTrackingEnv("garden", num_envs=1, num_cameras=4, seed=0)  # the vision controller's 80x80 images
    system = load_system(checkpoints / "system.yaml", env)
    rollout = make_tracking_env(env, system).rollout(10 if SMALL else 100, system)
    print("vision-driven share:", round(float((rollout["agents", "controller"] == 1).float().mean()), 2))
    env.close()'''),
    new_code_cell('''import cv2
import matplotlib.pyplot as plt
from pamc_torchrl.viz import read_video_info, recording_contents, verify_recording

print(verify_recording(out / "episode.rrd"))
print(sorted(recording_contents(out / "episode.rrd"))[:12], "...")
info = read_video_info(out / "episode.mp4")
print(info)
capture = cv2.VideoCapture(str(out / "episode.mp4"))
capture.set(cv2.CAP_PROP_POS_FRAMES, info.frames // 2)
ok, frame = capture.read()
plt.figure(figsize=(12, 5)); plt.imshow(frame[..., ::-1]); plt.axis("off")
print(f"open the recording with:  rerun {out / 'episode.rrd'}")'''),
    new_markdown_cell("""## Your own map

A site of your own is a `MapSpec` (`pamc_torchrl.world.maps`): the walkable area, walls, boxes
and cylinders with a kind and a look, the person's route, the camera mounts and the light.
`check_scenario` says whether the route keeps its clearance and every mount is outside the
obstacles; `spec.register()` makes it a scenario for both envs. Here: a small yard with two
containers, drawn from above and through its cameras, saved as a map file and evaluated with
the shipped system by one command (no retraining)."""),
    new_code_cell('''import sys
import yaml
from pamc_torchrl.world import Box, CameraMount, Cylinder, MapSpec, check_scenario

yard = MapSpec(
    name="notebook_yard", bounds_m=(-10.0, 10.0, -7.0, 7.0), ground_kind="street", ground_texture="grid",
    route=((-8.0, -5.0), (8.0, -5.0), (8.0, 5.0), (0.0, 1.5), (-8.0, 5.0)),
    cameras=(CameraMount(-9.5, -6.5, 4.0), CameraMount(9.5, -6.5, 4.0), CameraMount(9.5, 6.5, 4.0),
             CameraMount(-9.5, 6.5, 4.0)),
    boxes=(Box(-3.0, 3.5, (2.5, 1.1, 1.3), kind="block", color=(0.8, 0.35, 0.1), texture="stripes"),
           Box(4.0, -1.5, (1.1, 2.5, 1.3), kind="block", color=(0.1, 0.35, 0.7), texture="stripes")),
    cylinders=(Cylinder(0.0, -2.0, 0.15, z_top_m=3.5, kind="lamp", color=(0.2, 0.2, 0.2)),),
)
print("problems:", check_scenario(yard.register(replace=True)))
map_file = REPO / "runs" / "notebook_yard.yaml"
map_file.parent.mkdir(parents=True, exist_ok=True)
map_file.write_text(yaml.safe_dump(yard.to_dict(), sort_keys=False))
print("wrote", map_file)'''),
    new_code_cell('''sys.path.insert(0, str(REPO / "recipes"))
from render_maps import render_map  # the pictures of docs/maps

mosaic, plan = render_map("notebook_yard", 64 if SMALL else 160, REPO / "runs")
fig, axes = plt.subplots(1, 2, figsize=(13, 6))
for ax, path in zip(axes, (plan, mosaic)):
    ax.imshow(plt.imread(path)); ax.axis("off")'''),
    new_code_cell('''# One command: the shipped system (or the best one whose checkpoints exist) on the map file.
out = REPO / "runs" / "notebook_yard_eval"
recipe("evaluate", f"policy={policy}", "env=sapien", f"scenario={map_file}", f"episodes={1 if SMALL else 4}",
       f"max_steps={20 if SMALL else 500}", f"output_dir={out}")
metrics = json.loads((out / "metrics.json").read_text())
print(policy, "on", yard.name, ": Mean Error", round(metrics["mean_error_deg"], 2), "deg, Success Rate",
      round(metrics["success_rate"], 3))'''),
]


LIBRARY = [
    new_markdown_cell("""# 04 The library in your own training loop: phase 2 in a few updates

Everything a recipe does is made of public parts you can use in-process: the switch-gated
policy (`make_phase2_policy`: vision controller where the learned switcher says "visible", the
frozen pose controller elsewhere), TorchRL's transforms for its recurrent state
(`make_tracking_env`), the gated A2C objective of the vision controller (`VisionA2CLoss`) and the
switcher's BCE (`SwitcherLoss`). This notebook trains them for a few updates on SAPIEN-rendered
`random_room` worlds, at a small image size."""),
    new_code_cell(SMALL + '''
import torch
from tensordict.nn import InteractionType, set_interaction_type
from torchrl.modules import set_recurrent_mode
from pamc_torchrl.envs import SapienTrackingEnv, keys
from pamc_torchrl.modules import LearnedSwitcher, PoseController, VisionController, VisionControllerConfig
from pamc_torchrl.modules import make_vision_actor
from pamc_torchrl.objectives import SwitcherLoss
from pamc_torchrl.evaluation import make_tracking_env
from pamc_torchrl.training.phase2 import VisionA2CLoss, freeze, make_phase2_policy

torch.manual_seed(0)
size = 32 if SMALL else 80
vision = VisionController(VisionControllerConfig(image_size=(size, size), hidden_size=32 if SMALL else 256))
switcher = LearnedSwitcher(feature_size=vision.config.hidden_size, hidden_sizes=(32, 32))
torch.nn.init.constant_(switcher.net[-1].bias, 2.0)  # a fresh switcher first says "visible": vision drives
pose = freeze(PoseController())   # in the paper's order, the phase-1 controller, trained first
policy = make_phase2_policy(vision, switcher, pose)
base = SapienTrackingEnv("random_room", num_envs=2, num_cameras=4, resolution=(size, size), seed=0,
                         early_termination=False)
env = make_tracking_env(base, policy)
print(policy.out_keys)'''),
    new_code_cell('''# the switcher's BCE on the features of the A2C's own forward pass (one CNN pass per update)
switcher_loss = SwitcherLoss(switcher, class_weighting="balanced")
a2c = VisionA2CLoss(make_vision_actor(vision), vision, gamma=0.95, entropy_coeff=0.001,
                    auxiliary_losses=[switcher_loss])
optimizer = torch.optim.Adam([*vision.parameters(), *switcher.parameters()], lr=1e-4)

td = env.reset()
for update in range(3 if SMALL else 20):
    with torch.no_grad(), set_interaction_type(InteractionType.RANDOM):   # sample the vision actions
        batch = env.rollout(10, policy, tensordict=td, auto_reset=False, break_when_any_done=False)
    td = batch[..., -1]["next"].exclude("_reset")  # the next rollout goes on from here
    with set_recurrent_mode(True):  # the batch's (worlds, time) as sequences: gradients through time
        losses = a2c(batch)  # loss_objective, loss_critic, loss_entropy, loss_switcher, ...
    total = sum(v for k, v in losses.items() if k.startswith("loss_"))
    optimizer.zero_grad()
    total.backward()
    torch.nn.utils.clip_grad_norm_([*vision.parameters(), *switcher.parameters()], 50.0)
    optimizer.step()
    print(f"update {update}: " + ", ".join(f"{k} {float(v.detach()):.3f}" for k, v in losses.items()
                                           if k in ("loss_objective", "loss_critic", "loss_switcher",
                                                    "switcher_accuracy", "masked_fraction")))
env.close()'''),
    new_markdown_cell("""`masked_fraction` is the share of camera-steps the vision controller drove (only those count
in its A2C terms); `loss_switcher` is the BCE against `gt_visible` over every camera-step. For a
real run use `recipes/train_vision.py` (DAgger warm start, checkpoints, resumable, collectors) or
the same parts with TorchRL's `ClipPPOLoss`
(`tests/examples/test_ppo_with_switcher.py`)."""),
]


def write(name: str, cells: list) -> None:
    nb = new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                            "language": "python"}})
    nbformat.write(nb, HERE / name)


if __name__ == "__main__":
    write("01_quickstart.ipynb", QUICKSTART)
    write("02_phase1_pose_controller.ipynb", PHASE1)
    write("03_evaluate_and_record.ipynb", EVALUATE)
    write("04_library_in_your_loop.ipynb", LIBRARY)

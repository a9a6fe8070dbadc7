"""Probe: does a centred crop at twice the resolution make hidden targets easier to tell apart? (offline)

Renders worlds at 160x160 with the shipped system driving, which reads the 2x average-pooled 80x80 image
(what it was trained on, up to the renderer's own antialiasing). Every 2nd camera-step is kept as (a) that 80x80
image and (b) the centred 80x80 crop of the 160x160 image (the person at twice the pixels while tracked),
with gt_visible. Two visibility classifiers, the vision controller's CNN + the switcher's MLP, trained from
scratch on the same training-world frames with balanced BCE, are scored on validation worlds.

    python docs/runs/families/consistency/crop_probe.py collect families 5000 24 /tmp/crop_train.pt
    python docs/runs/families/consistency/crop_probe.py collect square 1000000 8 /tmp/crop_square.pt
    python docs/runs/families/consistency/crop_probe.py train /tmp/crop_train.pt /tmp/crop_square.pt /tmp/crop_courtyard.pt
"""
import sys, time, torch
import torch.nn.functional as F
from tensordict.nn import TensorDictModuleBase, TensorDictSequential, set_interaction_type, InteractionType
from pamc_torchrl.envs import keys as K
torch.set_num_threads(2)


class Prep(TensorDictModuleBase):
    """160x160 pixels -> the policy's 80x80 (2x average pool) and the centred 80x80 crop at ("agents", "crop")."""
    in_keys = [K.PIXELS]
    out_keys = [K.PIXELS, ("agents", "crop")]

    def forward(self, td):
        px = td.get(K.PIXELS).movedim(-1, -3)  # the env's (..., H, W, 3) -> channels-first for the pooling
        h = px.shape[-1]
        td.set(("agents", "crop"), px[..., h // 4: h // 4 + h // 2, h // 4: h // 4 + h // 2].movedim(-3, -1).contiguous())
        small = F.avg_pool2d(px.flatten(0, -4).float(), 2).round().to(torch.uint8)
        return td.set(K.PIXELS, small.reshape(*px.shape[:-2], h // 2, h // 2).movedim(-3, -1).contiguous())


def collect(scen, seed, worlds, out):
    from pamc_torchrl.training.phase2 import load_vision_system
    from pamc_torchrl.evaluation.rollouts import make_base_env, make_tracking_env
    from pamc_torchrl.training.checkpoint import load_pose_controller
    from pamc_torchrl.modules.systems import freeze, make_phase2_policy
    from pamc_torchrl.evaluation.metrics import valid_step_mask
    torch.set_num_threads(1)
    vision, switcher, _ = load_vision_system("checkpoints/vision_controller.pt")
    pose, _ = load_pose_controller("checkpoints/pose_controller.pt"); freeze(pose)
    parts = []
    for chunk in range(0, worlds, 8):
        t = time.time()
        base = make_base_env("sapien", scen, num_envs=min(8, worlds - chunk), num_cameras=4, max_steps=500,
                             seed=seed + chunk, resolution=(160, 160), shader="minimal", shadows=False,
                             early_termination=False)
        policy = make_phase2_policy(vision, switcher, pose, pose_memory=True, world=base.config)
        env = make_tracking_env(base, policy)
        with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
            ro = env.rollout(500, TensorDictSequential(Prep(), policy), break_when_any_done=False)
        env.close()
        keep = slice(0, None, 2)
        valid = valid_step_mask(ro.get(("next", "done")))[:, keep]
        # stored channels-first: the probe's classifier is the bare CNN
        parts.append({"down": ro[K.PIXELS][:, keep][valid].movedim(-1, -3).contiguous(),
                      "crop": ro[("agents", "crop")][:, keep][valid].movedim(-1, -3).contiguous(),
                      "gt": ro[K.GT_VISIBLE][:, keep][..., 0][valid], "prob": ro[K.SWITCH_PROB][:, keep][..., 0][valid]})
        print(scen, chunk, f"{time.time() - t:.0f} s", flush=True)
        del ro
    torch.save({k: torch.cat([p[k] for p in parts]).flatten(0, 1) for k in parts[0]}, out)


def classifier():
    from pamc_torchrl.modules.vision import VisionNet
    net = VisionNet()  # the controller's CNN (80x80) and projection
    return torch.nn.Sequential(net.cnn, net.project, torch.nn.Linear(net.config.feature_size, 256), torch.nn.ReLU(),
                               torch.nn.Linear(256, 1))


def scores(p, y):
    lab, y = p > 0.5, y > 0.5
    return float((lab & y).sum() / y.sum()), float((~lab & ~y).sum() / (~y).sum())


def train(train_path, *val_paths, epochs=3, seed=0):
    tr = torch.load(train_path)
    vals = {p: torch.load(p) for p in val_paths}
    y = tr["gt"].float()
    w = torch.where(y > 0.5, 0.5 / y.mean(), 0.5 / (1 - y.mean()))
    for p, v in vals.items():
        print(f"shipped switcher on {p}: recall / specificity {scores(v['prob'], v['gt'])}")
    for kind in ("down", "crop"):
        torch.manual_seed(seed)
        net = classifier(); opt = torch.optim.Adam(net.parameters(), 3e-4); t = time.time()
        x = tr[kind]
        for epoch in range(epochs):
            perm = torch.randperm(len(x))
            for i in range(0, len(x), 256):
                j = perm[i:i + 256]
                flip = torch.rand(()) < 0.5
                xb = x[j].float() / 255.0
                xb = xb.flip(-1) if flip else xb
                loss = F.binary_cross_entropy_with_logits(net(xb)[:, 0], y[j], weight=w[j])
                opt.zero_grad(); loss.backward(); opt.step()
        with torch.no_grad():
            out = [f"{kind}: trained in {time.time() - t:.0f} s on {len(x)} frames"]
            for p, v in vals.items():
                prob = torch.cat([torch.sigmoid(net(v[kind][i:i + 512].float() / 255.0)[:, 0]) for i in range(0, len(v[kind]), 512)])
                out.append(f"  {p}: recall / specificity {scores(prob, v['gt'])}")
        print("\n".join(out), flush=True)


if __name__ == "__main__":
    if sys.argv[1] == "collect":
        collect(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5])
    else:
        paths = [a for a in sys.argv[2:] if not a.startswith("seed=")]
        seeds = [int(a[5:]) for a in sys.argv[2:] if a.startswith("seed=")] or [0]
        for s in seeds:
            print(f"seed {s}")
            train(*paths, seed=s)

"""Offline: which input lets a switcher head reject hidden targets? Train on training-world features, score on validation.

Heads (same MLP as LearnedSwitcher: 256-256-1, balanced BCE): psi only (the shipped input, retrained),
CNN features of the frame only, [psi, CNN], and [psi, CNN, CNN - previous CNN].
Scores on each validation world: recall / specificity at 0.5 and specificity at the shipped head's recall.

    python docs/runs/families/consistency/offline_heads.py /tmp/feat_train.pt /tmp/feat_{square,courtyard,street,hall,random_room}.pt
"""
import sys, torch
torch.manual_seed(0); torch.set_num_threads(1)

def inputs(d, kind):
    psi, cnn = d["psi"].float(), d["cnn"].float()
    prev = torch.cat([cnn[:, :1], cnn[:, :-1]], 1)
    return {"psi": psi, "cnn": cnn, "psi+cnn": torch.cat([psi, cnn], -1),
            "psi+cnn+diff": torch.cat([psi, cnn, cnn - prev], -1)}[kind]

def flat(d, x):
    m = d["valid"][..., None].expand_as(d["gt"]).bool()
    return x[m], d["gt"][m].float()

def scores(p, y, thr=0.5):
    lab = p > thr
    rec = (lab & (y > 0.5)).sum() / (y > 0.5).sum()
    spec = (~lab & (y < 0.5)).sum() / (y < 0.5).sum()
    return float(rec), float(spec)

train = torch.load(sys.argv[1])
vals = {path.split("feat_")[-1][:-3]: torch.load(path) for path in sys.argv[2:]}
for name, v in vals.items():
    p, y = flat(v, v["prob"])
    print(f"shipped head  {name:12s} recall {scores(p, y)[0]:.3f} spec {scores(p, y)[1]:.3f}")
for kind in ("psi", "cnn", "psi+cnn", "psi+cnn+diff"):
    x, y = flat(train, inputs(train, kind))
    mu, sd = x.mean(0), x.std(0) + 1e-3
    net = torch.nn.Sequential(torch.nn.Linear(x.shape[-1], 256), torch.nn.ReLU(), torch.nn.Linear(256, 256), torch.nn.ReLU(), torch.nn.Linear(256, 1))
    opt = torch.optim.Adam(net.parameters(), 1e-3)
    pos = y.mean()
    w = torch.where(y > 0.5, 0.5 / pos, 0.5 / (1 - pos))
    for epoch in range(8):
        perm = torch.randperm(len(x))
        for i in range(0, len(x), 1024):
            j = perm[i:i + 1024]
            loss = torch.nn.functional.binary_cross_entropy_with_logits(net((x[j] - mu) / sd)[:, 0], y[j], weight=w[j])
            opt.zero_grad(); loss.backward(); opt.step()
    with torch.no_grad():
        pt = torch.sigmoid(net((x - mu) / sd)[:, 0])
    print(f"{kind:13s} train recall/spec {scores(pt, y)}")
    for name, v in vals.items():
        xv, yv = flat(v, inputs(v, kind))
        with torch.no_grad():
            pv = torch.sigmoid(net((xv - mu) / sd)[:, 0])
        ship_rec = scores(*flat(v, v["prob"]))[0]
        thr = float(pv[yv > 0.5].quantile(1 - ship_rec))
        print(f"   {name:12s} @0.5 recall {scores(pv, yv)[0]:.3f} spec {scores(pv, yv)[1]:.3f} | at the shipped recall {ship_rec:.3f}: spec {scores(pv, yv, thr)[1]:.3f}")

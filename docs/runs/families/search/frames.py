"""Camera mosaic of one world of rollout_worlds.py's file: python frames.py FILE.pt INDEX STEPS OUT.png (INDEX into its WORLDS;
each tile: step, camera, the shipped switcher's probability p, the person's mask in per mille f)."""
import sys, torch, cv2, numpy as np
from pamc_torchrl.envs import keys as K
d = torch.load(sys.argv[1], weights_only=False); ro = d["ro"]; pix = d["pixels"]
wi = int(sys.argv[2]); w = d["worlds"][wi]; steps = [int(s) for s in sys.argv[3].split(",")]; out = sys.argv[4]
r = ro[w]; prob = r[K.SWITCH_PROB][..., 0]; frac = r[K.GT_VISIBLE_FRACTION][..., 0]
rows = []
for t in steps:
    row = []
    for c in range(pix.shape[2]):
        im = pix[wi, t, c]
        im = im.permute(1, 2, 0) if im.shape[0] == 3 else im
        im = im.float(); im = (im * 255 if im.max() <= 1.01 else im).clamp(0, 255).byte().numpy()
        im = cv2.resize(np.ascontiguousarray(im[..., ::-1]), (240, 240), interpolation=cv2.INTER_NEAREST)
        cv2.putText(im, f"t{t} c{c} p{prob[t, c]:.2f} f{frac[t, c]*1000:.1f}", (2, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 0), 1)
        row.append(im)
    rows.append(np.concatenate(row, 1))
cv2.imwrite(out, np.concatenate(rows, 0))

"""Two evaluations of the validation maps compared world by world (paired_comparison of per_world Mean Errors).
python docs/runs/families/slivers/compare.py A_PATTERN B_PATTERN   (each with {map}: a metrics.json per map), e.g.
python docs/runs/families/slivers/compare.py docs/runs/families/table/validation/ours_{map}/metrics.json \
    docs/runs/families/slivers/nopsi_closed_loop/{map}.json
"""
import json
import sys
from pathlib import Path

from pamc_torchrl.evaluation import paired_comparison

a, b = sys.argv[1], sys.argv[2]
maps = ["random_room", "hall", "square", "street", "courtyard", "corridor", "market"]
means, pooled_a, pooled_b = [], [], []
for m in maps:
    pa, pb = Path(a.format(map=m)), Path(b.format(map=m))
    if not (pa.exists() and pb.exists()):
        continue
    x, y = json.loads(pa.read_text()), json.loads(pb.read_text())
    pc = {k: round(v, 2) for k, v in paired_comparison(x["per_world"]["mean_error_deg"],
                                                        y["per_world"]["mean_error_deg"]).items()}
    sx, sy = x["switcher"], y["switcher"]
    print(f"{m:12s} A {x['mean_error_deg']:.2f} / {x['success_rate']:.3f}   B {y['mean_error_deg']:.2f} / "
          f"{y['success_rate']:.3f}   specificity {sx['switcher_specificity']:.3f} -> {sy['switcher_specificity']:.3f}"
          f" (fully hidden {sx['switcher_specificity_fully_hidden']:.3f} -> {sy['switcher_specificity_fully_hidden']:.3f})"
          f"   recall {sx['switcher_recall']:.3f} -> {sy['switcher_recall']:.3f}"
          + (f"   gate specificity {x['gate']['gate_specificity']:.3f} -> {y['gate']['gate_specificity']:.3f}"
             if "gate" in x and "gate" in y else "") + f"   A - B per world: {pc}")
    means.append((x["mean_error_deg"], y["mean_error_deg"]))
    pooled_a += x["per_world"]["mean_error_deg"]
    pooled_b += y["per_world"]["mean_error_deg"]
print(f"mean over {len(means)} maps: A {sum(p[0] for p in means) / len(means):.2f}, B {sum(p[1] for p in means) / len(means):.2f}")
# every world of every map at once (the maps have equal worlds, so its mean difference is that of the map means)
pooled = {k: round(v, 3) for k, v in paired_comparison(pooled_a, pooled_b).items()}
print(f"A - B over all {len(pooled_a)} worlds: {pooled}")

"""Which switcher errors cost tracking error: a within-map regression over every closed-loop run on the protocol.

Every folder of ``docs/runs/families`` named in :data:`SYSTEMS` (those of the fit made before 0.8) holding 30-world,
seed-1,000,000 ``metrics.json`` files with the gate's figures (``"gate"``: the labels that drove the cameras) is one
system on the seven validation maps. Per map and
system, the labels' errors as shares of all camera-steps:

* ``missed``: visible, called hidden (``visible_fraction x (1 - gate_recall)``);
* ``hidden_seeing``: fully hidden (none of the person in view), called seeing;
* ``sliver_seeing``: a few of the person's pixels in view (below the label's line), called seeing.

Mean Error and the three shares are centred per map (so what a map makes hard drops out), then Mean Error is fitted
by least squares on the three: the slope is the degrees of Mean Error one percent of the camera-steps of each kind of
error adds, across the systems measured.

    python docs/runs/families/error_cost/error_cost.py
"""
from __future__ import annotations

import glob
import json
from collections import defaultdict
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
MAPS = ("random_room", "hall", "square", "street", "courtyard", "corridor", "market")
KINDS = ("missed", "hidden_seeing", "sliver_seeing")
GATE_KEYS = {"gate_recall", "gate_specificity_fully_hidden", "gate_sliver_seeing"}
# The 15 systems of the fit made before 0.8, frozen so that later runs committed here do not change it (0.8 moved
# release 0.7's table/validation runs to table/release_0_7_validation).
SYSTEMS = ("five_nopsi", "four_members/without_room", "long_occlusion/lags8", "long_occlusion/release_0_4",
           "long_occlusion/start_at_aim", "mask_switcher/closed_loop", "mask_switcher/pair/closed_loop", "onset", "room",
           "switcher_round", "table/release_0_5_validation", "table/release_0_6_validation", "table/release_0_7_validation",
           "temporal/threshold40", "threshold_closed_loop")


def shares(d: dict) -> dict[str, float]:
    """The three error kinds as percent of the camera-steps, from one ``metrics.json``."""
    g, s = d["gate"], d["switcher"]
    visible = s["visible_fraction"]
    hidden, sliver = 1.0 - visible, s["sliver_share"]  # sliver_share: the slivers' share of the hidden steps
    return {"missed": 100 * visible * (1 - g["gate_recall"]),
            "hidden_seeing": 100 * hidden * (1 - sliver) * (1 - g["gate_specificity_fully_hidden"]),
            "sliver_seeing": 100 * hidden * sliver * g["gate_sliver_seeing"]}


def systems() -> dict[str, dict[str, dict]]:
    """``{folder: {map: metrics}}`` for every folder with all seven maps at 30 worlds, seed 1,000,000."""
    found: dict[str, dict[str, dict]] = defaultdict(dict)
    for path in glob.glob(str(ROOT / "**" / "*.json"), recursive=True):
        folder = str(Path(path).parent.relative_to(ROOT))
        if folder.startswith("table/") and Path(folder).name.startswith("ours_"):  # one release: table/<set>/ours_<map>
            folder = str(Path(folder).parent)
        if folder not in SYSTEMS:  # (this study's own corrected runs read the truth: not a system)
            continue
        try:
            d = json.loads(Path(path).read_text())
        except (json.JSONDecodeError, UnicodeDecodeError):
            continue
        if not isinstance(d, dict) or not GATE_KEYS <= set(d.get("gate", {})) or "settings" not in d:
            continue  # runs from before the gate's fully hidden / sliver figures were recorded
        st = d["settings"]
        if st.get("seed") != 1_000_000 or st.get("episodes") != 30 or st.get("scenario") not in MAPS:
            continue
        found[folder][st["scenario"]] = d
    return {k: v for k, v in sorted(found.items()) if len(v) == len(MAPS)}


def main() -> dict:
    runs = systems()
    rows = [(name, m, runs[name][m]["mean_error_deg"], shares(runs[name][m])) for name in runs for m in MAPS]
    x = torch.tensor([[r[3][k] for k in KINDS] for r in rows], dtype=torch.float64)
    y = torch.tensor([r[2] for r in rows], dtype=torch.float64)
    for m in MAPS:  # centre per map
        i = torch.tensor([r[1] == m for r in rows])
        x[i] -= x[i].mean(0)
        y[i] -= y[i].mean()
    coef = torch.linalg.lstsq(x, y[:, None]).solution[:, 0]
    residual = y - x @ coef
    r2 = 1 - float((residual ** 2).sum() / (y ** 2).sum())
    # the slopes' spread: a bootstrap over the systems (each system's seven maps stay together)
    names = list(runs)
    generator = torch.Generator().manual_seed(0)
    draws = []
    for _ in range(2000):
        pick = torch.randint(0, len(names), (len(names),), generator=generator)
        idx = torch.cat([torch.arange(len(MAPS)) + int(p) * len(MAPS) for p in pick])
        draws.append(torch.linalg.lstsq(x[idx], y[idx, None]).solution[:, 0])
    low, high = torch.quantile(torch.stack(draws), torch.tensor([0.05, 0.95], dtype=torch.float64), dim=0)
    out = {"systems": names, "points": len(rows), "r2": round(r2, 3),
           "deg_per_percent_of_camera_steps": {k: {"slope": round(float(coef[j]), 3), "low": round(float(low[j]), 3),
                                                   "high": round(float(high[j]), 3),
                                                   "spread_percent": round(float(x[:, j].std()), 3)}
                                               for j, k in enumerate(KINDS)}}
    print(f"{len(names)} systems x {len(MAPS)} maps; R^2 {r2:.3f} (within maps)")
    for k, v in out["deg_per_percent_of_camera_steps"].items():
        print(f"  {k:14s} {v['slope']:+.3f} deg per 1 % of camera-steps (90 % interval {v['low']:+.3f}, "
              f"{v['high']:+.3f}); its spread across systems {v['spread_percent']:.3f} %")
    return out


if __name__ == "__main__":
    print(json.dumps(main(), indent=1))

#!/usr/bin/env python3
"""`make steadiness`: are the quick-scale runs steady? Observables over the whole run.

    steadiness.py --data data --vdwgran build/vdwgran [--figures paper/figures] [--scale quick]

The figures average the second half of each run; this shows every frame. For each committed
Fig. 3 / Fig. 4 / checks result at the scale whose run directory (DATA/runs/HASH) is present,
`vdwgran analyze --frames 0:-1` gives per-frame dense fraction, mean Z of the dense part,
crystalline fraction and largest-cluster fraction; they are kept in
DATA/results/steadiness.json (committed, so the figure redraws from a clean clone) and drawn in
FIGURES/steadiness.{png,pdf}. A run is called steady when the second half's mean of each of the
first two observables lies within 3 standard errors (or 0.02 absolute) of the first half of
that half (frames 50-75% against 75-100%).
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "pipeline"))

import figlib  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

KEYS = [("dense_fraction", "dense fraction"), ("mean_Z_dense", "mean Z of the dense part"),
        ("dense_crystalline_fraction", "crystalline fraction of the dense part"),
        ("largest_cluster_fraction", "largest cluster / N")]


def series(run_dir, vdwgran):
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [vdwgran, "analyze", str(run_dir), "-q", "-o", tmp, "--frames", "0:-1", "--rdf-rmax", "0"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            sys.exit(f"steadiness: {' '.join(cmd)} failed: {proc.stderr.strip()}")
        ts = json.loads((Path(tmp) / "summary.json").read_text())["time_series"]
    return {k: ts[k] for k in ["time", "phase"] + [k for k, _ in KEYS]}


def verdict(ts):
    """Steady if the last quarter agrees with the third quarter (dense fraction and Z)."""
    out = {}
    n = len(ts["time"])
    for key in ("dense_fraction", "mean_Z_dense"):
        v = np.asarray(ts[key], float)
        a, b = v[n // 2: 3 * n // 4], v[3 * n // 4:]
        if len(a) < 2 or len(b) < 2:
            out[key] = None
            continue
        se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
        tol = max(3 * se, 0.02 * (1 if key == "dense_fraction" else 12))
        out[key] = {"third_quarter": float(a.mean()), "last_quarter": float(b.mean()),
                    "steady": bool(abs(a.mean() - b.mean()) <= tol)}
    return out


def collect(data, vdwgran, scale):
    store = Path(data) / "results" / "steadiness.json"
    known = json.loads(store.read_text()) if store.exists() else {}
    for group in ("fig3", "fig4", "checks"):
        for f in sorted((Path(data) / "results" / group).glob("*.json")):
            r = json.loads(f.read_text())
            rd = Path(data) / "runs" / r["scene_hash"]
            if r["scale"] != scale or not (rd / "traj.h5").exists():
                continue
            if r["scene_hash"] in known and known[r["scene_hash"]].get("state_hash") == r["run"]["state_hash"]:
                continue
            ts = series(rd, vdwgran)
            known[r["scene_hash"]] = {"group": group, "state": r["state"], "scale": r["scale"],
                                      "state_hash": r["run"]["state_hash"],
                                      "shift_scale": r["summary"]["parameters"]["shift_scale"],
                                      "phase": r["summary"]["phase"], "series": ts,
                                      "verdict": verdict(ts)}
            print(f"steady   {group} {r['scene_hash']} {r['state']}: "
                  f"{ {k: v and v['steady'] for k, v in known[r['scene_hash']]['verdict'].items()} }")
    store.write_text(json.dumps(known, sort_keys=True, indent=0) + "\n")
    return known


def plot(known, figures, scale):
    groups = [("fig3", 0.20), ("fig4", 0.23)]
    fig, axes = plt.subplots(len(KEYS), 2, figsize=(10, 9), sharex=True)
    cmap = plt.get_cmap("viridis")
    for col, (group, phi) in enumerate(groups):
        runs = [v for v in known.values() if v["group"] == group and v["scale"] == scale
                and "vdw.shift_scale" not in v["state"]]
        runs.sort(key=lambda v: v["state"]["drive.amplitude_d"])
        amps = [v["state"]["drive.amplitude_d"] for v in runs]
        for v in runs:
            a = v["state"]["drive.amplitude_d"]
            c = cmap((a - 0.3) / 0.4)
            for row, (key, label) in enumerate(KEYS):
                ax = axes[row, col]
                ax.plot(v["series"]["time"], v["series"][key], color=c, lw=1,
                        label=f"A = {a:g} d" if row == 0 else None)
                ax.set_ylabel(label, fontsize=8)
        axes[0, col].set_title(f"phi = {phi:.2f} (Fig. {3 + col} runs), colour: A/d")
        if amps:
            axes[0, col].legend(fontsize=6, ncol=3)
        n_steady = sum(all(x and x["steady"] for x in v["verdict"].values()) for v in runs)
        axes[-1, col].set_xlabel(f"t (s); {n_steady} of {len(runs)} runs steady over the second half")
        for row in range(len(KEYS)):
            axes[row, col].axvspan(0, 0.5 * max((v["series"]["time"][-1] for v in runs), default=1),
                                   color="0.92", zorder=0)
    fig.text(0.01, 0.005, f"SCALE={scale}; gray: the first half, not averaged in the figures; "
             "data/results/steadiness.json (paper/checks/steadiness.py)", fontsize=7)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    out = Path(figures)
    out.mkdir(parents=True, exist_ok=True)
    figlib.save_as(fig, out / "steadiness.pdf", out / "steadiness.png")
    print(f"wrote    {out / 'steadiness.png'}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="data")
    ap.add_argument("--vdwgran", default="build/vdwgran")
    ap.add_argument("--figures", default="paper/figures")
    ap.add_argument("--scale", default="quick")
    a = ap.parse_args()
    plot(collect(a.data, a.vdwgran, a.scale), a.figures, a.scale)


if __name__ == "__main__":
    main()

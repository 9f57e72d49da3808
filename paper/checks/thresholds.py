#!/usr/bin/env python3
"""`make thresholds`: the phase sequence along the Fig. 3 and Fig. 4 paths and its thresholds.

    thresholds.py --data data [--scale quick] [--markdown]

For each path (phi = 0.20: Fig. 3 and its H_shift variants; phi = 0.23: Fig. 4) the committed
results at SCALE are sorted by A. A threshold is placed between two neighbouring amplitudes
whose phase labels differ (analysis/README.md gives the rules): at their midpoint, with half
their gap as the uncertainty, beside the paper's (paper/paper_values.toml). Writes
DATA/results/thresholds.json (thresholds-SCALE.json at another scale) and prints the tables
(Markdown with --markdown).
"""
import argparse
import json
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "pipeline"))

import sweep  # noqa: E402

with open(Path(__file__).resolve().parents[1] / "paper_values.toml", "rb") as f:
    PAPER = {fig: v["thresholds"] for fig, v in tomllib.load(f).items() if "thresholds" in v}


def current_hashes(paper, figure, scale, vdwgran):
    """The scene hashes of the figure's sweep at this scale now, default H_shift and the
    readings of PHYSICS.md (results of an older scale definition are left out)."""
    hashes = set()
    for hshift in ("", " ".join(sweep.HSHIFT_READINGS)):
        for points in sweep.expand(paper, figure, scale, vdwgran, hshift).values():
            hashes |= {p["hash"] for p in points}
    return hashes


def runs(data, figure, scale, hashes):
    out = {}
    for f in sorted((Path(data) / "results" / figure).glob("*.json")):
        r = json.loads(f.read_text())
        if r["scale"] != scale or r["scene_hash"] not in hashes:
            continue
        shift = r["summary"]["parameters"]["shift_scale"]
        s = r["summary"]
        largest = averaged(s, "largest_cluster_fraction")
        out.setdefault(shift, []).append({
            "A_d": r["state"]["drive.amplitude_d"], "phase": s["phase"],
            "phase_counts": s.get("phase_counts"),
            "dense_fraction": s["dense_fraction"], "mean_Z_dense": s["mean_Z_dense"],
            "crystalline_dense": s["crystalline_fraction"]["dense"],
            "crystalline_plug": s["crystalline_fraction"].get("plug"),
            "mean_Z_crystalline": s.get("mean_Z_crystalline"),
            "nucleation_s": s.get("nucleation", {}).get("time"),
            "largest_cluster": sum(largest) / len(largest),
            "q6_peaks": s.get("q6_peaks"), "scene_hash": r["scene_hash"]})
    for v in out.values():
        v.sort(key=lambda p: p["A_d"])
    return out


def averaged(summary, key):
    """time_series[key] over the frames the run's averages take (frames.average; all analysed
    frames for an analysis without that window)."""
    values = summary["time_series"][key]
    window = summary["frames"].get("average")
    if not window:
        return values
    first, stride = summary["frames"]["first"], summary["frames"]["stride"]
    return values[(window["first"] - first) // stride:(window["last"] - first) // stride + 1]


def fmt(value, spec):
    return "-" if value is None else format(value, spec)


def transitions(points):
    out = []
    for a, b in zip(points, points[1:]):
        if a["phase"] != b["phase"]:
            out.append({"from": a["phase"], "to": b["phase"], "A_d": 0.5 * (a["A_d"] + b["A_d"]),
                        "error_d": 0.5 * (b["A_d"] - a["A_d"]), "between": [a["A_d"], b["A_d"]]})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="data")
    ap.add_argument("--paper", default="paper")
    ap.add_argument("--vdwgran", default="build/vdwgran")
    ap.add_argument("--scale", default="quick")
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args()
    result = {}
    for figure, phi in [("fig3", 0.20), ("fig4", 0.23)]:
        hashes = current_hashes(a.paper, figure, a.scale, a.vdwgran)
        for shift, pts in sorted(runs(a.data, figure, a.scale, hashes).items()):
            key = f"{figure} phi={phi:.2f} H_shift/H={shift:.4g}"
            result[key] = {"points": pts, "transitions": transitions(pts), "paper": PAPER[figure]}
            print(f"\n{'### ' if a.markdown else ''}{key} ({len(pts)} runs, SCALE={a.scale})\n")
            print("| A/d | phase | dense fraction | Z dense | crystalline (dense) | crystalline (plug) "
                  "| Z crystalline | first nucleus (s) | largest cluster |")
            print("|---|---|---|---|---|---|---|---|---|")
            for p in pts:
                print(f"| {p['A_d']:.3f} | {p['phase']} | {p['dense_fraction']:.3f} | {p['mean_Z_dense']:.2f} "
                      f"| {p['crystalline_dense']:.3f} | {fmt(p['crystalline_plug'], '.3f')} "
                      f"| {fmt(p['mean_Z_crystalline'], '.2f')} | {fmt(p['nucleation_s'], 'g')} "
                      f"| {p['largest_cluster']:.3f} |")
            print("\nTransitions: " + ("; ".join(f"{t['from']} -> {t['to']} at {t['A_d']:.4f} "
                                                 f"+- {t['error_d']:.4f} d" for t in result[key]["transitions"])
                                       or "none"))
            print("Paper: " + "; ".join(f"{k} = {v} d" for k, v in PAPER[figure].items()))
    out = Path(a.data) / "results" / ("thresholds.json" if a.scale == "quick"
                                      else f"thresholds-{a.scale}.json")
    out.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()

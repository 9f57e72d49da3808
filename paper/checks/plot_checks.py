"""paper/figures/checks.{png,pdf}: each side-claim run (checks.toml) beside its reference, the
Fig. 3 run at the same amplitude (same scene but for what the check changes).

Top: dense fraction, crystalline fraction of the dense part, mean Z of the dense part, with the
phase label, per check (filled) and reference (open). Bottom: the q6 distributions of the dense
particles. Everything comes from the committed results in DATA/results/{checks,fig3}.
"""
import json
import tomllib
from pathlib import Path

import figlib  # paper/pipeline, on the path of run.py
import matplotlib.pyplot as plt
import numpy as np

with open(Path(__file__).resolve().parents[1] / "paper_values.toml", "rb") as f:
    Q6 = tomllib.load(f)["q6"]  # the paper's HCP and FCC values


def reference(data, amplitude, scale="quick"):
    """The committed Fig. 3 result (default H_shift) at this amplitude, if any."""
    for f in sorted((Path(data) / "results" / "fig3").glob("*.json")):
        r = json.loads(f.read_text())
        st = r["state"]
        if (r["scale"] == scale and abs(st.get("drive.amplitude_d", -1) - amplitude) < 1e-9
                and "vdw.shift_scale" not in st):
            return r
    return None


def amplitude(sets):
    for s in sets:
        if s.startswith("drive.amplitude_d="):
            return float(s.split("=", 1)[1])
    return None


def plot(points, data, figures_dir, scale="quick"):
    rows = []
    for p in points:
        f = Path(data) / "results" / "checks" / f"{p['hash']}.json"
        if f.exists():
            rows.append((p, json.loads(f.read_text()), reference(data, amplitude(p["sets"]), scale)))
    if not rows:
        print("checks: no results yet, no figure")
        return
    fig, axes = plt.subplots(2, 1, figsize=(9.0, 7.0), height_ratios=[1.0, 1.1])
    ax = axes[0]
    x = np.arange(len(rows))
    for k, (key, label, colour) in enumerate([("dense_fraction", "dense fraction", "tab:blue"),
                                              ("crystal", "crystalline fraction (dense)", "tab:orange"),
                                              ("Z", "mean Z (dense) / 12", "tab:green")]):
        def value(r):
            if r is None:
                return np.nan
            s = r["summary"]
            return {"dense_fraction": s["dense_fraction"],
                    "crystal": s["crystalline_fraction"]["dense"],
                    "Z": s["mean_Z_dense"] / 12.0}[key]
        ax.bar(x + (k - 1) * 0.27, [value(r) for _, r, _ in rows], 0.25, color=colour, label=label)
        ax.scatter(x + (k - 1) * 0.27, [value(ref) for _, _, ref in rows], marker="_", s=160,
                   color="k", zorder=3, label="reference: Fig. 3 run at the same A" if k == 0 else None)
    ax.set_xticks(x, [f"{p['check']}\n{r['summary']['phase']}\n(ref: {ref['summary']['phase'] if ref else '-'})"
                      for p, r, ref in rows], fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    ax.set_title(f"Side claims at SCALE={scale}: check (bars) against the Fig. 3 run at the same A (black)")
    ax = axes[1]
    for p, r, ref in rows:
        h = r["summary"]["histograms"]
        edges = np.asarray(h["q_edges"])
        centres = 0.5 * (edges[1:] + edges[:-1])
        ax.plot(centres, h["q6_dense"], label=p["check"])
    for name, c in Q6.items():
        ax.axvline(c, color="gray", ls="--", lw=0.8)
        ax.text(c, 0.98, name, fontsize=7, ha="center", va="top", transform=ax.get_xaxis_transform())
    ax.set_xlim(0.2, 0.8)
    ax.set_xlabel("q6 (dense particles, frame average over the second half)")
    ax.set_ylabel("probability density")
    ax.legend(fontsize=7, ncol=3, loc="upper left")
    s0 = rows[0][1]["summary"]
    fig.text(0.01, 0.005, f"SCALE={scale}: box {' x '.join(f'{v:g}' for v in s0['box_d'])} d (larger_box: twice Lx), "
             f"dt {s0['parameters']['dt']:g} s, {rows[0][1]['run']['steps']:.3g} steps; "
             "paper/checks/checks.toml, paper/REPRODUCTION.md", fontsize=6.5)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    out = Path(figures_dir)
    out.mkdir(parents=True, exist_ok=True)
    figlib.save_as(fig, out / "checks.pdf", out / "checks.png")
    print(f"wrote    {out / 'checks.png'} ({len(rows)} checks)")

"""Crystal growth against the time step from shared starting states (paper/growth/).

Top: the crystalline fraction of all particles over the 4 s after each start (one panel per
start), one line per dt. Bottom: per start, the growth rate (least-squares slope of that
fraction over the run) and the change of the largest solid cluster at each dt (grey), their
mean over the starts with its standard error (black); and, per dt,
the mean over the starts of the paired difference from the reference step (sweep.toml [plot])
with its standard error (sd / sqrt(n)) and z, the mean over its standard error. A start's
runs share their first frame, so their difference is the time step's alone plus the chaos of
one 4 s history; the spread of the differences over the starts measures the latter."""
import math
import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import figlib

spec, sweep, points = figlib.load()
dts = sorted({p["run.dt"] for p in points})
starts = sorted({p["template"] for p in points})
reference = sweep["plot"]["reference_dt"]
colours = {dt: plt.cm.viridis(i / max(1, len(dts) - 1) * 0.85) for i, dt in enumerate(dts)}
name = {s: Path(s).stem for s in starts}


def series(p, key):
    ts = p.summary["time_series"]
    return np.asarray(ts["time"]), np.asarray(ts[key], float)


OBSERVABLES = [  # (label, value of a run or None)
    ("growth rate: slope of the\ncrystalline fraction (1/s)",
     lambda p: p.summary["nucleation"].get("growth_rate_per_s")),
    ("change of the largest\nsolid cluster / N over the run",
     lambda p: float(np.diff(series(p, "largest_solid_cluster_fraction")[1][[0, -1]])[0])),
    ("change of the plug's\ncrystalline fraction over the run",
     lambda p: float(np.diff(series(p, "plug_crystalline_fraction")[1][[0, -1]])[0])),
]

fig = plt.figure(figsize=(7.4, 7.2))
gs = fig.add_gridspec(2, max(len(starts), len(OBSERVABLES)), height_ratios=[1, 1.05],
                      hspace=0.75, wspace=0.55, left=0.09, right=0.98, top=0.91, bottom=0.13)
by = {(p["template"], p["run.dt"]): p for p in points}
for k, s in enumerate(starts):
    ax = fig.add_subplot(gs[0, k])
    for dt in dts:
        if (s, dt) in by:
            t, cf = series(by[(s, dt)], "crystalline_fraction")
            ax.plot(t, cf, color=colours[dt], lw=1.2, marker=".", ms=3, label=f"{dt:g} s")
    ax.set_title(name[s], fontsize=8)
    ax.set_xlabel("t after the start (s)", fontsize=7)
    if k == 0:
        ax.set_ylabel("crystalline fraction of N")
        ax.legend(fontsize=6.5, title="dt", title_fontsize=6.5)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)

lines = []
for k, (label, value) in enumerate(OBSERVABLES):
    ax = fig.add_subplot(gs[1, k])
    for j, s in enumerate(starts):
        ys = [value(by[(s, dt)]) if (s, dt) in by else None for dt in dts]
        ax.plot([i for i, y in enumerate(ys) if y is not None], [y for y in ys if y is not None],
                color="0.6", lw=0.7, marker="o", ms=3, zorder=1)
    for i, dt in enumerate(dts):  # the mean over the starts, +- its standard error
        v = np.asarray([value(by[(s, dt)]) for s in starts if (s, dt) in by
                        and value(by[(s, dt)]) is not None], float)
        if len(v):
            se = v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else 0.0
            ax.errorbar(i + 0.12, v.mean(), yerr=se, color="k", marker="s", ms=4, capsize=3,
                        zorder=3)
    for i, dt in enumerate(dts):
        diffs = [value(by[(s, dt)]) - value(by[(s, reference)]) for s in starts
                 if (s, dt) in by and (s, reference) in by
                 and value(by[(s, dt)]) is not None and value(by[(s, reference)]) is not None]
        if dt == reference or len(diffs) < 2:
            continue
        d = np.asarray(diffs)
        se = d.std(ddof=1) / math.sqrt(len(d))
        z = d.mean() / se if se > 0 else math.inf
        ax.text(i, 1.01 + 0.2 * (i % 2), f"{d.mean():+.2g}\n+-{se:.2g}\nz={z:+.1f}",
                ha="center", va="bottom", fontsize=6, color=colours[dt],
                transform=ax.get_xaxis_transform())  # neighbours staggered: narrow panels
        lines.append(f"{label.replace(chr(10), ' ')}: dt = {dt:g} s minus {reference:g} s, paired "
                     f"over {len(d)} starts: {d.mean():+.4g} +- {se:.2g}, z = {z:+.1f}")
    ax.set_xticks(range(len(dts)), [f"{dt:g}" for dt in dts], fontsize=7)
    ax.set_xlim(-0.5, len(dts) - 0.5)
    ax.set_xlabel("dt (s)", fontsize=7)
    ax.set_ylabel(label, fontsize=7)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)
print("\n".join(lines))
s = points[0].summary
seconds = sorted({round(p.result["run"]["steps"] * p["run.dt"], 9) for p in points})
fig.suptitle(f"Growth from shared starts at A = {s['parameters']['amplitude_d']:g} d: each start "
             f"(grey) at each dt, their mean (black);\ncoloured: the paired difference from "
             f"{reference:g} s", fontsize=8.5)
note = (f"SCALE={spec['scale']}: box {' x '.join(f'{v:g}' for v in s['box_d'])} d, "
        f"{' / '.join(f'{t:g}' for t in seconds)} s per run from frames of 2e-6 s runs "
        f"(paper/growth/starts/); mean +- standard error of the paired differences over the "
        f"starts, z their ratio; simulator "
        + ", ".join(sorted({str(p.result['run']['simulator']['commit'])[:10] for p in points})))
fig.text(0.995, 0.003, textwrap.fill(note, 110), ha="right", va="bottom", fontsize=6,
         color="0.4", multialignment="right")
figlib.save(fig, spec)

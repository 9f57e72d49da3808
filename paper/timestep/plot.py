"""The time step against the crystallization: runs at each dt (colour) and seed (line style)
from the gas. Top: the plug's crystalline fraction over time. Bottom: per observable, the
ensemble mean of each dt with its standard error (sd / sqrt(n)), and z, the difference of each
dt's mean from that of the reference step (sweep.toml [plot]) over its standard error (|z| < 2:
the two steps are not told apart by these ensembles)."""
import itertools
import math
import textwrap

import matplotlib.pyplot as plt
import numpy as np

import figlib

spec, sweep, points = figlib.load()
dts = sorted({p["run.dt"] for p in points})
reference = sweep["plot"]["reference_dt"]
colours = {dt: plt.cm.tab10(i) for i, dt in enumerate(dts)}
styles = ["-", "--", ":", "-."]

OBSERVABLES = [  # (label, value of a run or None)
    ("nucleation time (s)", lambda s: s["nucleation"]["time"]),
    ("growth rate after\nit (1/s)",
     lambda s: s["nucleation"].get("growth_rate_per_s")),
    ("plug crystalline\nfraction (last 5 s)", lambda s: s["crystalline_fraction"]["plug"]),
    ("largest solid\ncluster / N (last 5 s)", lambda s: s["largest_solid_cluster_fraction"]),
    ("crystal's mean Z\n(last 5 s)", lambda s: s.get("mean_Z_crystalline")),
]


def rank_test(a, b):
    """Two-sided exact Mann-Whitney test of two small samples: the probability, over every
    split of the pooled values into groups of len(a) and len(b), of a U at least as far from
    its mean as the observed one. None (no nucleus in the run) ranks after every time."""
    a = [math.inf if v is None else v for v in a]
    b = [math.inf if v is None else v for v in b]

    def u(x, y):
        return sum((xi > yi) + 0.5 * (xi == yi) for xi in x for yi in y)

    pooled, centre = a + b, len(a) * len(b) / 2
    observed = abs(u(a, b) - centre)
    splits = list(itertools.combinations(range(len(pooled)), len(a)))
    extreme = sum(abs(u([pooled[i] for i in s], [pooled[i] for i in range(len(pooled))
                                                  if i not in s]) - centre) >= observed - 1e-12
                  for s in splits)
    return extreme / len(splits)


def ensemble(values):
    v = np.asarray([x for x in values if x is not None], float)
    if len(v) == 0:
        return None
    se = v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else math.nan
    return {"mean": v.mean(), "se": se, "n": len(v), "missing": len(values) - len(v)}


fig = plt.figure(figsize=(7.2, 7.6))
gs = fig.add_gridspec(2, len(OBSERVABLES), height_ratios=[1.1, 1], hspace=0.55, wspace=0.9,
                      left=0.09, right=0.98, top=0.94, bottom=0.12)
ax = fig.add_subplot(gs[0, :])
for p in sorted(points, key=lambda p: (p["run.dt"], p["run.seed"])):
    ts = p.summary["time_series"]
    ax.plot(ts["time"], ts["plug_crystalline_fraction"], color=colours[p["run.dt"]],
            ls=styles[(p["run.seed"] - 1) % len(styles)], lw=1.1,
            label=f"dt = {p['run.dt']:g} s, seed {p['run.seed']}: {p.phase}")
pc = points[0].summary["thresholds"]["pc_crystalline_fraction"]
ax.axhline(pc, color="0.4", lw=0.8, ls="--")
ax.text(0.0, pc, f" PC-gas threshold {pc:g}", va="bottom", fontsize=7, color="0.3")
ax.set(xlabel="t (s)", ylabel="plug crystalline fraction", ylim=(0, None))
ax.grid(alpha=0.3)
ax.legend(fontsize=6.5, ncol=2, loc="upper left")
a = points[0].summary["parameters"]["amplitude_d"]
ax.set_title(f"From the gas at A = {a:g} d: each time step's runs (colour), seeds (line style)",
             loc="left")

lines = []
for k, (label, value) in enumerate(OBSERVABLES):
    ax = fig.add_subplot(gs[1, k])
    stats = {dt: ensemble([value(p.summary) for p in points if p["run.dt"] == dt]) for dt in dts}
    for i, dt in enumerate(dts):
        st = stats[dt]
        if st is None:
            continue
        ax.errorbar(i, st["mean"], yerr=0 if math.isnan(st["se"]) else st["se"], marker="o",
                    color=colours[dt], capsize=3)
        for p in points:
            v = value(p.summary)
            if p["run.dt"] == dt and v is not None:
                ax.plot(i + 0.15, v, marker=".", color=colours[dt], alpha=0.5, ls="")
    ax.set_xticks(range(len(dts)), [f"{dt:g}" for dt in dts], fontsize=7)
    ax.set_xlim(-0.5, len(dts) - 0.5)
    ax.set_xlabel("dt (s)", fontsize=7)
    ax.set_title(label, fontsize=7)
    ax.tick_params(labelsize=7)
    ref = stats.get(reference)
    for i, dt in enumerate(dts):
        st = stats[dt]
        if dt == reference or not (ref and st and ref["n"] > 1 and st["n"] > 1):
            continue
        z = (st["mean"] - ref["mean"]) / math.hypot(ref["se"], st["se"])
        ax.text(i, ax.get_ylim()[0], f"z={z:+.1f}", ha="center", va="bottom", fontsize=6.5)
        ranks = ""
        if k == 0:  # nucleation: a waiting time, spread as much as its mean; ranks, not z
            p_rank = rank_test([value(p.summary) for p in points if p["run.dt"] == dt],
                               [value(p.summary) for p in points if p["run.dt"] == reference])
            ranks = f", rank test p = {p_rank:.2g}"
            ax.text(i, ax.get_ylim()[1], f"p={p_rank:.2f}", ha="center", va="top", fontsize=6.5)
        lines.append(f"{label.replace(chr(10), ' ')}: dt = {reference:g} s {ref['mean']:.3g} "
                     f"+- {ref['se']:.2g} (n = {ref['n']}), dt = {dt:g} s {st['mean']:.3g} +- "
                     f"{st['se']:.2g} (n = {st['n']}), z = {z:+.1f}{ranks}")
    missing = sum(st["missing"] if st else len([p for p in points if p["run.dt"] == dt])
                  for dt, st in stats.items())
    if missing:
        ax.text(0.5, 0.92, f"{missing} run(s)\nwithout a value", transform=ax.transAxes,
                ha="center", va="top", fontsize=6, color="0.4")
print("\n".join(lines))
s = points[0].summary
seconds = sorted({round(p.result["run"]["steps"] * p["run.dt"], 9) for p in points})
note = (f"SCALE={spec['scale']}: box {' x '.join(f'{v:g}' for v in s['box_d'])} d, "
        f"{' / '.join(f'{t:g}' for t in seconds)} s at each dt; dots: single runs; error "
        f"bars: standard error of the mean; z: difference from dt = {reference:g} s over its "
        f"standard error; simulator "
        + ", ".join(sorted({str(p.result['run']['simulator']['commit'])[:10] for p in points})))
fig.text(0.995, 0.003, textwrap.fill(note, 110), ha="right", va="bottom", fontsize=6,
         color="0.4", multialignment="right")
figlib.save(fig, spec)

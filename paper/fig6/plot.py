"""Fig. 6: the threshold amplitude A* between RCP-gas and PC-gas against the restitution eps.
Every state point is drawn with its phase; A* (black, with the half-gap of the sweep as error)
is the midpoint between the last cluster/RCP-gas amplitude and the first PC-gas one. Dashed: the
paper's fit A*/d = 1.86 (1 - eps^2)^0.92; solid: ours, where two or more A* exist, with the
ranges of c1 and c2 that the half-gaps allow (the fit again with each A* at either end)."""
import itertools

import matplotlib.pyplot as plt
import numpy as np

import figlib

spec, sweep, points = figlib.load()
fit = figlib.paper_values(spec)["fig6"]["fit"]
fig, ax = plt.subplots(figsize=(5.2, 3.8))
eps_values = sorted({p["contact.restitution"] for p in points})
phis = sorted({p["particles.filling_fraction"] for p in points})
stars = []
for p in points:
    c, m = figlib.PHASE_STYLE.get(p.phase, ("k", "x"))
    ax.plot(p["contact.restitution"], p["drive.amplitude_d"], marker=m, color=c, ms=6, ls="",
            alpha=0.8)
for phi in phis:
    for eps in eps_values:
        column = [p for p in points if p["contact.restitution"] == eps
                  and p["particles.filling_fraction"] == phi]
        b = figlib.boundary(column, "drive.amplitude_d", {"cluster", "RCP-gas"}, {"PC-gas"})
        print(f"phi = {phi:g}, eps = {eps:g}: "
              + ", ".join(f"{q['drive.amplitude_d']:g} d {q.phase}"
                          for q in sorted(column, key=lambda q: q["drive.amplitude_d"]))
              + (f"; A* = {b[0]:.4g} +- {b[1]:.2g} d" if b else "; no RCP-gas/PC-gas boundary"))
        if b:
            stars.append((eps, *b))
            ax.errorbar(eps, b[0], yerr=b[1], color="k", marker="*", ms=11, capsize=2)
e = np.linspace(0.6, 0.999, 200)
ax.plot(e, fit["c1"] * (1 - e ** 2) ** fit["c2"], "k--", lw=0.9,
        label=f"paper: $A^*/d = {fit['c1']}(1-\\epsilon^2)^{{{fit['c2']}}}$")
if len(stars) >= 2:
    s = np.array(stars)
    x = np.log(1 - s[:, 0] ** 2)
    c2, logc1 = np.polyfit(x, np.log(s[:, 1]), 1)
    # What the grid allows: the fit again with each A* at either end of its half-gap.
    ends = [np.polyfit(x, np.log(s[:, 1] + s[:, 2] * np.array(signs)), 1)
            for signs in itertools.product((-1, 1), repeat=len(s))]
    c2_lo, c2_hi = min(c[0] for c in ends), max(c[0] for c in ends)
    c1_lo, c1_hi = min(np.exp(c[1]) for c in ends), max(np.exp(c[1]) for c in ends)
    print(f"fit A*/d = c1 (1 - eps^2)^c2 over {len(s)} eps: c1 = {np.exp(logc1):.3g}, "
          f"c2 = {c2:.3g} (paper: {fit['c1']}, {fit['c2']}); with each A* at an end of its "
          f"half-gap: c1 {c1_lo:.3g}-{c1_hi:.3g}, c2 {c2_lo:.3g}-{c2_hi:.3g}")
    ax.plot(e, np.exp(logc1) * (1 - e ** 2) ** c2, "k-", lw=0.9,
            label=f"ours: $c_1 = {np.exp(logc1):.2f}$ ({c1_lo:.2f}-{c1_hi:.2f}), "
                  f"$c_2 = {c2:.2f}$ ({c2_lo:.2f}-{c2_hi:.2f})")
else:
    ax.text(0.02, 0.03, f"A* found at {len(stars)} of {len(eps_values) * len(phis)} eps values: "
            "no fit", transform=ax.transAxes, fontsize=7, color="0.3")
top = max(0.8, max(p["drive.amplitude_d"] for p in points) + 0.05)
ax.set(xlabel=r"restitution $\epsilon$", ylabel="A / d", ylim=(0, top),
       title=f"A* between RCP-gas and PC-gas, phi = {', '.join(f'{v:.2f}' for v in phis)}")
leg = ax.legend(loc="lower left", fontsize=7)
ax.add_artist(leg)
figlib.phase_legend(ax, phases=sorted({p.phase for p in points}, key=figlib.PHASES.index),
                    loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False)
fig.tight_layout(rect=(0, 0.03, 1, 1))
figlib.footer(fig, spec, points)
figlib.save(fig, spec)

"""Fig. 2: the phase of every state point in the phi-A plane (our labels, analysis/phase.cpp),
shaded as regions (each run's phase over A up to the midpoints with its neighbours in its phi
column, the paper's coloured regions), the paths of Figs. 3 and 4 (gray lines), and the paper's
RCP-G/PC-G boundary at eps = 0.9 from its Fig. 6 fit (dashed), and its thresholds along the
Fig. 3 and Fig. 4 paths (black ticks on the phi = 0.20 and 0.23 columns: A0, A1, A2, A'0, A'1).
Prints each column's phase changes (the bracket of amplitudes each lies in)."""
import matplotlib.pyplot as plt
from matplotlib.patches import Rectangle

import figlib

spec, sweep, points = figlib.load()
fig, ax = plt.subplots(figsize=(5.0, 4.0))
for phi in (0.20, 0.23):
    ax.axvline(phi, color="0.85", lw=3, zorder=0)
phis = sorted({p["particles.filling_fraction"] for p in points})
half_width = 0.4 * min((b - a for a, b in zip(phis, phis[1:])), default=0.05)
for phi in phis:
    column = sorted((p for p in points if p["particles.filling_fraction"] == phi),
                    key=lambda p: p["drive.amplitude_d"])
    amps = [p["drive.amplitude_d"] for p in column]
    edges = ([max(0.0, amps[0] - 0.5 * (amps[1] - amps[0]) if len(amps) > 1 else amps[0] - 0.05)]
             + [0.5 * (a + b) for a, b in zip(amps, amps[1:])]
             + [amps[-1] + 0.5 * (amps[-1] - amps[-2]) if len(amps) > 1 else amps[0] + 0.05])
    for p, lo, hi in zip(column, edges, edges[1:]):
        colour = figlib.PHASE_STYLE.get(p.phase, ("k", "x"))[0]
        ax.add_patch(Rectangle((phi - half_width, lo), 2 * half_width, hi - lo, color=colour,
                               alpha=0.25, lw=0, zorder=0.5))
    changes = [f"{a['drive.amplitude_d']:g}-{b['drive.amplitude_d']:g} d ({a.phase} -> {b.phase})"
               for a, b in zip(column, column[1:]) if a.phase != b.phase]
    print(f"phi = {phi:g}: " + (", ".join(changes) if changes else f"{column[0].phase} throughout"))
for p in points:
    c, m = figlib.PHASE_STYLE.get(p.phase, ("k", "x"))
    ax.plot(p["particles.filling_fraction"], p["drive.amplitude_d"], marker=m, color=c, ms=7,
            ls="", mec="k", mew=0.4)
# The paper's thresholds along the paths of Figs. 3 and 4 (its text), as ticks on those columns.
values = figlib.paper_values(spec)
paths = [(phi, figure) for phi, figure in ((0.20, "fig3"), (0.23, "fig4")) if phi in phis]
for phi, figure in paths:
    for name, amp in values[figure]["thresholds"].items():
        ax.plot([phi - half_width, phi + half_width], [amp, amp], color="k", lw=1.4, zorder=3)
        ax.text(phi + half_width, amp, " " + name.split(" ")[0], va="center", fontsize=6)
if paths:
    ax.text(1.04, 0.30, "black ticks: the paper's\nthresholds along the\npaths of Figs. 3 and 4\n"
            "(A0, A1, A2 at phi = 0.20;\nA'0, A'1 at 0.23)", transform=ax.transAxes,
            fontsize=7, va="top")
fit = values["fig6"]["fit"]
a_star = fit["c1"] * (1 - 0.9 ** 2) ** fit["c2"]
ax.axhline(a_star, color="k", ls="--", lw=0.8)
ax.text(ax.get_xlim()[0], a_star, f" paper A* = {a_star:.2f}d (Fig. 6 fit, eps = 0.9)",
        va="bottom", fontsize=7)
ax.set_ylim(bottom=0)
ax.set(xlabel=r"$\bar\phi$", ylabel="A / d", title=sweep["title"].split(": ", 1)[-1])
figlib.phase_legend(ax, phases=sorted({p.phase for p in points}, key=figlib.PHASES.index),
                    loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False)
fig.tight_layout(rect=(0, 0.03, 1, 1))
figlib.footer(fig, spec, points)
figlib.save(fig, spec)

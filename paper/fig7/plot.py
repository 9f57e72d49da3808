"""Fig. 7: phase boundaries in the H-A plane at phi = 0.16, eps = 0.9. Every state point is
drawn with its phase; black squares: the RCP-gas -> PC-gas boundary, blue circles: the PC-gas
-> homogeneous boundary (midpoints of the sweep, half-gap as error), orange: the PC-gas region
between them, lines: fits A*/d = c H^p where two or more boundary points exist. (The paper's
fit constants are not drawn: the unit of H in its fit is not stated.)"""
import matplotlib.pyplot as plt
import numpy as np

import figlib

spec, sweep, points = figlib.load()
fig, ax = plt.subplots(figsize=(5.2, 3.8))
zj = 1e-21
hs = sorted({p["vdw.hamaker"] for p in points})
for p in points:
    c, m = figlib.PHASE_STYLE.get(p.phase, ("k", "x"))
    ax.plot(p["vdw.hamaker"] / zj, p["drive.amplitude_d"], marker=m, color=c, ms=6, ls="",
            alpha=0.8)
lower, upper = [], []
for h in hs:
    column = [p for p in points if p["vdw.hamaker"] == h]
    lo = figlib.boundary(column, "drive.amplitude_d", {"cluster", "RCP-gas"}, {"PC-gas"})
    hi = figlib.boundary(column, "drive.amplitude_d", {"PC-gas"}, {"homogeneous-gas", "liquid"})
    print(f"H = {h:g} J: " + ", ".join(f"{q['drive.amplitude_d']:g} d {q.phase}" for q in
                                      sorted(column, key=lambda q: q["drive.amplitude_d"]))
          + f"; RCP-G/PC-G {'%.4g +- %.2g d' % lo if lo else 'none'}"
          + f"; PC-G/homogeneous {'%.4g +- %.2g d' % hi if hi else 'none'}")
    if lo:
        lower.append((h / zj, *lo))
    if hi:
        upper.append((h / zj, *hi))
    if lo and hi:
        ax.fill_between([h / zj * 0.95, h / zj * 1.05], lo[0], hi[0], color="orange", alpha=0.3)
hgrid = np.geomspace(hs[0] / zj * 0.8, hs[-1] / zj * 1.25, 100)
for data, style, name in [(lower, dict(color="k", marker="s"), "RCP-G / PC-G"),
                          (upper, dict(color="tab:blue", marker="o"), "PC-G / homogeneous")]:
    if not data:
        continue
    d = np.array(data)
    ax.errorbar(d[:, 0], d[:, 1], yerr=d[:, 2], ls="", ms=7, capsize=2, label=name, **style)
    if len(d) >= 2:
        p_exp, logc = np.polyfit(np.log(d[:, 0]), np.log(d[:, 1]), 1)
        print(f"fit {name}: A/d = {np.exp(logc):.3g} (H/zJ)^{p_exp:.3g} over {len(d)} H")
        ax.plot(hgrid, np.exp(logc) * hgrid ** p_exp, color=style["color"], lw=0.9,
                label=f"fit {np.exp(logc):.2f} (H/zJ)$^{{{p_exp:.2f}}}$")
if not lower and not upper:
    ax.text(0.02, 0.03, "no PC-gas state in this sweep: no boundary", transform=ax.transAxes,
            fontsize=7, color="0.3")
ax.set_xscale("log")
ax.set(xlabel="Hamaker constant H (zJ)", ylabel="A / d", ylim=(0, 0.8),
       title=f"phi = {points[0].summary['parameters']['filling_fraction']:.2f}, eps = 0.9")
if lower or upper:
    leg = ax.legend(loc="upper left", fontsize=7)
    ax.add_artist(leg)
figlib.phase_legend(ax, phases=sorted({p.phase for p in points}, key=figlib.PHASES.index),
                    loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False)
fig.tight_layout(rect=(0, 0.03, 1, 1))
figlib.footer(fig, spec, points)
figlib.save(fig, spec)

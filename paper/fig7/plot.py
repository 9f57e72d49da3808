"""Fig. 7: phase boundaries in the H-A plane at phi = 0.16, eps = 0.9. Every state point is
drawn with its phase; the boundaries (midpoints of the sweep, half-gap as error) are the
paper's three: the onset of coexistence (cluster -> RCP-gas or PC-gas, gray triangles), the
RCP-gas -> PC-gas boundary (black squares) and the end of coexistence (RCP-gas or PC-gas ->
homogeneous, blue circles); orange: the PC-gas region; lines: fits A/d = c H^p where a boundary
has two or more points, their exponents beside the paper's (its caption: 0.46 for PC-G /
homogeneous, 0.42 for RCP-G / PC-G; its prefactors are not drawn: the unit of H in them is not
stated)."""
import matplotlib.pyplot as plt
import numpy as np

import figlib

spec, sweep, points = figlib.load()
fig, ax = plt.subplots(figsize=(7.0, 3.8))
zj = 1e-21
hs = sorted({p["vdw.hamaker"] for p in points})
for p in points:
    c, m = figlib.PHASE_STYLE.get(p.phase, ("k", "x"))
    ax.plot(p["vdw.hamaker"] / zj, p["drive.amplitude_d"], marker=m, color=c, ms=6, ls="",
            alpha=0.8)
COEXISTENCE, HOMOGENEOUS = {"RCP-gas", "PC-gas"}, {"homogeneous-gas", "liquid"}
# (name, phases below, phases above, style, the paper's boundary whose exponent it is beside)
BOUNDARIES = [("onset of coexistence", {"cluster"}, COEXISTENCE,
               dict(color="0.45", marker="^"), None),
              ("RCP-G / PC-G", {"cluster", "RCP-gas"}, {"PC-gas"}, dict(color="k", marker="s"),
               "RCP-G / PC-G"),
              ("coexistence / homogeneous", COEXISTENCE, HOMOGENEOUS,
               dict(color="tab:blue", marker="o"), "PC-G / homogeneous")]
paper_exponents = figlib.paper_values(spec)["fig7"]["exponents"]
found = {name: [] for name, *_ in BOUNDARIES}
for h in hs:
    column = [p for p in points if p["vdw.hamaker"] == h]
    at = {name: figlib.boundary(column, "drive.amplitude_d", below, above)
          for name, below, above, *_ in BOUNDARIES}
    print(f"H = {h:g} J: " + ", ".join(f"{q['drive.amplitude_d']:g} d {q.phase}" for q in
                                      sorted(column, key=lambda q: q["drive.amplitude_d"]))
          + "".join(f"; {name} {'%.4g +- %.2g d' % b if b else 'none'}" for name, b in at.items()))
    for name, b in at.items():
        if b:
            found[name].append((h / zj, *b))
    pc = sorted(q["drive.amplitude_d"] for q in column if q.phase == "PC-gas")
    if pc:
        ax.fill_between([h / zj * 0.95, h / zj * 1.05], pc[0], pc[-1], color="orange", alpha=0.3)
hgrid = np.geomspace(hs[0] / zj * 0.8, hs[-1] / zj * 1.25, 100)
for name, _, _, style, paper_name in BOUNDARIES:
    if not found[name]:
        continue
    d = np.array(found[name])
    ax.errorbar(d[:, 0], d[:, 1], yerr=d[:, 2], ls="", ms=7, capsize=2, label=name, **style)
    if len(d) >= 2:
        p_exp, logc = np.polyfit(np.log(d[:, 0]), np.log(d[:, 1]), 1)
        paper = paper_exponents.get(paper_name)
        beside = f" (paper's {paper_name}: {paper})" if paper is not None else ""
        print(f"fit {name}: A/d = {np.exp(logc):.3g} (H/zJ)^{p_exp:.3g} over {len(d)} H{beside}")
        ax.plot(hgrid, np.exp(logc) * hgrid ** p_exp, color=style["color"], lw=0.9,
                label=f"fit {np.exp(logc):.2f} (H/zJ)$^{{{p_exp:.2f}}}$"
                      + (f" (paper: $H^{{{paper}}}$)" if paper is not None else ""))
if not any(found.values()):
    ax.text(0.02, 0.03, "no coexistence in this sweep: no boundary", transform=ax.transAxes,
            fontsize=7, color="0.3")
ax.set_xscale("log")
ax.set(xlabel="Hamaker constant H (zJ)", ylabel="A / d",
       ylim=(0, max(0.8, 1.05 * max(p["drive.amplitude_d"] for p in points))),
       title=f"phi = {points[0].summary['parameters']['filling_fraction']:.2f}, eps = 0.9")
if any(found.values()):
    leg = ax.legend(loc="upper left", bbox_to_anchor=(1.01, 0.5), fontsize=6.5, frameon=False)
    ax.add_artist(leg)
figlib.phase_legend(ax, phases=sorted({p.phase for p in points}, key=figlib.PHASES.index),
                    loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False)
fig.tight_layout(rect=(0, 0.03, 0.72, 1))
figlib.footer(fig, spec, points)
figlib.save(fig, spec)

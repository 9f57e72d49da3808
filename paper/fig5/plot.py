"""Fig. 5: the PC-gas snapshot at phi = 0.20, A = 0.55 d, particles coloured by q6; gas
particles (N_b <= 1, q6 = 0 or 1) in blue as in the paper. Right: the q6 distribution."""
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection
from matplotlib.colors import Normalize

import figlib

spec, sweep, points = figlib.load()
p = points[0]
part = p.result["particles"]
x, y, z, q6 = (np.asarray(part[k]) for k in ("x_d", "y_d", "z_d", "q6"))
nb = np.asarray(part["Z"])
lx, ly, lz = p.summary["box_d"]
# x is periodic: shift it so that the plug (the circular mean of the Z >= 2 particles) is in
# the middle, as in the paper's snapshot, rather than split across the box edge.
angle = 2 * math.pi * x[nb >= 2] / lx
centre = (math.atan2(np.sin(angle).mean(), np.cos(angle).mean()) * lx / (2 * math.pi)) % lx
x = (x - centre + lx / 2) % lx
marks = figlib.q6_marks(spec)
fig, (ax, axh) = plt.subplots(1, 2, figsize=(7.2, 1.4 + 4.6 * lz / lx), layout="constrained",
                              gridspec_kw={"width_ratios": [4, 1]})
order = np.argsort(-y)
norm = Normalize(0.3, 0.7)
cmap = plt.get_cmap("viridis")
colours = cmap(norm(q6))
colours[nb <= 1] = (0.35, 0.55, 0.95, 0.5)
circles = EllipseCollection(np.ones(len(x)), np.ones(len(x)), np.zeros(len(x)), units="xy",
                            offsets=np.column_stack([x, z])[order],
                            offset_transform=ax.transData, facecolors=colours[order],
                            edgecolors="k", linewidths=0.1)
ax.add_collection(circles)
wall = p["drive.amplitude_d"] * math.sin(2 * math.pi * 50.0 * part["time_s"])
for zw in (wall, wall + lz):
    ax.axhline(zw, color="0.3", lw=1.5)
ax.set(xlim=(0, lx), ylim=(-0.8, lz + 0.8), aspect="equal",
       xlabel=f"x / d (periodic; shifted by {lx / 2 - centre:+.1f} d to centre the plug)",
       ylabel="z / d")
ax.set_title(f"A = {p['drive.amplitude_d']:.2f}d, t = {part['time_s']:.3g} s: {p.phase}; "
             f"blue: gas (Z <= 1)", loc="left")
sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
cb = fig.colorbar(sm, ax=ax, pad=0.01, fraction=0.03, label="$q_6$ (Z >= 2)")
for name, v in marks.items():
    cb.ax.axhline(v, color="r", lw=1)
dense = nb >= 2
axh.hist(q6[dense], bins=np.linspace(0, 1, 51), color="0.4", orientation="horizontal")
for name, v in marks.items():
    axh.axhline(v, color="r", lw=0.8, ls="--")
    axh.text(axh.get_xlim()[1], v, name.split()[0], color="r", fontsize=7, va="bottom",
             ha="right")
axh.set(ylim=(0, 1), xlabel="particles (Z >= 2)", ylabel="$q_6$")
fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
figlib.footer(fig, spec, points)
figlib.save(fig, spec)

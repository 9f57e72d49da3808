"""Fig. 1: side views (x-z) of the last frame at phi = 0.10, A = 0.10, 0.46, 0.50 d, the paper's
cluster, coexistence and homogeneous states (top to bottom). Shade: depth y."""
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection

import figlib

spec, sweep, points = figlib.load()
points.sort(key=lambda p: p["drive.amplitude_d"])
paper_states = sweep["plot"]["paper_states"]
lx, ly, lz = points[0].summary["box_d"]
row_h = 7.0 * (lz + 2) / lx + 0.45
fig, axes = plt.subplots(len(points), 1, figsize=(7.0, min(9.5, row_h * len(points) + 0.3)),
                         squeeze=False)
for ax, p, paper_state in zip(axes[:, 0], points, paper_states):
    part = p.result["particles"]
    x, y, z = (np.asarray(part[k]) for k in ("x_d", "y_d", "z_d"))
    order = np.argsort(-y)  # far particles first, near ones on top
    amp = p["drive.amplitude_d"]
    wall = amp * math.sin(2 * math.pi * 50.0 * part["time_s"])
    circles = EllipseCollection(np.ones(len(x)), np.ones(len(x)), np.zeros(len(x)), units="xy",
                                offsets=np.column_stack([x, z])[order],
                                offset_transform=ax.transData, cmap="copper",
                                edgecolors="k", linewidths=0.15)
    circles.set_array(y[order] / ly)
    ax.add_collection(circles)
    for zw in (wall, wall + lz):
        ax.axhline(zw, color="0.3", lw=1.5)
    ax.set_xlim(0, lx)
    ax.set_ylim(-0.8, lz + 0.8)
    ax.set_aspect("equal")
    ax.set_ylabel("z / d")
    ax.set_title(f"A = {amp:.2f}d, t = {part['time_s']:.3g} s: paper {paper_state}, here "
                 f"{p.phase} (N = {len(x)})", loc="left")
axes[-1, 0].set_xlabel("x / d")
fig.suptitle(f"Side views at phi = {points[0].summary['parameters']['filling_fraction']:.2f} "
             f"(vibration along z; shade: depth y)", y=0.995)
fig.tight_layout(rect=(0, 0.02, 1, 0.98))
figlib.footer(fig, spec, points)
figlib.save(fig, spec)

"""The paper's run length (issue 16, hypothesis (a)): for each 100 s run from the gas, the
crystalline fraction of the plug (the dense part, PC-gas threshold dashed), that of all
particles, and the largest solid cluster in particles, over time; a gray line at 30 s, where
the long scale's runs of the same scenes end. The legend gives each run's phase (95-100 s at
SCALE=long), nucleation time and growth rate."""
import matplotlib.pyplot as plt

import figlib

spec, sweep, points = figlib.load()
phi = lambda p: p["particles.filling_fraction"]  # noqa: E731
points.sort(key=lambda p: (phi(p), p["drive.amplitude_d"]))
colours = {(phi(p), p["drive.amplitude_d"]): plt.cm.tab10(i % 10) for i, p in enumerate(points)}
fig = figlib.crystal_time_series(
    spec, points,
    describe=lambda p: (f"phi = {phi(p):.2f}, A = {p['drive.amplitude_d']:.3g} d "
                        f"(N = {p.summary['N']})"),
    style=lambda p: (colours[(phi(p), p["drive.amplitude_d"])], "-"),
    title="Runs from the homogeneous gas for the paper's 100 s")
end = max(p.result["run"]["steps"] * p.summary["parameters"]["dt"] for p in points)
if end > 30:
    for ax in fig.axes:
        ax.axvline(30, color="0.6", lw=0.8, zorder=0)
    fig.axes[0].text(30, fig.axes[0].get_ylim()[1], " 30 s: the long scale's runs end",
                     va="top", fontsize=7, color="0.4")
figlib.save(fig, spec)

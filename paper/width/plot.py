"""The box width against the crystallization from the gas (issue 16, hypothesis (c)): for each
run, the crystalline fraction of the plug (the dense part, PC-gas threshold dashed), that of all
particles, and the largest solid cluster in particles, over time; colour: A, line style: Ly.
The legend gives each run's N, phase (25-30 s at SCALE=long), nucleation time (the first frame
with a solid cluster of the analysis' nucleus size) and growth rate."""
import matplotlib.pyplot as plt

import figlib

spec, sweep, points = figlib.load()
ly = lambda p: p["box.size_d"][1]  # noqa: E731
points.sort(key=lambda p: (p["drive.amplitude_d"], ly(p)))
amplitudes = sorted({p["drive.amplitude_d"] for p in points})
widths = sorted({ly(p) for p in points})
colours = {a: plt.cm.tab10(i % 10) for i, a in enumerate(amplitudes)}
styles = {w: ["-", "--", ":", "-."][i % 4] for i, w in enumerate(widths)}
s = points[0].summary
fig = figlib.crystal_time_series(
    spec, points,
    describe=lambda p: (f"A = {p['drive.amplitude_d']:.3g} d, Ly = {ly(p):g} d "
                        f"(N = {p.summary['N']})"),
    style=lambda p: (colours[p["drive.amplitude_d"]], styles[ly(p)]),
    title=f"Runs from the homogeneous gas at phi = {s['parameters']['filling_fraction']:.2f}, "
          f"Lx = {s['box_d'][0]:g} d: Ly = {', '.join(f'{w:g}' for w in widths)} d")
figlib.save(fig, spec)

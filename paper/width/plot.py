"""The box width against the crystallization from the gas (issue 16, hypothesis (c)): for each
run, the crystalline fraction of the plug (the dense part, PC-gas threshold dashed), that of all
particles, and the largest solid cluster in particles, over time; colour: A, line style: Ly.
The legend gives each run's N, phase (25-30 s at SCALE=long), nucleation time (the first frame
with a solid cluster of the analysis' nucleus size) and growth rate."""
import textwrap

import matplotlib.pyplot as plt
import numpy as np

import figlib

spec, sweep, points = figlib.load()
ly = lambda p: p["box.size_d"][1]  # noqa: E731
points.sort(key=lambda p: (p["drive.amplitude_d"], ly(p)))
amplitudes = sorted({p["drive.amplitude_d"] for p in points})
widths = sorted({ly(p) for p in points})
colours = {a: plt.cm.tab10(i % 10) for i, a in enumerate(amplitudes)}
styles = {w: ["-", "--", ":", "-."][i % 4] for i, w in enumerate(widths)}

panels = [("dense_crystalline_fraction", "crystalline fraction\n(dense part)"),
          ("crystalline_fraction", "crystalline fraction\n(all particles)"),
          ("largest_solid_cluster", "largest solid cluster\n(particles)")]
fig, axes = plt.subplots(len(panels), 1, figsize=(7.0, 7.4), sharex=True)
for p in points:
    s = p.summary
    ts = s["time_series"]
    missing = [k for k, _ in panels if k not in ts]
    if missing:
        raise SystemExit(f"{p.result['scene_hash']}: summary.json has no time_series."
                         f"{missing[0]}: re-analyse with this vdwgran (REANALYSE=1)")
    nuc = s.get("nucleation") or {}
    when = f"nucleus at {nuc['time']:g} s" if nuc.get("time") is not None else "no nucleus"
    rate = nuc.get("growth_rate_per_s")
    label = (f"A = {p['drive.amplitude_d']:.3g} d, Ly = {ly(p):g} d (N = {s['N']}): {p.phase}, "
             f"{when}" + (f", {rate:.3g} of N/s" if rate is not None else ""))
    print(label)
    t = np.asarray(ts["time"])
    for ax, (k, _) in zip(axes, panels):
        ax.plot(t, ts[k], color=colours[p["drive.amplitude_d"]], ls=styles[ly(p)], lw=1.2,
                label=label)
for ax, (_, ylabel) in zip(axes, panels):
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
s = points[0].summary
pc = s["thresholds"]["pc_crystalline_fraction"]
axes[0].axhline(pc, color="0.4", lw=0.8, ls="--")
axes[0].text(0.0, pc, f" PC-gas threshold {pc:g}", va="bottom", fontsize=7, color="0.3")
nucleus = (s.get("nucleation") or {}).get("size")
if nucleus:
    axes[2].axhline(nucleus, color="0.4", lw=0.8, ls="--")
    axes[2].text(0.0, nucleus, f" nucleus: {nucleus} particles", va="bottom", fontsize=7,
                 color="0.3")
axes[-1].set_xlabel("t (s)")
axes[0].legend(fontsize=6.5, loc="upper left")
axes[0].set_title(f"Runs from the homogeneous gas at phi = "
                  f"{s['parameters']['filling_fraction']:.2f}, Lx = {s['box_d'][0]:g} d: "
                  f"Ly = {', '.join(f'{w:g}' for w in widths)} d", loc="left")
steps = points[0].result["run"]["steps"]
dt = s["parameters"]["dt"]
note = (f"SCALE={spec['scale']}: {steps:.3g} steps of {dt:g} s ({steps * dt:g} s); H_shift/H = "
        f"{s['parameters'].get('shift_scale', 'default')}; solid bonds within "
        f"{s['thresholds'].get('solid_rc_d', s['rc_d']):g} d; simulator "
        + ", ".join(sorted({str(p.result['run']['simulator']['commit'])[:10] for p in points})))
fig.text(0.995, 0.003, textwrap.fill(note, 100), ha="right", va="bottom", fontsize=6,
         color="0.4", multialignment="right")
fig.tight_layout(rect=(0, 0.03, 1, 1))
figlib.save(fig, spec)

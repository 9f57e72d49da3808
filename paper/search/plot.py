"""The crystallization search (issue 16): for every run, the crystalline fraction of all
particles, that of the plug (the dense part), and the largest solid cluster over time, one line
per run (colour: A and H_shift/H; line style: seed), with each run's phase label at its end."""
import textwrap

import matplotlib.pyplot as plt
import numpy as np

import figlib

spec, sweep, points = figlib.load()
key = lambda p: (p["vdw.shift_scale"], p["drive.amplitude_d"], p["run.seed"])  # noqa: E731
points.sort(key=key)
families = sorted({(p["vdw.shift_scale"], p["drive.amplitude_d"]) for p in points})
colours = {f: plt.cm.tab10(i % 10) for i, f in enumerate(families)}
styles = ["-", "--", ":", "-."]

panels = [("crystalline_fraction", "crystalline fraction\n(all particles)"),
          ("dense_crystalline_fraction", "crystalline fraction\n(dense part)"),
          ("largest_solid_cluster_fraction", "largest solid cluster\n(fraction of N)")]
fig, axes = plt.subplots(len(panels), 1, figsize=(7.0, 7.4), sharex=True)
for p in points:
    ts = p.summary["time_series"]
    missing = [k for k, _ in panels if k not in ts]
    if missing:
        raise SystemExit(f"{p.result['scene_hash']}: summary.json has no time_series.{missing[0]}: "
                         f"re-analyse with this vdwgran (make search re-runs the analysis when "
                         f"the analysis options change; rm data/runs/H/summary.json forces it)")
    t = np.asarray(ts["time"])
    family = (p["vdw.shift_scale"], p["drive.amplitude_d"])
    label = (f"A = {p['drive.amplitude_d']:.3g} d, H_shift/H = {p['vdw.shift_scale']:.3g}, "
             f"seed {p['run.seed']}: {p.phase}")
    for ax, (k, _) in zip(axes, panels):
        ax.plot(t, ts[k], color=colours[family], ls=styles[(p["run.seed"] - 1) % len(styles)],
                lw=1.2, label=label)
for ax, (_, ylabel) in zip(axes, panels):
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
pc = points[0].summary["thresholds"]["pc_crystalline_fraction"]
axes[1].axhline(pc, color="0.4", lw=0.8, ls="--")
axes[1].text(0.0, pc, f" PC-gas threshold {pc:g}", va="bottom", fontsize=7, color="0.3")
axes[-1].set_xlabel("t (s)")
axes[0].legend(fontsize=6.5, loc="upper left", ncol=1)
axes[0].set_title("Runs started from the homogeneous gas (phi = "
                  f"{points[0].summary['parameters']['filling_fraction']:.2f}), every frame "
                  "analysed", loc="left")
s = points[0].summary
steps = points[0].result["run"]["steps"]
dt = s["parameters"]["dt"]
note = (f"SCALE={spec['scale']}: box {' x '.join(f'{v:g}' for v in s['box_d'])} d, "
        f"{steps:.3g} steps of {dt:g} s ({steps * dt:g} s); solid bonds within "
        f"{s['thresholds'].get('solid_rc_d', s['rc_d']):g} d; simulator "
        + ", ".join(sorted({str(p.result['run']['simulator']['commit'])[:10] for p in points})))
fig.text(0.995, 0.003, textwrap.fill(note, 100), ha="right", va="bottom", fontsize=6,
         color="0.4", multialignment="right")
fig.tight_layout(rect=(0, 0.03, 1, 1))
figlib.save(fig, spec)

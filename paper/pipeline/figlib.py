"""What the plot scripts share: reading a figure's inputs, phase colours, saving reproducibly.

A plot script is called as `plot.py SPEC.json`; SPEC names the figure, its scale and its state
points (swept values and the committed result file of each), its sweep.toml and the paper's
numbers (paper/paper_values.toml). It reads nothing else.
"""
import json
import re
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# The analysis' phase labels (analysis/phase.cpp), in order of rising drive, as the paper names
# them in Figs. 1-3.
PHASES = ["cluster", "RCP-gas", "PC-gas", "liquid", "homogeneous-gas"]
PHASE_STYLE = {"cluster": ("tab:gray", "s"), "RCP-gas": ("tab:cyan", "D"),
               "PC-gas": ("tab:orange", "^"), "liquid": ("tab:purple", "v"),
               "homogeneous-gas": ("tab:blue", "o")}

plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 8,
                     "figure.dpi": 100, "savefig.dpi": 160})


class Point:
    """One state point of the figure: swept values and the committed result."""

    def __init__(self, entry):
        self.hash = entry["hash"]
        self.state = entry["state"]
        with open(entry["result"]) as f:
            self.result = json.load(f)
        self.summary = self.result["summary"]

    def __getitem__(self, key):
        return self.state[key]

    @property
    def phase(self):
        return self.summary["phase"]

    def get(self, key, default=None):
        return self.state.get(key, default)


def load():
    """(spec, sweep definition, points) of the figure this script is drawing."""
    with open(sys.argv[1]) as f:
        spec = json.load(f)
    with open(spec["sweep"], "rb") as f:
        sweep = tomllib.load(f)
    return spec, sweep, [Point(e) for e in spec["points"]]


def paper_values(spec):
    """The paper's numbers (paper/paper_values.toml): thresholds, q6 peaks, the Fig. 6 fit."""
    with open(spec["paper_values"], "rb") as f:
        return tomllib.load(f)


def threshold_marks(spec, figure=None):
    """The paper's thresholds of Fig. 3 or 4 as plot marks: {"A_0": 0.385, ...}."""
    table = paper_values(spec).get(figure or spec["figure"], {}).get("thresholds", {})
    return {re.sub(r"(\d)$", r"_\1", name.split()[0]): a for name, a in table.items()}


def q6_marks(spec):
    """The paper's q6 of HCP and FCC as plot marks: {"c_1 (HCP)": 0.485, "c_2 (FCC)": 0.575}."""
    q6 = paper_values(spec)["q6"]
    return {"c_1 (HCP)": q6["HCP"], "c_2 (FCC)": q6["FCC"]}


def scale_note(spec, points):
    """A footer naming the scale, box, length and H_shift: a reduced run never passes for
    the paper's."""
    s = points[0].summary
    box = " x ".join(f"{v:g}" for v in s["box_d"])
    steps = points[0].result["run"]["steps"]
    shift = points[0].summary["parameters"].get("shift_scale")
    dt = points[0].summary["parameters"]["dt"]
    note = (f"SCALE={spec['scale']}: box {box} d, {steps:.3g} steps of {dt:g} s "
            f"({steps * dt:g} s), H_shift/H = {shift:.4g}")
    commits = sorted({str(p.result["run"]["simulator"]["commit"])[:10] for p in points})
    return note + f", simulator {', '.join(commits)}"


def footer(fig, spec, points):
    import textwrap  # a narrow figure would cut one long line at its left edge
    fig.text(0.995, 0.003, textwrap.fill(scale_note(spec, points), 90), ha="right", va="bottom",
             fontsize=6, color="0.4", multialignment="right")


def save(fig, spec):
    """The figure's PDF and PNG, as SPEC names them."""
    save_as(fig, spec["outputs"]["pdf"], spec["outputs"]["png"])


def save_as(fig, pdf, png):
    """PDF and PNG without dates or versions in them: the same figure gives the same bytes."""
    fig.savefig(pdf, metadata={"CreationDate": None, "ModDate": None})
    fig.savefig(png, metadata={"Software": None})
    plt.close(fig)


def phase_legend(ax, phases=None, **kw):
    from matplotlib.lines import Line2D
    phases = phases or PHASES
    handles = [Line2D([], [], color=PHASE_STYLE[p][0], marker=PHASE_STYLE[p][1], ls="",
                      label=p) for p in phases]
    return ax.legend(handles=handles, **kw)


def rdf(point):
    g = point.summary["rdf"]
    return np.asarray(g["r_d"]), np.asarray(g["g"])


def hist_columns(points, key, axis):
    """Heat map data: one column per point (sorted by `axis`), the histogram `key`."""
    pts = sorted(points, key=lambda p: p[axis])
    h = [np.asarray(p.summary["histograms"][key], float) for p in pts]
    return [p[axis] for p in pts], np.array(h).T


def column_edges(values):
    """Cell edges for a heat map whose columns sit at `values` (unevenly spaced is fine)."""
    v = np.asarray(values, float)
    if len(v) == 1:
        return np.array([v[0] - 0.025, v[0] + 0.025])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def find(points, **state):
    """The point whose swept values match `state` (keys with dots as in sweep.toml)."""
    for p in points:
        if all(abs(p.get(k, np.nan) - v) < 1e-12 for k, v in state.items()):
            return p
    return None


def boundary(points, axis, below, above):
    """Midpoints along `axis` where the phase changes from a label in `below` to one in
    `above`, scanning upwards: the threshold amplitude A* of Figs. 6 and 7. None if absent."""
    pts = sorted(points, key=lambda p: p[axis])
    for lo, hi in zip(pts, pts[1:]):
        if lo.phase in below and hi.phase in above:
            return 0.5 * (lo[axis] + hi[axis]), 0.5 * (hi[axis] - lo[axis])
    return None


def structure_figure(spec, sweep, points):
    """Figs. 3 and 4: g(r) at three amplitudes (a-c), heat maps of the q6 and Z distributions
    against A (d, e), the paper's marked amplitudes as dashed lines, our phase labels on top."""
    from matplotlib.colors import LogNorm
    # A scale may choose its own panels (sweep.toml [scales.<scale>.plot]): the states of the
    # paper's panels sit at other amplitudes when our thresholds do.
    plot = {**sweep.get("plot", {}), **sweep.get("scales", {}).get(spec["scale"], {}).get("plot", {})}
    fig = plt.figure(figsize=(7.2, 6.0))
    gs = fig.add_gridspec(2, 6, height_ratios=[1, 1.25], hspace=0.5, wspace=1.6,
                          left=0.08, right=0.97, top=0.9, bottom=0.17)
    for k, amp in enumerate(plot.get("gr_amplitudes", [])):
        ax = fig.add_subplot(gs[0, 2 * k:2 * k + 2])
        p = find(points, **{"drive.amplitude_d": amp})
        amp_text = f"{amp:.3f}"[:-1] if f"{amp:.3f}".endswith("0") else f"{amp:.3f}"
        ax.set_title(f"({'abc'[k]}) A = {amp_text}d" + (f": {p.phase}" if p else ""))
        ax.set_xlabel("r / d")
        if k == 0:
            ax.set_ylabel("g(r)")
        for r0 in (1.0, np.sqrt(2), np.sqrt(3), 2.0):
            ax.axvline(r0, color="0.8", lw=0.6, zorder=0)
        if p is None:
            ax.text(0.5, 0.5, "not in this scale's sweep", ha="center", va="center",
                    transform=ax.transAxes, color="0.4")
            continue
        r, g = rdf(p)
        ax.plot(r, g, color="k", lw=0.8)
        ax.set_xlim(0.5, r[-1] if len(r) else 4.5)
        ax.set_ylim(bottom=0)
    marks = threshold_marks(spec)
    specs = [("q6", "$q_6$", "(d)", "probability density"),
             ("z", "$Z$", "(e)", "fraction of particles")]
    for k, (key, label, tag, clabel) in enumerate(specs):
        ax = fig.add_subplot(gs[1, 3 * k:3 * k + 3])
        amps, h = hist_columns(points, key, "drive.amplitude_d")
        if key == "q6":
            yedges = np.asarray(points[0].summary["histograms"]["q_edges"])
        else:
            zv = np.asarray(points[0].summary["histograms"]["z_values"])
            yedges = np.concatenate([zv - 0.5, [zv[-1] + 0.5]])
        xedges = column_edges(amps)
        positive = h[h > 0]
        norm = LogNorm(vmin=max(positive.min(), positive.max() * 1e-4), vmax=positive.max()) \
            if positive.size else None
        mesh = ax.pcolormesh(xedges, yedges, np.where(h > 0, h, np.nan), cmap="viridis",
                             norm=norm, shading="flat")
        ax.set_facecolor(plt.get_cmap("viridis")(0.0))
        fig.colorbar(mesh, ax=ax, label=clabel, pad=0.03)
        ax.set_xlim(xedges[0], xedges[-1])
        for name, a in marks.items():
            if xedges[0] <= a <= xedges[-1]:
                ax.axvline(a, color="w", ls="--", lw=0.8)
                ax.text(a, yedges[-1], f"${name}$", ha="center", va="bottom", fontsize=7)
        ordered = sorted(points, key=lambda p: p["drive.amplitude_d"])
        for lo, hi in zip(ordered, ordered[1:]):  # our thresholds: where the label changes
            if lo.phase != hi.phase:
                ax.axvline(0.5 * (lo["drive.amplitude_d"] + hi["drive.amplitude_d"]),
                           color="tab:red", lw=1.0)
        for p in points:
            c, m = PHASE_STYLE.get(p.phase, ("k", "x"))
            ax.plot(p["drive.amplitude_d"], yedges[0] - 0.04 * (yedges[-1] - yedges[0]),
                    marker=m, color=c, ms=4, clip_on=False, ls="")
        crystal = [(p["drive.amplitude_d"], p.summary.get("mean_Z_crystalline"))
                   for p in ordered if p.summary["crystalline_fraction"]["overall"] >= 0.01]
        crystal = [(a, z) for a, z in crystal if z is not None]
        if key == "z" and crystal:  # the paper's "Z near 12" is the crystal's
            ax.plot(*zip(*crystal), ls="", marker="o", mfc="w", mec="k", ms=3.5,
                    label="mean Z of the crystalline particles")
            ax.legend(loc="upper right", fontsize=6.5, frameon=False, labelcolor="w")
        ax.set_xlabel("A / d")
        ax.set_ylabel(label)
        ax.set_title(f"{tag} distribution of {label}", loc="left")
    from matplotlib.lines import Line2D
    shown = sorted({p.phase for p in points}, key=lambda s: PHASES.index(s))
    fig.legend(handles=[Line2D([], [], color=PHASE_STYLE[s][0], marker=PHASE_STYLE[s][1],
                               ls="", label=s) for s in shown],
               title="phase of each run (markers under d, e)", loc="lower center", ncol=5,
               frameon=False, bbox_to_anchor=(0.5, 0.02))
    fig.suptitle(sweep["title"].split(": ", 1)[-1] + "; dashed: the paper's marked amplitudes, "
                 "red: where our phase label changes", y=0.98, fontsize=8.5)
    footer(fig, spec, points)
    return fig


def crystal_time_series(spec, points, describe, style, title):
    """The crystal's history in each run, one line per point (the width and duration sweeps):
    against time, the crystalline fraction of the dense part (the PC-gas threshold dashed), that
    of all particles, and the largest solid cluster in particles (the nucleus size dashed).
    `describe(p)` names a run in the legend (its phase, nucleation time and growth rate are
    added, and the line is printed); `style(p)` gives its line's colour and line style. Footer:
    the scale, the boxes, the lengths, H_shift and the simulators."""
    import textwrap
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
        label = (f"{describe(p)}: {p.phase}, {when}"
                 + (f", {rate:.3g} of N/s" if rate is not None else ""))
        print(label)
        colour, ls = style(p)
        for ax, (k, _) in zip(axes, panels):
            ax.plot(ts["time"], ts[k], color=colour, ls=ls, lw=1.2, label=label)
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
    axes[0].set_title(title, loc="left")
    boxes = sorted({" x ".join(f"{v:g}" for v in p.summary["box_d"]) for p in points})
    lengths = sorted({p.result["run"]["steps"] * p.summary["parameters"]["dt"] for p in points})
    shifts = sorted({str(p.summary["parameters"].get("shift_scale")) for p in points})
    times = ", ".join(f"{t:g}" for t in lengths)
    note = (f"SCALE={spec['scale']}: box {', '.join(boxes)} d; {times} s at dt = "
            f"{s['parameters']['dt']:g} s; H_shift/H = {', '.join(shifts)}; solid bonds"
            f" within {s['thresholds'].get('solid_rc_d', s['rc_d']):g} d; simulator "
            + ", ".join(sorted({str(p.result['run']['simulator']['commit'])[:10] for p in points})))
    fig.text(0.995, 0.003, textwrap.fill(note, 100), ha="right", va="bottom", fontsize=6,
             color="0.4", multialignment="right")
    fig.subplots_adjust(left=0.12, right=0.97, top=0.95, bottom=0.09, hspace=0.12)
    return fig

#!/usr/bin/env python3
"""`make speed-vs-error`: error against cost for dt from 5e-7 to 2e-5 s and both vdW laws.

(a)-(c) come from build/bench/speed_vs_error (pair and wall restitution, energy-balance
residual per injected work, capture speed); (d) runs a short driven scene per dt through
`vdwgran run` + `vdwgran analyze` and takes the L1 distance of the q6 and Z distributions to
the dt = 1e-7 s run. Errors are against dt = 1e-7 s. Writes data/results/speed_vs_error.json
and paper/figures/speed_vs_error.{png,pdf}.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REFERENCE_DT = 1e-7
DRIVEN_SECONDS = 0.05
DRIVEN = """[particles]
filling_fraction = 0.20
[box]
size_d = [20.0, 10.0, 18.5]
[drive]
amplitude_d = 0.5
[run]
seed = 3
"""


def driven_structure(vdwgran, law, dt, workdir):
    """q6 and Z histograms (dense + gas) of the last frame of a short driven run, and its cost."""
    scene = os.path.join(workdir, "driven.toml")
    with open(scene, "w") as f:
        f.write(DRIVEN)
    steps = int(round(DRIVEN_SECONDS / dt))
    rundir = os.path.join(workdir, f"{law}-{dt:g}")
    shutil.rmtree(rundir, ignore_errors=True)
    run = subprocess.run([vdwgran, "run", scene, "-o", rundir, "-q", "--threads", "1",
                          "--set", f"vdw.model=\"{law}\"", "--set", f"run.dt={dt!r}",
                          "--set", f"run.steps={steps}", "--set", f"run.thermo_every={max(1, steps // 10)}",
                          "--set", f"run.snapshot_every={steps}", "--set", f"run.checkpoint_every={steps}"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        return {"failed": (run.stderr or run.stdout).strip().splitlines()[-1]}
    subprocess.run([vdwgran, "analyze", rundir, "-q", "--frames", "-1:"], check=True, capture_output=True)
    with open(os.path.join(rundir, "summary.json")) as f:
        s = json.load(f)
    end = [json.loads(l) for l in open(os.path.join(rundir, "events.jsonl")) if '"end"' in l][-1]
    return {"q6": s["histograms"]["q6"], "z": s["histograms"]["z"],
            "ns_per_particle_step": end["ns_per_particle_step"], "N": s["N"]}


def l1(a, b, width):
    return float(np.sum(np.abs(np.asarray(a) - np.asarray(b))) * width)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="data/results/speed_vs_error.json")
    ap.add_argument("--figure", default="paper/figures/speed_vs_error")
    ap.add_argument("--quick", action="store_true", help="three time steps only")
    a = ap.parse_args()
    probe = [os.path.join(a.build, "bench", "speed_vs_error")] + (["--quick"] if a.quick else [])
    rows = [json.loads(l) for l in subprocess.run(probe, check=True, capture_output=True, text=True).stdout.splitlines()]
    vdwgran = os.path.join(a.build, "vdwgran")
    refused = [r for r in rows if "refused" in r]
    rows = [r for r in rows if "refused" not in r]
    with tempfile.TemporaryDirectory() as work:
        for r in rows:
            print(f"driven run: {r['law']} dt = {r['dt']:g} s", file=sys.stderr)
            r["structure"] = driven_structure(vdwgran, r["law"], r["dt"], work)
    for law in ("shifted", "hamaker"):
        ref = next(r for r in rows if r["law"] == law and r["dt"] == REFERENCE_DT)
        for r in (x for x in rows if x["law"] == law):
            def err(key):
                return None if r[key] is None or ref[key] is None else abs(r[key] - ref[key]) / abs(ref[key])
            r["error"] = {"pair_restitution": err("pair_restitution"), "wall_restitution": err("wall_restitution"),
                          "balance": r["balance_error"], "capture_speed": err("capture_speed")}
            st, rs = r["structure"], ref["structure"]
            if "q6" in st and "q6" in rs:
                r["error"]["q6_l1"] = l1(st["q6"], rs["q6"], 0.01)
                r["error"]["z_l1"] = l1(st["z"], rs["z"], 1.0)
                r["cost_ns_per_particle_per_simulated_second"] = st["ns_per_particle_step"] / r["dt"]
    for r in rows:  # the histograms were only needed for the distances
        for k in ("q6", "z"):
            r["structure"].pop(k, None)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out + ".tmp", "w") as f:
        json.dump({"reference_dt": REFERENCE_DT, "driven_seconds": DRIVEN_SECONDS, "rows": rows,
                   "refused": refused}, f, indent=1)
    os.replace(a.out + ".tmp", a.out)
    plot(rows, a.figure)
    table(rows)
    for r in refused:
        print(f"{r['law']:8s} {r['dt']:7.0e} refused by the scene validation: {r['refused']}")


def cost(r):
    """ns per particle per simulated second: of the driven run when it ran, else of the probe."""
    return r.get("cost_ns_per_particle_per_simulated_second") or r["ns_per_particle_per_simulated_second"]


def plot(rows, stem):
    panels = [("pair_restitution", "(a) pair restitution, relative"), ("wall_restitution", "(a') wall restitution, relative"),
              ("balance", "(b) |E - E0 - (W - D)| / W"), ("capture_speed", "(c) capture speed, relative"),
              ("q6_l1", "(d) q6 distribution, L1"), ("z_l1", "(d') Z distribution, L1")]
    fig, axes = plt.subplots(2, 3, figsize=(12, 7), constrained_layout=True)
    for ax, (key, title) in zip(axes.flat, panels):
        for law, colour in (("shifted", "C0"), ("hamaker", "C3")):
            pts = [(cost(r), r["error"].get(key), r["dt"]) for r in rows if r["law"] == law and r["dt"] != REFERENCE_DT]
            pts = [p for p in pts if p[1] is not None and p[1] > 0]
            if not pts:
                continue
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", color=colour, label=f"{law} (Eq. {4 if law == 'shifted' else 3})")
            for c, e, dt in pts:
                ax.annotate(f"{dt:g}", (c, e), textcoords="offset points", xytext=(3, 3), fontsize=7)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("cost: ns per particle per simulated second")
        ax.set_ylabel("error vs dt = 1e-7 s")
        ax.grid(True, which="both", alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("Speed against error: labels are dt in s (paper: 1e-6 s)")
    os.makedirs(os.path.dirname(stem), exist_ok=True)
    fig.savefig(stem + ".png", dpi=120)
    fig.savefig(stem + ".pdf")


def table(rows):
    print(f"{'law':8s} {'dt':>7s} {'eps_pair':>9s} {'eps_wall':>9s} {'balance':>9s} {'v_capture':>9s} {'q6 L1':>7s} {'Z L1':>7s} {'ns/(p s)':>9s}")
    for r in rows:
        e = r.get("error", {})
        f = lambda v: "   n/a" if v is None else f"{v:9.2e}"
        print(f"{r['law']:8s} {r['dt']:7.0e} {f(e.get('pair_restitution'))} {f(e.get('wall_restitution'))} "
              f"{f(e.get('balance'))} {f(e.get('capture_speed'))} {f(e.get('q6_l1'))} {f(e.get('z_l1'))} "
              f"{f(r.get('cost_ns_per_particle_per_simulated_second'))}"
              + (f"  ({r['structure']['failed']})" if "failed" in r["structure"] else ""))


if __name__ == "__main__":
    main()

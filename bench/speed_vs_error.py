#!/usr/bin/env python3
"""`make speed-vs-error`: the error of each time step (5e-7 .. 2e-5 s, both vdW laws) against
a dt = 1e-7 s reference, as a statistician would measure it, against its cost.

A single collision or a single chaotic run is one draw, not a measurement, so every error here
is a difference of means with its standard error (SE):

(a) pair and wall restitution, (c) capture speed: build/bench/speed_vs_error repeats each probe
    over K contact-onset phases ((k + 1/2) / K of a step, K = 32; 8 for the capture speed, a
    bisection each). Per dt: the mean over phases, their spread (standard deviation) and the bias
    of the mean against the reference's phase mean, with SE = sqrt(sd^2/K + sd_ref^2/K). The
    phases are evenly spaced over one period of the onset, so sd/sqrt(K) overstates the
    uncertainty of their mean: the SE is conservative.
(b) energy-balance residual |E - E0 - (W - D)| / W of a driven 382-particle gas, over S seeds.
(d) driven structure: S seeds of a short driven run (1413 particles, 0.05 s) per dt through
    `vdwgran run` + `vdwgran analyze`; per run the mean q6 and mean Z, and the L1 distance of
    its q6 and Z histograms to the mean histogram of the reference runs of the other seeds. The
    reference's own runs, measured the same way, are the noise floor: what counts is the
    difference of the ensemble means from the reference's against their combined SE.

A dt is "distinguishable" from the reference for an observable when |difference| > 2 SE. The
errors plotted are |difference| (relative to the reference's value for (a) and (c)) with the
SE as error bar; open markers are differences within 2 SE (not resolved). Writes
data/results/speed_vs_error.json (per dt: mean, sd, SE, n, difference and its SE; the samples
too) and paper/figures/speed_vs_error.{png,pdf}, and prints a table. The reference is the
smallest dt run. An estimated 6-10 CPU-minutes in all; a cut-off run continues from its cache.
"""
import argparse
import concurrent.futures
import hashlib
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

DTS = [1e-7, 5e-7, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5]
SETTINGS = {  # dts, phases, capture phases, seeds, driven seconds
    "full": (DTS, 32, 8, 5, 0.05),
    "quick": ([1e-7, 1e-6, 1e-5], 8, 2, 3, 0.05),
    "smoke": ([1e-6, 2e-6, 5e-6], 4, 1, 2, 0.002),  # seconds: the plumbing only (CTest)
}
DRIVEN = """[particles]
filling_fraction = 0.20
[box]
size_d = [20.0, 10.0, 18.5]
[drive]
amplitude_d = 0.5
"""
PHASE_OBSERVABLES = ("pair_restitution", "wall_restitution", "capture_speed")
SEED_OBSERVABLES = ("balance_error", "mean_q6", "mean_z", "q6_l1", "z_l1")
DISTINGUISHABLE_SE = 2.0
PRODUCTION_DT, SCREENING_DT = 2e-6, 5e-6  # s: the scales' step, and the candidate for screening runs


def cpu_run(cmd, log):
    """Runs cmd with its output to the file log; its exit code and CPU seconds (user + system:
    other work on the machine does not count, as it would in wall-clock time)."""
    with open(log, "w") as out:
        child = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    return child.returncode, usage.ru_utime + usage.ru_stime


def driven_structure(vdwgran, law, dt, seed, seconds, workdir):
    """q6 and Z histograms and means of the last frame of a short driven run, and its cost in
    CPU ns per particle-step (the whole process: start-up and output included)."""
    rundir = os.path.join(workdir, f"{law}-{dt:g}-{seed}")
    scene = rundir + ".toml"
    with open(scene, "w") as f:
        f.write(DRIVEN)
    steps = int(round(seconds / dt))
    shutil.rmtree(rundir, ignore_errors=True)
    code, cpu_seconds = cpu_run([vdwgran, "run", scene, "-o", rundir, "-q", "--threads", "1",
                                 "--set", f"vdw.model=\"{law}\"", "--set", f"run.dt={dt!r}", "--set", f"run.seed={seed}",
                                 "--set", f"run.steps={steps}", "--set", f"run.thermo_every={max(1, steps // 10)}",
                                 "--set", f"run.snapshot_every={steps}", "--set", f"run.checkpoint_every={steps}"],
                                rundir + ".log")
    if code != 0:
        lines = open(rundir + ".log").read().strip().splitlines()
        return {"seed": seed, "failed": lines[-1] if lines else f"exit {code}"}
    subprocess.run([vdwgran, "analyze", rundir, "-q", "--frames", "-1:"], check=True, capture_output=True)
    with open(os.path.join(rundir, "summary.json")) as f:
        s = json.load(f)
    shutil.rmtree(rundir, ignore_errors=True)
    return {"seed": seed, "q6_hist": s["histograms"]["q6"], "z_hist": s["histograms"]["z"],
            "mean_q6": s["mean_q6"], "mean_z": s["mean_Z"],
            "cpu_ns_per_particle_step": 1e9 * cpu_seconds / (s["N"] * steps), "N": s["N"]}


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()[:16]


def l1(a, b, width):
    return float(np.sum(np.abs(np.asarray(a) - np.asarray(b))) * width)


def spread(samples):
    """mean, standard deviation (n - 1), standard error and n of the finite samples (no spread
    from one sample)."""
    x = np.array([v for v in samples if v is not None and math.isfinite(v)], dtype=float)
    n = len(x)
    if n == 0:
        return {"mean": None, "sd": None, "se": None, "n": 0}
    if n == 1:
        return {"mean": float(x[0]), "sd": None, "se": None, "n": 1}
    sd = float(np.std(x, ddof=1))
    return {"mean": float(np.mean(x)), "sd": sd, "se": sd / math.sqrt(n), "n": n}


def difference(stat, ref):
    """The difference of two means with its combined standard error, relative to the
    reference's mean too, and whether it exceeds DISTINGUISHABLE_SE of them (None: no SE)."""
    if stat["mean"] is None or ref["mean"] is None:
        return None
    if stat["se"] is None or ref["se"] is None:
        diff = stat["mean"] - ref["mean"]
        return {"diff": diff, "se": None, "relative": diff / (abs(ref["mean"]) or 1.0), "relative_se": None,
                "distinguishable": None}
    diff, se = stat["mean"] - ref["mean"], math.hypot(stat["se"], ref["se"])
    scale = abs(ref["mean"]) or 1.0
    return {"diff": diff, "se": se, "relative": diff / scale, "relative_se": se / scale,
            "distinguishable": bool(abs(diff) > DISTINGUISHABLE_SE * se)}


def structure_samples(runs, reference_runs):
    """Per run: mean q6, mean Z, and the L1 distances of its histograms to the mean of the
    reference runs of the other seeds (so that the reference's own runs give the noise floor)."""
    out = {k: [] for k in ("mean_q6", "mean_z", "q6_l1", "z_l1")}
    for r in runs:
        others = [x for x in reference_runs if x["seed"] != r["seed"]]
        out["mean_q6"].append(r["mean_q6"])
        out["mean_z"].append(r["mean_z"])
        if not others:
            continue
        out["q6_l1"].append(l1(r["q6_hist"], np.mean([x["q6_hist"] for x in others], axis=0), 0.01))
        out["z_l1"].append(l1(r["z_hist"], np.mean([x["z_hist"] for x in others], axis=0), 1.0))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="data/results/speed_vs_error.json")
    ap.add_argument("--figure", default="paper/figures/speed_vs_error")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="three time steps, 8 phases, 3 seeds")
    mode.add_argument("--smoke", action="store_true", help="two time steps, a few samples: seconds (tests)")
    ap.add_argument("--jobs", type=int, default=1, help="probes and runs at a time (costs are CPU time either way)")
    ap.add_argument("--cache", help="where each finished probe and run is kept (default BUILD/speed_vs_error_cache), "
                                    "so that a cut-off make continues; keyed by the executables' SHA-256")
    ap.add_argument("--partial", action="store_true", help="run nothing: report what the cache holds")
    a = ap.parse_args()
    dts, phases, capture_phases, seeds, driven_seconds = SETTINGS["smoke" if a.smoke else "quick" if a.quick else "full"]
    probe = [os.path.join(a.build, "bench", "speed_vs_error"), "--phases", str(phases),
             "--capture-phases", str(capture_phases), "--seeds", str(seeds)]
    vdwgran = os.path.join(a.build, "vdwgran")
    laws = ("shifted", "hamaker")

    cache = a.cache or os.path.join(a.build, "speed_vs_error_cache")
    os.makedirs(cache, exist_ok=True)
    probe_tag = f"{sha256(probe[0])}-K{phases}-Kc{capture_phases}-S{seeds}"
    driven_tag = f"{sha256(vdwgran)}-{driven_seconds!r}s"
    missing = []

    def cached(name, compute):
        path = os.path.join(cache, name + ".json")
        if os.path.exists(path):
            with open(path) as f:
                return json.load(f)
        if a.partial:
            missing.append(name)
            return None
        value = compute()
        with open(path + ".tmp", "w") as f:
            json.dump(value, f)
        os.replace(path + ".tmp", path)
        print(f"done: {name}", file=sys.stderr)
        return value

    def probe_rows(law, dt):
        return cached(f"probe-{probe_tag}-{law}-{dt!r}", lambda: [json.loads(l) for l in subprocess.run(
            probe + ["--laws", law, "--dts", repr(dt)], check=True, capture_output=True, text=True).stdout.splitlines()])

    def driven_run(law, dt, seed, work):
        return cached(f"driven-{driven_tag}-{law}-{dt!r}-{seed}",
                      lambda: driven_structure(vdwgran, law, dt, seed, driven_seconds, work))

    # What the production (2e-6 s) and screening (5e-6 s) steps need first, so that a cut-off
    # make has answered them: their probes and the reference's, their runs, the other probes,
    # the reference's runs, the other runs.
    first = [dt for dt in dts if dt in (min(dts), PRODUCTION_DT, SCREENING_DT)]
    rest = [dt for dt in dts if dt not in first]
    with tempfile.TemporaryDirectory() as work, concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        probes, driven = {}, {}
        def submit_runs(dt_list):
            for dt in dt_list:
                for law in laws:
                    for s in range(1, seeds + 1):
                        driven[(law, dt, s)] = pool.submit(driven_run, law, dt, s, work)
        probes.update({(law, dt): pool.submit(probe_rows, law, dt) for dt in first for law in laws})
        submit_runs([dt for dt in first if dt != min(dts)])
        probes.update({(law, dt): pool.submit(probe_rows, law, dt) for dt in rest for law in laws})
        submit_runs([min(dts)] + rest)
        rows = [r for key in sorted(probes) for r in (probes[key].result() or [])]
        runs = {}
        for (law, dt, s), future in sorted(driven.items()):
            if future.result() is not None:
                runs.setdefault((law, dt), []).append(future.result())
    rows.sort(key=lambda r: (laws.index(r["law"]), r["dt"]))
    refused = [r for r in rows if "refused" in r]
    rows = [r for r in rows if "refused" not in r]
    reference_dt = min(dts)
    for law in ("shifted", "hamaker"):
        law_rows = [r for r in rows if r["law"] == law]
        ref = next((r for r in law_rows if r["dt"] == reference_dt), None)
        if ref is None:
            continue
        ref_runs = [x for x in runs.get((law, reference_dt), []) if "failed" not in x]
        for r in law_rows:
            ok = [x for x in runs.get((r["law"], r["dt"]), []) if "failed" not in x]
            r["driven_failed"] = [x["failed"] for x in runs.get((r["law"], r["dt"]), []) if "failed" in x]
            r.update(structure_samples(ok, ref_runs))
            if ok:
                r["cost_ns_per_particle_per_simulated_second"] = float(np.mean([x["cpu_ns_per_particle_step"] for x in ok])) / r["dt"]
                r["driven_N"] = ok[0]["N"]
            r["stats"] = {k: spread(r.get(k, [])) for k in PHASE_OBSERVABLES + SEED_OBSERVABLES}
        production = next((r for r in law_rows if r["dt"] == PRODUCTION_DT), None)
        for r in law_rows:
            r["vs_reference"] = {k: difference(r["stats"][k], ref["stats"][k]) for k in r["stats"]}
            if production is not None:  # the L1 distances are to the reference's runs: not here
                r["vs_production"] = {k: difference(r["stats"][k], production["stats"][k])
                                      for k in PHASE_OBSERVABLES + ("balance_error", "mean_q6", "mean_z")}
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out + ".tmp", "w") as f:
        json.dump({"reference_dt": reference_dt, "phases": phases, "capture_phases": capture_phases, "seeds": seeds,
                   "driven_seconds": driven_seconds, "distinguishable_at_se": DISTINGUISHABLE_SE,
                   "complete": not missing, "missing": missing,
                   "rows": rows, "refused": refused}, f, indent=1)
    os.replace(a.out + ".tmp", a.out)
    plot(rows, a.figure, reference_dt, phases, capture_phases, seeds)
    table(rows, reference_dt)
    for r in refused:
        print(f"{r['law']:8s} {r['dt']:7.0e} refused by the scene validation: {r['refused']}")


def cost(r):
    """ns per particle per simulated second: of the driven runs when they ran, else of the balance probe."""
    return r.get("cost_ns_per_particle_per_simulated_second") or r["ns_per_particle_per_simulated_second"]


PANELS = [("pair_restitution", True, "(a) pair restitution: |bias| / eps_ref"),
          ("wall_restitution", True, "(a') wall restitution: |bias| / eps_ref"),
          ("capture_speed", True, "(c) capture speed: |bias| / v_ref"),
          ("balance_error", False, "(b) |E - E0 - (W - D)| / W, minus the reference's"),
          ("q6_l1", False, "(d) q6 histogram L1 to the reference, excess"),
          ("z_l1", False, "(d') Z histogram L1 to the reference, excess")]


def plot(rows, stem, reference_dt, phases, capture_phases, seeds):
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), constrained_layout=True)
    for ax, (key, relative, title) in zip(axes.flat, PANELS):
        for law, colour in (("shifted", "C0"), ("hamaker", "C3")):
            pts = []
            for r in rows:
                d = r.get("vs_reference", {}).get(key)
                if r["law"] != law or r["dt"] == reference_dt or d is None or d["se"] is None:
                    continue
                value, se = (abs(d["relative"]), d["relative_se"]) if relative else (abs(d["diff"]), d["se"])
                pts.append((cost(r), value, se, d["distinguishable"], r["dt"]))
            pts = [p for p in pts if p[1] > 0 or p[2] > 0]
            if not pts:
                continue
            xs = [p[0] for p in pts]
            ys = [max(p[1], p[2]) if not p[3] else p[1] for p in pts]  # unresolved: plot at its SE
            ax.plot(xs, ys, "-", color=colour, alpha=0.5, label=f"{law} (Eq. {4 if law == 'shifted' else 3})")
            for x, y, (c, v, se, resolved, dt) in zip(xs, ys, pts):
                lower = min(se, 0.9 * y)  # keep the bar on the log axis
                ax.errorbar([x], [y], yerr=[[lower], [se]], fmt="o", color=colour,
                            mfc=colour if resolved else "white", ms=5, capsize=2)
                ax.annotate(f"{dt:g}", (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("cost: ns per particle per simulated second")
        ax.set_ylabel(f"difference from dt = {reference_dt:g} s")
        ax.grid(True, which="both", alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"Speed against error, labels dt in s (paper: 1e-6 s). Bars: 1 SE; open: within "
                 f"{DISTINGUISHABLE_SE:g} SE of the reference (plotted at max(|diff|, SE)). "
                 f"{phases} onset phases ({capture_phases} for the capture speed), {seeds} seeds", fontsize=10)
    os.makedirs(os.path.dirname(os.path.abspath(stem)), exist_ok=True)
    fig.savefig(stem + ".png", dpi=120)
    fig.savefig(stem + ".pdf")


def table(rows, reference_dt):
    """Differences from the reference +- SE; '*' marks those beyond 2 SE. For the phase
    observables also the spread over phases (sd), relative to the reference's mean."""
    def rel(r, key):
        d, s = r["vs_reference"].get(key), r["stats"][key]
        if d is None or d["se"] is None:
            return f"{'n/a':>27s}"
        return (f"{d['relative']:+9.1e}±{d['relative_se']:7.1e}{'*' if d['distinguishable'] else ' '}"
                f" sd {s['sd'] / abs(s['mean'] - d['diff']):6.0e}")

    def absolute(r, key):
        d = r["vs_reference"].get(key)
        return f"{'n/a':>18s}" if d is None or d["se"] is None else f"{d['diff']:+9.1e}±{d['se']:7.1e}{'*' if d['distinguishable'] else ' '}"

    print(f"differences from dt = {reference_dt:g} s, +- 1 SE; * beyond {DISTINGUISHABLE_SE:g} SE; "
          "restitution and capture relative to the reference, with the spread over phases (sd, relative)")
    print(f"{'law':8s} {'dt':>6s} {'pair restitution':>27s} {'wall restitution':>27s} {'capture speed':>27s} "
          f"{'balance':>18s} {'q6 L1 excess':>18s} {'Z L1 excess':>18s} {'mean q6':>18s} {'mean Z':>18s} {'ns/(p s)':>8s}")
    for r in rows:
        if "vs_reference" not in r:
            continue
        print(f"{r['law']:8s} {r['dt']:6.0e} {rel(r, 'pair_restitution')} {rel(r, 'wall_restitution')} "
              f"{rel(r, 'capture_speed')} {absolute(r, 'balance_error')} {absolute(r, 'q6_l1')} {absolute(r, 'z_l1')} "
              f"{absolute(r, 'mean_q6')} {absolute(r, 'mean_z')} {cost(r):8.1e}"
              + (f"  ({r['driven_failed'][0]})" if r.get("driven_failed") else ""))
    print(f"against dt = {PRODUCTION_DT:g} s (production), +- 1 SE:")
    for r in rows:
        v = r.get("vs_production")
        if not v or r["dt"] == PRODUCTION_DT:
            continue
        cells = []
        for key in PHASE_OBSERVABLES + ("balance_error", "mean_q6", "mean_z"):
            d = v.get(key)
            if d is None or d["se"] is None:
                continue
            x, e = (d["relative"], d["relative_se"]) if key in PHASE_OBSERVABLES else (d["diff"], d["se"])
            cells.append(f"{key} {x:+.1e}±{e:.0e}{'*' if d['distinguishable'] else ''}")
        print(f"  {r['law']:8s} {r['dt']:6.0e} " + ", ".join(cells))
    print(f"distinguishable from dt = {reference_dt:g} s at {DISTINGUISHABLE_SE:g} SE:")
    for law in ("shifted", "hamaker"):
        for key in PHASE_OBSERVABLES + SEED_OBSERVABLES:
            dts = [f"{r['dt']:g}" for r in rows if r["law"] == law and r["dt"] != reference_dt
                   and (r.get("vs_reference", {}).get(key) or {}).get("distinguishable")]
            print(f"  {law:8s} {key:17s} {', '.join(dts) or 'none'}")


if __name__ == "__main__":
    main()

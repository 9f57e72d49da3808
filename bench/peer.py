#!/usr/bin/env python3
"""`make bench-peer`: the benchmark scenes in vdwgran and in Debian's LAMMPS, one core each.

    /usr/bin/python3 bench/peer.py --build build [--reps 5] [--core 0] [--only REGEX] [--check]

The same model written for LAMMPS (29 Sep 2021, Debian 12's `lammps`), in SI units:
  - normal contacts: pair gran/hooke with Kn = contact.stiffness and the dashpot of Eq. (2):
    gran/hooke's damping is gamma_n m_eff v_n, so gamma_n = gamma_pair / (m/2); no tangential
    force (Kt = gamma_t = xmu = 0);
  - van der Waals (Eq. 4 or 3) as pair table (hybrid/overlay), linear in r^2 on a grid that
    LAMMPS takes as it is (RSQ spacing, as many points as pair_style table asks, rhi = the
    cutoff: no spline through the jump of the force at contact), with r = d on the grid: zero
    force for r <= d, the law above; 10001 points from 0.9 d (--table-points): the jump is a
    ramp over 4e-5 d, and the table fits in L2 (98401 points agree 3x closer in --check and
    cost LAMMPS more);
  - the walls: fix wall/gran hooke zplane with wiggle z A 1/nu (both walls move together as
    z_w = A sin(2 pi nu t), the phase set by the step count), gamma_n = gamma_wall / m
    (wall/gran's m_eff is m);
  - fix nve/sphere (velocity Verlet), neighbour skin = run.skin_d d, checked every step
    (rebuilt when some particle moved more than half the skin, as in vdwgran).
The initial state of each scene is vdwgran's own (frame 0 of a one-step `vdwgran run` of the
scene), written as a LAMMPS data file. Each repetition times LAMMPS (200 untimed steps, then
the timed ones: its "Loop time") and vdwgran (bench_step, the same scene at 1 thread: 200 untimed
steps, then at least 2 s), both pinned to the same core, one after the other; the table gives
the medians and the ratio of the medians, and the range of the per-repetition ratios.

--check compares the two models on what can be measured: the restitution of a pair and of a
particle on a wall (vdW off, static walls) in both codes, against the scene's
contact.restitution, and the kinetic energy and positions after 200 steps from the coexistence
state (vdW on, walls moving), where the two integrators part by the dashpot's velocity
(vdwgran's predictor v + dt/2 f/m, LAMMPS's half-step velocity), the table's interpolation and
round-off.
"""
import argparse
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
# name in bench_step, label, scene text (TOML; the coexistence state's is built from its file)
DILUTE = "[particles]\nfilling_fraction = {phi}\n[drive]\namplitude_d = 0.46\n"
SCENES = [
    ("DiluteGas010", "dilute gas phi=0.10", DILUTE.format(phi=0.10), 1000),
    ("DiluteGas020", "dilute gas phi=0.20", DILUTE.format(phi=0.20), 500),
    ("Coexistence020", "coexistence phi=0.20", None, 4000),
]


def coexistence_scene():
    """The TOML of bench::coexistence() (bench/scenes.hpp), from bench/coexistence_state.txt."""
    keys, pos, vel = [], [], []
    for line in open(os.path.join(HERE, "coexistence_state.txt")):
        if line.startswith("# ") and " = " in line:
            keys.append(line[2:].strip())
        elif line.strip() and not line.startswith("#"):
            q = line.split()
            pos.append(f"[{q[0]}, {q[1]}, {q[2]}]")
            vel.append(f"[{q[3]}, {q[4]}, {q[5]}]")
    return ("\n".join(keys) + '\ninit.mode = "explicit"\ninit.positions_d = [' + ",\n".join(pos) +
            "]\ninit.velocities = [" + ",\n".join(vel) + "]\n")


def info(vdwgran, scene_path):
    out = subprocess.run([vdwgran, "info", scene_path, "--json"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def initial_state(vdwgran, scene_path, work):
    """Frame 0 of a one-step run: vdwgran's initial state of the scene (SI), in id order."""
    run = os.path.join(work, "init-run")
    shutil.rmtree(run, ignore_errors=True)
    subprocess.run([vdwgran, "run", scene_path, "-o", run, "-q", "--set", "run.steps=1", "--set",
                    "run.snapshot_every=1", "--set", "run.thermo_every=1"], check=True, capture_output=True)
    with h5py.File(os.path.join(run, "traj.h5"), "r") as f:
        return f["particles/all/position/value"][0], f["particles/all/velocity/value"][0]


TABLE_POINTS = 10001  # --table-points: 400 kB of table, in L2; 2001 parts the positions by 8x more


def vdw_table(path, scene, derived, points):
    """Eq. (4) (or 3) on an r^2 grid with r = d a grid point: LAMMPS uses it unsplined."""
    d, hc = scene["particles"]["diameter"], derived["cutoff"]
    rhi2, lo2 = (d + hc) ** 2, (0.9 * d) ** 2  # overlaps stay far below 0.1 d
    above = round((points - 1) * (rhi2 - d * d) / (rhi2 - lo2))  # grid steps above d^2
    step = (rhi2 - d * d) / above
    below = points - 1 - above
    rlo2 = d * d - below * step
    model = scene["vdw"]["model"]
    if model == "shifted":
        pre, off = derived["hamaker_shift"] * d / 24, d / scene["vdw"]["shift_c"]
        force = lambda h: pre / (h + off) ** 2
        energy = lambda h: -pre * (1 / (h + off) - 1 / (hc + off))
    elif model == "hamaker":
        pre, h0 = scene["vdw"]["hamaker"] * d / 24, scene["vdw"]["saturation"]
        force = lambda h: pre / max(h, h0) ** 2
        energy = lambda h: (-pre * (1 / h - 1 / hc) if h > h0 else
                            -pre * (1 / h0 - 1 / hc) + pre / h0 ** 2 * (h - h0))
    else:
        force = energy = lambda h: 0.0
    with open(path, "w") as out:
        out.write("# vdW law of vdwgran (pair_laws.hpp) for pair_style table linear\n\nVDW\n")
        out.write(f"N {points} RSQ {math.sqrt(rlo2)!r} {d + hc!r}\n\n")
        for k in range(points):
            r2 = rlo2 + k * step if k < points - 1 else rhi2
            r = math.sqrt(r2)
            h = r - d if k > below else 0.0
            # attraction: f = -dU/dr < 0 in LAMMPS's sign (positive is repulsive)
            out.write(f"{k + 1} {r!r} {energy(h)!r} {-force(h) if k > below else 0.0!r}\n")
    return d + hc


def lammps_input(work, name, scene, derived, pos, vel, steps, warm=200, thermo=1000, walls_move=True, vdw=True):
    d, box = scene["particles"]["diameter"], derived
    lx, ly, lz = box["box_x"], box["box_y"], box["box_z"]
    amp = scene["drive"]["amplitude_d"] * d
    m = derived["mass"]
    data = os.path.join(work, f"{name}.data")
    with open(data, "w") as out:
        out.write(f"vdwgran scene {name}\n\n{len(pos)} atoms\n1 atom types\n\n")
        out.write(f"0 {lx!r} xlo xhi\n0 {ly!r} ylo yhi\n{-amp - d!r} {lz + amp + d!r} zlo zhi\n\nAtoms # sphere\n\n")
        for i, (p, v) in enumerate(zip(pos, vel)):
            x, y = p[0] % lx, p[1] % ly
            out.write(f"{i + 1} 1 {d!r} {scene['particles']['density']!r} {x!r} {y!r} {p[2]!r}\n")
        out.write("\nVelocities\n\n")
        for i, v in enumerate(vel):
            out.write(f"{i + 1} {v[0]!r} {v[1]!r} {v[2]!r} 0 0 0\n")
    kn = scene["contact"]["stiffness"]
    gamma_pair, gamma_wall = derived["gamma_pair"] / (0.5 * m), derived["gamma_wall"] / m
    table = os.path.join(work, f"{name}.table")
    cut = vdw_table(table, scene, derived, TABLE_POINTS)
    pair = (f"pair_style hybrid/overlay gran/hooke {kn!r} 0.0 {gamma_pair!r} 0.0 0.0 0 table linear {TABLE_POINTS}\n"
            f"pair_coeff * * gran/hooke\npair_coeff * * table {table} VDW {cut!r}\n") if vdw else \
        f"pair_style gran/hooke {kn!r} 0.0 {gamma_pair!r} 0.0 0.0 0\npair_coeff * *\n"
    # wall/gran's wiggle puts the walls at lo + A - A cos(omega (step - step0) dt), step0 the step
    # at which the fix is made: with lo = -A and the clock then moved on by a quarter period,
    # that is vdwgran's A sin(omega t) from t = 0.
    nu, dt = scene["drive"]["frequency"], scene["run"]["dt"]
    quarter = round(0.25 / (nu * dt))
    if walls_move and abs(quarter * nu * dt - 0.25) > 1e-9:
        raise SystemExit(f"{name}: a quarter drive period is not a whole number of steps of {dt} s")
    lo, hi = (-amp, lz - amp) if walls_move else (0.0, lz)
    wiggle = f" wiggle z {amp!r} {1.0 / nu!r}\nreset_timestep {quarter}" if walls_move else ""
    text = f"""units si
atom_style sphere
dimension 3
boundary p p f
atom_modify map array
read_data {data}
{pair}comm_modify vel yes
neighbor {scene['run']['skin_d'] * d!r} bin
neigh_modify delay 0 every 1 check yes
fix walls all wall/gran hooke {kn!r} 0.0 {gamma_wall!r} 0.0 0.0 0 zplane {lo!r} {hi!r}{wiggle}
fix integrate all nve/sphere
timestep {scene['run']['dt']!r}
compute kinetic all ke
thermo_style custom step c_kinetic
thermo_modify format float %.17g
thermo {thermo}
run {warm}
run {steps}
"""
    path = os.path.join(work, f"{name}.in")
    open(path, "w").write(text)
    return path


def run_lammps(inp, core, work):
    log = inp + ".log"
    subprocess.run(["taskset", "-c", str(core), "lmp", "-in", inp, "-log", log, "-screen", "none", "-nocite"],
                   check=True, cwd=work)
    text = open(log).read()
    loop = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", text)
    seconds, steps, atoms = loop[-1]
    return float(seconds), int(steps), int(atoms), text


def run_vdwgran(bench_step, name, core):
    out = subprocess.run(["taskset", "-c", str(core), bench_step, f"--benchmark_filter=^BM_{name}/1/",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["benchmarks"][0]["ns_per_particle_step"]


def scene_files(vdwgran, work, name, text):
    path = os.path.join(work, f"{name}.toml")
    open(path, "w").write(text)
    j = info(vdwgran, path)
    return path, j["scene"], j["derived"]


def check(args, work):
    """Restitution of a pair and on a wall, and 200 steps from the coexistence state, in both codes."""
    vdwgran = os.path.join(args.build, "vdwgran")
    print("model check, LAMMPS against vdwgran (same scene parameters):")
    _, scene, derived = scene_files(vdwgran, work, "coex", coexistence_scene())
    d = scene["particles"]["diameter"]
    e = scene["contact"]["restitution"]
    for what, pos, vel in (("pair", [[10 * d, 5 * d, 9 * d], [11.05 * d, 5 * d, 9 * d]], [[0.01, 0, 0], [-0.01, 0, 0]]),
                           ("wall", [[10 * d, 5 * d, 0.55 * d]], [[0, 0, -0.01]])):
        inp = lammps_input(work, f"restitution-{what}", scene, derived, np.array(pos), np.array(vel), steps=4000,
                           warm=0, thermo=4000, walls_move=False, vdw=False)
        text = run_lammps(inp, args.core, work)[3]
        ke = [float(x) for x in re.findall(r"^\s*\d+\s+([0-9.eE+-]+)\s*$", text, re.M)]
        # vdwgran: the same bodies, vdW off, walls at rest
        toml = os.path.join(work, f"restitution-{what}.toml")
        rows = lambda q: ", ".join(f"[{a[0] / d!r}, {a[1] / d!r}, {a[2] / d!r}]" for a in q)
        open(toml, "w").write(
            f"box.size_d = {scene['box']['size_d']}\nrun.dt = {scene['run']['dt']!r}\nvdw.model = \"off\"\n"
            f"drive.amplitude_d = 0.0\ninit.mode = \"explicit\"\ninit.positions_d = [{rows(pos)}]\n"
            f"init.velocities = [{', '.join(str(list(v)) for v in vel)}]\nrun.steps = 4000\n"
            f"run.thermo_every = 4000\nrun.snapshot_every = 4000\n")
        run = os.path.join(work, f"restitution-{what}-run")
        subprocess.run([vdwgran, "run", toml, "-o", run, "-q"], check=True, capture_output=True)
        with h5py.File(os.path.join(run, "traj.h5"), "r") as f:
            ours = f["observables/kinetic_energy/value"][:]
        print(f"  {what} restitution (vdW off, 0.01 m/s, dt = {scene['run']['dt']} s): LAMMPS"
              f" {math.sqrt(ke[-1] / ke[0]):.5f}, vdwgran {math.sqrt(ours[-1] / ours[0]):.5f},"
              f" contact.restitution {e}")
    # Steps from the coexistence state (vdW on, walls moving): kinetic energy, and how far the
    # positions part (the dashpots' velocities differ by O(dt^2 df/dt)).
    steps = 200
    path = os.path.join(work, "coex.toml")
    run = os.path.join(work, "coex-run")
    shutil.rmtree(run, ignore_errors=True)
    subprocess.run([vdwgran, "run", path, "-o", run, "-q", "--set", f"run.steps={steps}", "--set",
                    f"run.thermo_every={steps}", "--set", f"run.snapshot_every={steps}"], check=True, capture_output=True)
    with h5py.File(os.path.join(run, "traj.h5"), "r") as f:
        ke_ours = f["observables/kinetic_energy/value"][:]
        pos0, pos1 = f["particles/all/position/value"][0], f["particles/all/position/value"][-1]
        vel0 = f["particles/all/velocity/value"][0]
    inp = lammps_input(work, "coex-check", scene, derived, pos0, vel0, steps=steps, warm=0, thermo=steps)
    dump = os.path.join(work, "coex-check.dump")
    with open(inp, "a") as out:
        out.write(f"write_dump all custom {dump} id x y z modify sort id format float %.17g\n")
    text = run_lammps(inp, args.core, work)[3]
    ke_lmp = [float(x) for x in re.findall(r"^\s*\d+\s+([0-9.eE+-]+)\s*$", text, re.M)]
    theirs = np.loadtxt(dump, skiprows=9)[:, 1:4]
    gap = theirs - pos1
    for k, side in ((0, derived["box_x"]), (1, derived["box_y"])):
        gap[:, k] -= side * np.round(gap[:, k] / side)
    print(f"  coexistence state, {steps} steps: kinetic energy vdwgran {ke_ours[0]:.6e} -> {ke_ours[-1]:.6e} J,"
          f" LAMMPS {ke_lmp[0]:.6e} -> {ke_lmp[-1]:.6e} J (ratio {ke_lmp[-1] / ke_ours[-1]:.6f});"
          f" largest position difference {np.abs(gap).max() / d:.2e} d")


def write_record(path, record):
    """The medians, merged into PATH (scenes measured earlier and not now are kept), for
    `make bench`'s peer column: written whole to PATH.tmp, then renamed."""
    try:
        with open(path) as f:
            old = json.load(f)
    except (OSError, ValueError):
        old = {}
    stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    old.update({name: dict(r, measured=stamp) for name, r in record.items()})
    with open(path + ".tmp", "w") as f:
        json.dump(old, f, indent=1)
    os.replace(path + ".tmp", path)
    print(f"(written to {path}: make bench shows the LAMMPS column from it)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--core", type=int, default=0)
    ap.add_argument("--only", default="", help="regular expression of scene names")
    ap.add_argument("--check", action="store_true", help="compare the two models first")
    ap.add_argument("--table-points", type=int, default=TABLE_POINTS, help="points of LAMMPS's vdW table")
    args = ap.parse_args()
    globals()["TABLE_POINTS"] = args.table_points
    vdwgran, bench_step = os.path.join(args.build, "vdwgran"), os.path.join(args.build, "bench", "bench_step")
    work = tempfile.mkdtemp(prefix="vdwgran-peer-")
    try:
        if args.check:
            check(args, work)
        todo = [s for s in SCENES if re.search(args.only, s[0])]
        inputs = {}
        for name, label, text, steps in todo:
            path, scene, derived = scene_files(vdwgran, work, name, text or coexistence_scene())
            pos, vel = initial_state(vdwgran, path, work)
            inputs[name] = lammps_input(work, name, scene, derived, pos, vel, steps)
        ours, theirs = {s[0]: [] for s in todo}, {s[0]: [] for s in todo}
        for rep in range(args.reps):
            for name, *_ in todo:
                seconds, steps, atoms, _ = run_lammps(inputs[name], args.core, work)
                theirs[name].append(1e9 * seconds / (steps * atoms))
                ours[name].append(run_vdwgran(bench_step, name, args.core))
        print(f"{'scene':22s} {'N':>6s} {'vdwgran':>8s} {'LAMMPS':>8s} {'ratio':>6s} {'(range)':>12s}   ns per particle-step,"
              f" one core (core {args.core}), medians of {args.reps}")
        record = {}
        for name, label, *_ in todo:
            a, b = statistics.median(ours[name]), statistics.median(theirs[name])
            ratios = [y / x for x, y in zip(ours[name], theirs[name])]
            atoms = info(vdwgran, os.path.join(work, f"{name}.toml"))["derived"]["N"]
            print(f"{label:22s} {atoms:6.0f} {a:8.1f} {b:8.1f} {b / a:6.2f} {min(ratios):5.2f}-{max(ratios):5.2f}")
            record[name] = {"N": atoms, "vdwgran_ns": a, "lammps_ns": b, "ratio": b / a,
                            "ratio_range": [min(ratios), max(ratios)], "reps": args.reps}
        write_record(os.path.join(args.build, "bench", "peer.json"), record)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())

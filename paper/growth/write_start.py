#!/usr/bin/env python3
"""Writes a starting state of the growth sweep: one frame of a run as a scene of its own.

    /usr/bin/python3 paper/growth/write_start.py RUN_DIR TIME_S OUT.toml

RUN_DIR holds a run of the pipeline (scene.toml, its resolved scene; traj.h5). The frame at
TIME_S (a whole number of drive periods, where a run started from it has its walls where the
original had them) becomes init.mode = "explicit" with the frame's positions (in d, to 1e-12 d)
and velocities (m/s, 10 significant digits); every other table of the resolved scene is kept
but [run], which the sweep sets (dt, steps, output intervals), and
particles.filling_fraction (N is the number of rows). The header names the source run, frame,
time and step, so the state is traced to the run and commit that made it (data/events.jsonl).
"""
import os
import sys
import tomllib

import h5py
import numpy as np


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    run, t_wanted, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    if os.path.exists(out):
        sys.exit(f"write_start.py: {out} exists; remove it first (a committed start is an input)")
    with open(os.path.join(run, "scene.toml"), "rb") as f:
        scene = tomllib.load(f)
    d, nu = scene["particles"]["diameter"], scene["drive"]["frequency"]
    with h5py.File(os.path.join(run, "traj.h5"), "r") as f:
        times = f["particles/all/position/time"][:]
        k = int(np.argmin(abs(times - t_wanted)))
        if abs(times[k] - t_wanted) > 1e-9:
            sys.exit(f"write_start.py: {run}/traj.h5 has no frame at t = {t_wanted} s "
                     f"(frames at {times[0]:g} .. {times[-1]:g} s)")
        pos, vel = f["particles/all/position/value"][k] / d, f["particles/all/velocity/value"][k]
        step = int(f["particles/all/position/step"][k])
    phase = (times[k] * nu) % 1.0
    if min(phase, 1.0 - phase) > 1e-9:
        sys.exit(f"write_start.py: t = {times[k]} s is at wall phase {phase:.6f}, not 0")
    lines = [f"# Starting state of paper/growth/: frame {k} (t = {times[k]!r} s, step {step}) of the",
             f"# run {os.path.basename(os.path.normpath(run))} (data/runs/, data/events.jsonl), written by",
             "# paper/growth/write_start.py. Every key of that run's resolved scene but [run] and",
             "# particles.filling_fraction; the sweep sets the time step and the length."]
    for table, keys in scene.items():
        if table in ("run", "init"):
            continue
        lines.append(f"\n[{table}]")
        lines += [f"{key} = {toml_value(v)}" for key, v in keys.items() if key != "filling_fraction"]
    lines.append('\n[init]\nmode = "explicit"\npositions_d = [')
    lines += [f"[{p[0]:.12f}, {p[1]:.12f}, {p[2]:.12f}]," for p in pos]
    lines.append("]\nvelocities = [")
    lines += [f"[{v[0]:.9e}, {v[1]:.9e}, {v[2]:.9e}]," for v in vel]
    lines.append("]")
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, out)
    print(f"{out}: N = {len(pos)}, t = {times[k]} s of {run}")


if __name__ == "__main__":
    main()

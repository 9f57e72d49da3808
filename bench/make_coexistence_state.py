#!/usr/bin/env python3
"""Writes bench/coexistence_state.txt, the benchmark's coexistence state, from one frame of a run.

    /usr/bin/python3 bench/make_coexistence_state.py RUN_DIR [FRAME]

RUN_DIR/traj.h5 and RUN_DIR/scene.toml; FRAME (default: the last) must fall on a wall phase of
zero (a whole number of drive periods), where a run started from it (init.mode = "explicit",
t = 0) has its walls where the original had them. The file: '#' lines with the run, the
frame's time and step, the wall phase and the scene keys the benchmark copies; then one line
per particle in id order, x y z in d and vx vy vz in m/s.
"""
import os
import sys

import h5py
import numpy as np

KEYS = ("box.size_d", "drive.amplitude_d", "drive.frequency",
        "vdw.shift_scale", "run.dt", "run.skin_d")


def scene_values(text):
    values, table = {}, ""
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if line.startswith("["):
            table = line.strip("[]")
        elif "=" in line:
            k, v = (s.strip() for s in line.split("=", 1))
            values[f"{table}.{k}"] = v
    return values


def main():
    run = sys.argv[1]
    with h5py.File(f"{run}/traj.h5", "r") as f:
        frames = f["particles/all/position/time"][:]
        k = int(sys.argv[2]) if len(sys.argv) > 2 else len(frames) - 1
        pos, vel = f["particles/all/position/value"][k], f["particles/all/velocity/value"][k]
        t, step = float(frames[k]), int(f["particles/all/position/step"][k])
    scene = scene_values(open(f"{run}/scene.toml").read())
    d, nu = float(scene["particles.diameter"]), float(scene["drive.frequency"])
    phase = (t * nu) % 1.0
    if min(phase, 1.0 - phase) > 1e-9:
        sys.exit(f"frame {k} at t = {t} s: wall phase {phase} is not zero")
    with open("bench/coexistence_state.txt", "w") as out:
        out.write(f"# coexistence state: frame {k} of data/runs/{os.path.basename(os.path.normpath(run))}/traj.h5\n")
        out.write(f"# time {t!r} step {step} wall_phase 0\n")
        for key in KEYS:
            out.write(f"# {key} = {scene[key]}\n")
        out.write("# x_d y_d z_d vx vy vz (m/s), in particle-id order\n")
        for p, v in zip(pos / d, vel):
            out.write(f"{p[0]:.12f} {p[1]:.12f} {p[2]:.12f} {v[0]:.9e} {v[1]:.9e} {v[2]:.9e}\n")
    print(f"bench/coexistence_state.txt: N = {len(pos)}, t = {t} s")


if __name__ == "__main__":
    main()

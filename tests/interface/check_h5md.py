#!/usr/bin/env python3
"""traj.h5 against the rules of H5MD 1.1 and its units module 1.0, read with h5py.

Runs a small scene (a few hundred particles, 2000 steps, 5 frames) and checks:
- the file: HDF5 format version 2 (superblock >= 2), as H5MD recommends;
- /h5md: version [1, 1]; author (name, the person) and creator (name, version, the program),
  each a scalar ASCII string attribute; /h5md/modules/units with version [1, 0] and system;
- every `unit` attribute: scalar dataspace, fixed-length ASCII string (units module), and a
  unit string of its grammar (an optional leading number, then symbols with signed powers);
- /particles/all: box (dimension 3, boundary [3] of periodic/none, edges [3]); position and
  velocity as time-dependent elements (step int [F], time float [F], value [F][N][3], the same
  steps); diameter and mass as time-independent elements [N] equal to /parameters/derived;
- /observables: each a time-dependent element; wall_position at every frame, equal to the
  drive A sin(2 pi nu t) and Lz + A sin(2 pi nu t).

usage: check_h5md.py VDWGRAN SCRATCH
"""
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

SCENE = """
[particles]
count = 300
[box]
size_d = [12.0, 12.0, 10.0]
[drive]
amplitude_d = 0.4
[run]
steps = 2000
thermo_every = 100
snapshot_every = 500
"""

UNIT_FACTOR = re.compile(r"^[A-Za-z]+([+-][1-9][0-9]*)?$")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
    return ok


def string_attribute(obj, name, where):
    """The attribute as text, checking it is a scalar ASCII string; None if absent."""
    if not check(name in obj.attrs, f"{where}: no attribute {name}"):
        return None
    attr = obj.attrs.get_id(name)
    t = attr.get_type()
    check(isinstance(t, h5py.h5t.TypeStringID), f"{where}@{name}: not a string")
    check(attr.shape == (), f"{where}@{name}: dataspace {attr.shape}, scalar expected")
    if isinstance(t, h5py.h5t.TypeStringID):
        check(t.get_cset() == h5py.h5t.CSET_ASCII, f"{where}@{name}: not ASCII")
    v = obj.attrs[name]
    return v.decode("ascii") if isinstance(v, bytes) else str(v)


def check_unit(obj, where):
    unit = string_attribute(obj, "unit", where)
    if unit is None:
        return
    t = obj.attrs.get_id("unit").get_type()
    check(not t.is_variable_str(), f"{where}@unit: variable-length; the units module asks for fixed-length")
    factors = unit.split(" ")
    if factors and re.match(r"^[0-9]+(\.[0-9]+)?$", factors[0]):
        factors = factors[1:]
    symbols = [re.sub(r"[+-][0-9]+$", "", f) for f in factors]
    check(factors and all(UNIT_FACTOR.match(f) for f in factors) and len(set(symbols)) == len(symbols),
          f"{where}@unit = {unit!r}: not a unit string of the units module")


def check_time_series(group, where, inner_shape=None):
    for part in ("step", "time", "value"):
        if not check(part in group and isinstance(group[part], h5py.Dataset), f"{where}: no dataset {part}"):
            return None
    step, time, value = group["step"], group["time"], group["value"]
    check(step.dtype.kind in "iu" and step.ndim == 1, f"{where}/step: Integer[variable] expected")
    check(time.dtype.kind == "f" and time.shape == step.shape, f"{where}/time: Float[variable] as step")
    check(value.shape[0] == step.shape[0], f"{where}/value: {value.shape[0]} rows, step has {step.shape[0]}")
    check(value.maxshape[0] is None, f"{where}/value: the first dimension is not extensible")
    if inner_shape is not None:
        check(value.shape[1:] == inner_shape, f"{where}/value: shape {value.shape}, [F]{list(inner_shape)} expected")
    check(np.all(np.diff(step[()]) > 0), f"{where}/step: not increasing")
    check_unit(time, f"{where}/time")
    return step[()]


def main():
    vdwgran, scratch = sys.argv[1], Path(sys.argv[2])
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    (scratch / "scene.toml").write_text(SCENE)
    run_dir = scratch / "run"
    env = {"VDWGRAN_AUTHOR": "A. Tester", "VDWGRAN_AUTHOR_EMAIL": "tester@example.org", "PATH": "/usr/bin:/bin"}
    subprocess.run([vdwgran, "run", str(scratch / "scene.toml"), "-o", str(run_dir), "-q", "--threads", "1"],
                   check=True, env=env, stdout=subprocess.DEVNULL)
    path = run_dir / "traj.h5"

    with h5py.File(path, "r") as f:
        super_version = f.id.get_create_plist().get_version()[0]
        check(super_version >= 2, f"superblock version {super_version}: H5MD recommends file format version 2")

        h5md = f["h5md"]
        check(list(h5md.attrs["version"]) == [1, 1], "/h5md@version is not [1, 1]")
        check(h5md.attrs["version"].dtype.kind in "iu", "/h5md@version is not integer")
        check(string_attribute(h5md["author"], "name", "/h5md/author") == "A. Tester",
              "/h5md/author@name is not the person who ran it (VDWGRAN_AUTHOR)")
        check(string_attribute(h5md["author"], "email", "/h5md/author") == "tester@example.org",
              "/h5md/author@email")
        check(string_attribute(h5md["creator"], "name", "/h5md/creator") == "vdwgran", "/h5md/creator@name")
        check(bool(string_attribute(h5md["creator"], "version", "/h5md/creator")), "/h5md/creator@version empty")
        if check("modules/units" in h5md, "/h5md/modules/units is not declared"):
            units = h5md["modules/units"]
            check(list(units.attrs.get("version", [])) == [1, 0], "/h5md/modules/units@version is not [1, 0]")
            check(string_attribute(units, "system", "/h5md/modules/units") == "SI", "units@system is not SI")

        derived = f["parameters/derived"].attrs
        n = int(derived["N"])
        allp = f["particles/all"]
        box = allp["box"]
        check(int(box.attrs["dimension"]) == 3, "box@dimension is not 3")
        boundary = [b.decode() if isinstance(b, bytes) else b for b in box.attrs["boundary"]]
        check(boundary == ["periodic", "periodic", "none"], f"box@boundary = {boundary}")
        check(box["edges"].shape == (3,), "box/edges is not [3]")
        check_unit(box["edges"], "/particles/all/box/edges")
        check(np.allclose(box["edges"][()], [derived["box_x"], derived["box_y"], derived["box_z"]]), "box/edges")

        steps = {}
        for name in ("position", "velocity"):
            steps[name] = check_time_series(allp[name], f"/particles/all/{name}", (n, 3))
            check_unit(allp[name]["value"], f"/particles/all/{name}/value")
        check(np.array_equal(steps["position"], steps["velocity"]), "position and velocity steps differ")
        check(list(steps["position"]) == [0, 500, 1000, 1500, 2000], f"frames at {steps['position']}")
        for name, key, unit in (("diameter", "diameter", "m"), ("mass", "mass", "kg")):
            if check(name in allp and isinstance(allp[name], h5py.Dataset), f"no /particles/all/{name}"):
                ds = allp[name]
                check(ds.shape == (n,) and ds.dtype.kind == "f", f"/particles/all/{name}: Float[N] expected")
                check(np.all(ds[()] == derived[key]), f"/particles/all/{name} != /parameters/derived@{key}")
                check_unit(ds, f"/particles/all/{name}")
                check(string_attribute(ds, "unit", name) == unit, f"/particles/all/{name}@unit is not {unit}")

        obs = f["observables"]
        for name in obs:
            check_time_series(obs[name], f"/observables/{name}")
        if check("wall_position" in obs, "no /observables/wall_position (the walls at every frame)"):
            walls = obs["wall_position"]
            check(np.array_equal(walls["step"][()], steps["position"]), "wall_position is not at every frame")
            t = walls["time"][()]
            a = 0.4 * derived["diameter"]
            z_bottom = a * np.sin(2 * math.pi * derived["frequency"] * t)
            check(np.allclose(walls["value"][:, 0], z_bottom, rtol=0, atol=1e-12 * a), "wall_position bottom")
            check(np.allclose(walls["value"][:, 1], derived["box_z"] + z_bottom, rtol=0, atol=1e-12 * a),
                  "wall_position top")
            check(string_attribute(walls["value"], "unit", "wall_position") == "m", "wall_position@unit")

        # Every unit attribute in the file follows the units module.
        seen = []

        def visit(name, obj):
            if "unit" in obj.attrs:
                seen.append(name)
                check_unit(obj, "/" + name)
        f.visititems(visit)
        check(len(seen) >= 10, f"only {len(seen)} unit attributes")

    for fail in failures:
        print("FAIL:", fail)
    if not failures:
        print(f"OK: {path} follows H5MD 1.1 and the units module ({len(seen)} unit attributes, "
              f"superblock {super_version})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

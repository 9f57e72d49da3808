"""A figure's sweep, expanded at one scale into state points keyed by the simulator's scene hash.

A state point is the paper's scene (paper/scene.toml, the one template) plus `--set` overrides:
first the scale's sizes and lengths (paper/scales.toml), then what the figure holds fixed and
one value of every sweep axis (paper/figN/sweep.toml [fixed] and [axes]); a sweep whose runs
start from given states varies the template instead (axis `template`, paper/growth/). Its key
is the hash `vdwgran info --json` prints for that resolved scene: the simulator owns the one
canonical form and hash, the pipeline never recomputes them.
"""
import itertools
import json
import re
import subprocess
import tomllib
from pathlib import Path

FIGURES = [f"fig{n}" for n in range(1, 8)]
# Sweeps drawn like a figure but not one of the paper's (issue 16): the crystallization search,
# the time step's effect on it from the gas, and on the growth of a crystal from shared states;
# the box width and the run length against it.
SEARCHES = ["search", "timestep", "growth", "width", "duration"]
TARGETS = FIGURES + SEARCHES
SCALES = ["smoke", "quick", "long", "paper"]
# The paper's scene, relative to paper/: the template of every figure and of the search.
TEMPLATE = "scene.toml"
# The one axis that is not a scene key: a sweep that starts its runs from given states
# (paper/growth/) varies the template itself, each value a scene file relative to the sweep's
# folder (one resolved scene with init.mode = "explicit", positions and velocities included).
TEMPLATE_AXIS = "template"
# The H_shift readings of PHYSICS.md, for HSHIFT="..." (any number is accepted too).
HSHIFT_READINGS = ["energy", "3.125e5", "3.125e6", "paper-printed"]


class SweepError(Exception):
    pass


def load_toml(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def load_scales(paper_dir):
    return load_toml(Path(paper_dir) / "scales.toml")


# What a sweep may say per scale: its subsets of the axes, its run length, its plot, its own points.
SCALE_KEYS = ("axes", "hshift_axes", "run", "plot", "points")


def load_figure(paper_dir, figure):
    path = Path(paper_dir) / figure / "sweep.toml"
    if not path.exists():
        raise SweepError(f"{path}: no sweep definition for {figure}")
    sweep = load_toml(path)
    sweep["dir"] = str(path.parent)
    for scale, table in sweep.get("scales", {}).items():
        if scale not in SCALES:
            raise SweepError(f"{path}: scales.{scale}: allowed scales {', '.join(SCALES)}")
        unknown = sorted(set(table) - set(SCALE_KEYS))
        if unknown:
            raise SweepError(f"{path}: scales.{scale}.{unknown[0]}: allowed "
                             f"{', '.join(SCALE_KEYS)}")
    return sweep


def set_text(value):
    """A scene value as `--set` text: ints stay ints, floats round-trip (repr), strings quoted."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ",".join(set_text(v) for v in value) + "]"
    raise SweepError(f"cannot pass {value!r} as a scene value")


def parse_hshift(text):
    """HSHIFT="energy 3.125e5 ..." -> [(label, scene value)]; empty: the scene default."""
    out = []
    for token in (text or "").split():
        if token in ("energy", "paper-printed"):
            out.append((token, token))
            continue
        try:
            out.append((token, float(token)))
        except ValueError:
            raise SweepError(f"HSHIFT: {token!r} is neither a number nor one of "
                             f"{', '.join(HSHIFT_READINGS)}") from None
    return out


def scale_axes(sweep, scale, table="axes"):
    """The sweep axes at this scale: a scale may pick a subset of each axis, never new values.

    table = "hshift_axes": the subset for the H_shift variants (HSHIFT=...), when the sweep
    gives one (a coarser grid: each reading is a whole sweep); else the scale's own subset.
    """
    full = sweep.get("axes", {})
    if not full:
        raise SweepError(f"{sweep['dir']}/sweep.toml: [axes] is empty")
    at_scale = sweep.get("scales", {}).get(scale, {})
    subset = at_scale.get(table, at_scale.get("axes", {}))
    axes = dict(full)
    for key, values in subset.items():
        if key not in full:
            raise SweepError(f"{sweep['dir']}/sweep.toml: scales.{scale}.{table}.{key} "
                             f"is not a sweep axis")
        extra = [v for v in values if v not in full[key]]
        if extra:
            raise SweepError(f"{sweep['dir']}/sweep.toml: scales.{scale}.{table}.{key} has "
                             f"{extra}, not in axes.{key}: a scale never changes the physics")
        axes[key] = values
    return axes


def run_length(sweep, scale, sc):
    """Steps and output intervals at this scale: the scale's, or the sweep's own where it
    needs other lengths than the figures ([scales.<s>.run]); never the physics."""
    own = sweep.get("scales", {}).get(scale, {}).get("run", {})
    allowed = ("steps", "snapshot_every", "thermo_every", "checkpoint_every")
    unknown = sorted(set(own) - set(allowed))
    if unknown:
        raise SweepError(f"{sweep['dir']}/sweep.toml: scales.{scale}.run.{unknown[0]}: allowed "
                         f"{', '.join(allowed)}")
    return {k: own.get(k, sc.get(k)) for k in allowed if k in own or k in sc}


def length_at(length, scale_dt, dt, sweep):
    """The scale's steps and intervals for a point whose time step is `dt`: the same physical
    durations, so that a sweep over run.dt compares runs of equal length (each a whole number
    of steps; anything else is refused)."""
    out = {}
    for key, steps in length.items():
        scaled = steps * scale_dt / dt
        if abs(scaled - round(scaled)) > 1e-9 * scaled or round(scaled) < 1:
            raise SweepError(f"{sweep['dir']}/sweep.toml: run.dt = {dt!r} makes run.{key} "
                             f"{steps} x {scale_dt!r} / {dt!r} = {scaled:g} steps, not a whole "
                             f"number: allowed time steps divide every interval of the scale")
        out[key] = int(round(scaled))
    return out


def listed_points(sweep, where, listed):
    """A list of chosen points (`where` names it in messages), each a table giving every axis
    one of its values: checked, in the axes' order."""
    out = []
    for i, point in enumerate(listed):
        if not isinstance(point, dict) or set(point) != set(sweep["axes"]):
            raise SweepError(f"{sweep['dir']}/sweep.toml: {where}[{i}] sets "
                             f"{sorted(point) if isinstance(point, dict) else point!r}; each "
                             f"point gives exactly the axes {sorted(sweep['axes'])}")
        for key, value in point.items():
            if value not in sweep["axes"][key]:
                raise SweepError(f"{sweep['dir']}/sweep.toml: {where}[{i}].{key} = {value!r} "
                                 f"is not in axes.{key}")
        out.append({k: point[k] for k in sweep["axes"]})
    return out


def states(sweep, scale, table):
    """The swept values of each state point: the product of the axes at this scale, or, where
    the sweep lists its points ([[points]], each a table of the axes' values: a search that
    tries chosen combinations, not a grid), those of the points whose values the scale's axes
    keep. Then the points a scale adds beside its grid ([[scales.<scale>.points]], e.g. one
    more restitution at the few amplitudes around its threshold), each once; the H_shift
    variants (table = "hshift_axes") keep to their grid."""
    axes = scale_axes(sweep, scale, table)
    listed = sweep.get("points")
    if listed is None:
        out = [dict(zip(axes.keys(), combo)) for combo in itertools.product(*axes.values())]
    else:
        out = [p for p in listed_points(sweep, "points", listed)
               if all(p[k] in axes[k] for k in axes)]
    where = f"scales.{scale}.points"
    added = sweep.get("scales", {}).get(scale, {}).get("points", [])
    for i, point in enumerate(listed_points(sweep, where, added) if table == "axes" else []):
        if point in out:
            raise SweepError(f"{sweep['dir']}/sweep.toml: {where}[{i}] = {point} is already a "
                             f"point of the scale's sweep; allowed: points beside it")
        out.append(point)
    return out


def analyze_args(scales, scale, sweep):
    """The analysis options of a point: those of every scale, then the scale's, then the
    sweep's, a later value of an option replacing an earlier one in its place, so that two
    figures asking for the same options share one analysis of a shared run."""
    merged = {}
    for source, args in (("scales.toml", scales.get("analyze_args", [])),
                         ("scales.toml", scale.get("analyze_args", [])),
                         (f"{sweep['dir']}/sweep.toml", sweep.get("analyze_args", []))):
        if len(args) % 2 or not all(str(a).startswith("--") for a in args[::2]):
            raise SweepError(f"{source}: analyze_args = {args!r}: allowed pairs of an option "
                             f"and its value, [\"--option\", \"value\", ...]")
        merged.update(zip(args[::2], args[1::2]))
    return [str(x) for pair in merged.items() for x in pair]


def vdwgran_info(vdwgran, scene, sets):
    cmd = [vdwgran, "info", str(scene), "--json"]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SweepError(f"{' '.join(cmd)}: {proc.stderr.strip() or proc.stdout.strip()}")
    return json.loads(proc.stdout)


def point_template(sweep, state, template):
    """The scene a point starts from: the paper's template, or the file its `template` axis
    names (relative to the sweep's folder)."""
    if TEMPLATE_AXIS not in state:
        return template
    scene = Path(sweep["dir"]) / str(state[TEMPLATE_AXIS])
    if not scene.is_file():
        raise SweepError(f"{sweep['dir']}/sweep.toml: {TEMPLATE_AXIS} = {state[TEMPLATE_AXIS]!r}: "
                         f"no file {scene}; allowed: scene files relative to {sweep['dir']}")
    return scene


def variant_name(figure, hshift_label, scale):
    """The figure's file name: smoke and quick are the CI and default builds of the same figure
    (figN); a longer scale's figure is kept beside it (figN-long, figN-paper), as is each
    H_shift reading's (figN-hshift-LABEL)."""
    name = figure if scale in ("smoke", "quick") else f"{figure}-{scale}"
    if hshift_label is None:
        return name
    return f"{name}-hshift-{re.sub(r'[^A-Za-z0-9.+-]', '_', hshift_label)}"


def expand(paper_dir, figure, scale, vdwgran, hshift=""):
    """All state points of one figure at one scale, in sweep order, grouped by H_shift variant.

    Returns {variant: [point]}; a point is a dict with the hash, the swept values ("state"),
    the template and the overrides that make it, and what the simulation will cost (N, steps).
    """
    if scale not in SCALES:
        raise SweepError(f"SCALE={scale!r}: allowed {', '.join(SCALES)}")
    scales = load_scales(paper_dir)
    sc = scales[scale]
    sweep = load_figure(paper_dir, figure)
    template = Path(paper_dir) / TEMPLATE
    resolved = vdwgran_info(vdwgran, template, [])["scene"]
    lz = resolved["box"]["size_d"][2]
    length = run_length(sweep, scale, sc)
    scale_dt = sc.get("dt", resolved["run"]["dt"])
    box = f"box.size_d={set_text([*sc['box_xy_d'], lz])}"
    base = []
    if "dt" in sc:  # the time step is numerics, not physics: chosen per scale (issue 5)
        base.append(f"run.dt={set_text(sc['dt'])}")
    fixed = sweep.get("fixed", {})
    swept = [k for k in fixed if k in sweep.get("axes", {})]
    if swept:
        raise SweepError(f"{sweep['dir']}/sweep.toml: {swept[0]} is both fixed and an axis")
    base += [f"{k}={set_text(v)}" for k, v in fixed.items()]
    variants = parse_hshift(hshift) or [(None, None)]
    out = {}
    for label, shift in variants:
        points = []
        for state in states(sweep, scale, "axes" if shift is None else "hshift_axes"):
            dt = state.get("run.dt", fixed.get("run.dt", scale_dt))
            steps = length_at(length, scale_dt, dt, sweep)
            # A given starting state has its own box (its positions are in it).
            sets = ([] if TEMPLATE_AXIS in state else [box]) + base
            sets += [f"run.{k}={set_text(v)}" for k, v in steps.items()]
            sets += [f"{k}={set_text(v)}" for k, v in state.items() if k != TEMPLATE_AXIS]
            if shift is not None:
                state["vdw.shift_scale"] = shift
                sets.append(f"vdw.shift_scale={set_text(shift)}")
            scene = point_template(sweep, state, template)
            info = vdwgran_info(vdwgran, scene, sets)
            points.append({"hash": info["scene_hash"], "figure": figure, "scale": scale,
                           "variant": variant_name(figure, label, scale), "state": state,
                           "template": str(scene), "sets": sets,
                           "analyze_args": analyze_args(scales, sc, sweep),
                           "particles": bool(sweep.get("particles", False)),
                           "N": int(info["derived"]["N"]), "steps": steps["steps"]})
        out[variant_name(figure, label, scale)] = points
    return out

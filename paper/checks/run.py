#!/usr/bin/env python3
"""`make reproduction-checks`: the paper's side claims (checks.toml), each one run at quick scale.

    run.py --paper paper --data data --vdwgran build/vdwgran [--jobs 2] [--rerun] [NAME ...]

Every check is a state point like a figure's (simulated into DATA/runs/HASH, analysed, its
result committed as DATA/results/checks/HASH.json with the check's name and claim), through
the same steps as the figure pipeline, so it resumes nothing twice: a check whose result
exists is skipped. Then paper/figures/checks.{png,pdf} is drawn from the results.
"""
import argparse
import json
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "pipeline"))

import steps  # noqa: E402
import sweep  # noqa: E402
from common import read_json, write_atomic, write_if_changed  # noqa: E402

FIGURE = "checks"


def crystal_scene(template_info, box_d, solid, out):
    """An explicit-init scene: an FCC plug at rest spanning y and z with `solid` of N, the rest
    a gas on a coarse lattice at 0.01 m/s in golden-angle directions; N and everything else as
    the seeded gas of the template would have.

    Nearest neighbours at exactly d (y stretched by the box to at most 1%: gaps of up to
    0.005 d, inside the vdW range), which is the plug's force balance to 3e-5 d (contact k
    delta = vdW pull H_shift d / (24 (d/c)^2) = 9.5e-10 N at delta = 1.9e-9 m). A lattice
    compressed to 0.999 d would store 1.2e-15 J per contact, several times the well depth
    per particle, and burst. The plug keeps 1.25 d from the walls' rest positions, out of
    their reach up to A = 0.75 d."""
    import math
    n = int(template_info["derived"]["N"])
    lx, ly, lz = box_d
    a = math.sqrt(2.0)
    cy, cz = int(ly / a), int((lz - 2.5) / a)
    basis = [(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)]
    pos, n_solid = [], round(solid * n)
    cx = 0
    while len(pos) < n_solid:
        for iz in range(cz):
            for iy in range(cy):
                for b in basis:
                    if len(pos) < n_solid:
                        pos.append((1.0 + (cx + b[0]) * a, (iy + b[1]) * ly / cy, 1.25 + (iz + b[2]) * a))
        cx += 1
    x_end = max(p[0] for p in pos)
    vel = [(0.0, 0.0, 0.0)] * len(pos)
    g = 1.6
    x = x_end + 2.0
    while x < lx - 1.0 and len(pos) < n:
        y = 0.5
        while y < ly - 0.5 and len(pos) < n:
            z = 1.0
            while z < lz - 1.0 and len(pos) < n:
                k = len(pos)
                phase, u = 2.399963 * k, (0.618034 * k) % 1.0 * 2 - 1
                r = math.sqrt(1 - u * u)
                pos.append((x, y, z))
                vel.append((0.01 * r * math.cos(phase), 0.01 * r * math.sin(phase), 0.01 * u))
                z += g
            y += g
        x += g
    if len(pos) < n:
        sys.exit(f"checks: the gas lattice holds only {len(pos)} of {n} particles")
    rows = lambda v: "[" + ",\n".join(f"[{p[0]!r}, {p[1]!r}, {p[2]!r}]" for p in v) + "]"
    text = (f"# Written by paper/checks/run.py: an FCC plug of {n_solid} particles plus {n - n_solid} gas.\n"
            f"[init]\nmode = \"explicit\"\npositions_d = {rows(pos)}\nvelocities = {rows(vel)}\n")
    write_if_changed(out, text)
    return out


def points(args, names):
    checks = sweep.load_toml(Path(args.paper) / "checks" / "checks.toml")
    unknown = [n for n in names if n not in checks]
    if unknown:
        sys.exit(f"checks: no check named {', '.join(unknown)} in checks.toml "
                 f"(have: {', '.join(checks)})")
    sc = sweep.load_scales(args.paper)[args.scale]
    analyze_args = list(sweep.load_scales(args.paper).get("analyze_args", []))
    out = []
    for name, c in checks.items():
        if names and name not in names:
            continue
        template = Path(args.paper) / c["template"]
        lz = sweep.vdwgran_info(args.vdwgran, template, [])["scene"]["box"]["size_d"][2]
        lx, ly = sc["box_xy_d"]
        base = {"box.size_d": sweep.set_text([lx * float(c.get("box_x_factor", 1.0)), ly, lz]),
                "run.steps": sweep.set_text(sc["steps"]),
                "run.snapshot_every": sweep.set_text(sc["snapshot_every"]),
                "run.thermo_every": sweep.set_text(sc["thermo_every"])}
        if "dt" in sc:
            base["run.dt"] = sweep.set_text(sc["dt"])
        sets = [f"{k}={v}" for k, v in base.items()] + list(c.get("sets", []))
        if "crystal_seed" in c:
            info = sweep.vdwgran_info(args.vdwgran, template, sets)
            box_d = json.loads(base["box.size_d"])
            seeded = crystal_scene(info, box_d, float(c["crystal_seed"]),
                                   Path(args.pipe) / "checks" / f"{name}.init.toml")
            # The explicit positions come from a second scene file layered on the template.
            template = merged_template(template, seeded, Path(args.pipe) / "checks" / f"{name}.toml")
        info = sweep.vdwgran_info(args.vdwgran, template, sets)
        out.append({"hash": info["scene_hash"], "figure": FIGURE, "scale": args.scale,
                    "variant": FIGURE, "state": {"check": name}, "check": name,
                    "claim": c["claim"], "template": str(template), "sets": sets,
                    "analyze_args": analyze_args, "particles": True,
                    "N": int(info["derived"]["N"]), "steps": int(info["scene"]["run"]["steps"])})
    return out


def merged_template(template, init_file, out):
    """The template with its [init] table replaced by the explicit one (and without
    particles.filling_fraction: N comes from the positions)."""
    lines, skip = [], False
    for line in Path(template).read_text().splitlines():
        if line.strip().startswith("["):
            skip = line.strip() == "[init]"
        if not skip and not line.strip().startswith("filling_fraction"):
            lines.append(line)
    write_if_changed(out, "\n".join(lines) + "\n" + Path(init_file).read_text())
    return out


def run_point(p, args):
    result = Path(args.data) / "results" / FIGURE / f"{p['hash']}.json"
    if result.exists() and not args.rerun:
        print(f"check    {p['check']}: result {result.name} exists", flush=True)
        return
    steps.simulate(p, args.data, args.vdwgran, args.launch, threads=1)
    steps.analyze(p, args.data, args.vdwgran)
    steps.collect(p, args.data)
    r = read_json(result)
    r["check"], r["claim"] = p["check"], p["claim"]
    write_atomic(result, json.dumps(r, sort_keys=True, separators=(",", ":")) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--paper", default="paper")
    ap.add_argument("--data", default="data")
    ap.add_argument("--pipe", default="build/pipeline")
    ap.add_argument("--figures", default="paper/figures")
    ap.add_argument("--vdwgran", default="build/vdwgran")
    ap.add_argument("--launch", default="")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--scale", default="quick", choices=sweep.SCALES,
                    help="box, length and dt of paper/scales.toml (default quick)")
    ap.add_argument("--rerun", action="store_true")
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("names", nargs="*", help="checks to run (default: all)")
    args = ap.parse_args()
    try:
        pts = points(args, args.names)
    except sweep.SweepError as e:
        sys.exit(f"checks: {e}")
    if not args.plot_only:
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            for f in [pool.submit(run_point, p, args) for p in pts]:
                f.result()
    import plot_checks
    plot_checks.plot(pts, args.data, args.figures, args.scale)


if __name__ == "__main__":
    main()

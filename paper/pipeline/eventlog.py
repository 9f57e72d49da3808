"""`make log`: DATA/events.jsonl, one readable line per event; `make progress`: the runs under
way or cut off, with their pace and ETA."""
import json
import time
from pathlib import Path


def describe_outputs(e):
    out = e.get("outputs", {})
    if e["kind"] == "run":
        return (f"state {out.get('state_hash')}  sim {str(e.get('simulator_commit'))[:10]}"
                f"{'+dirty' if e.get('simulator_dirty') else ''}  "
                f"{e.get('ns_per_particle_step', 0):.1f} ns/particle-step")
    if e["kind"] == "analyze":
        return f"summary {out.get('summary_sha256', '')[:12]}"
    if e["kind"] == "plot":
        return "  ".join(f"{k} {v[:12]}" for k, v in sorted(out.items()))
    return json.dumps(out)


def show(path, last=0):
    path = Path(path)
    if not path.exists():
        print(f"{path}: no events yet")
        return
    events = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    if last:
        events = events[-last:]
    print(f"{'time (UTC)':20} {'kind':8} {'seconds':>8}  {'commit':13} {'host':10} what / outputs")
    for e in events:
        commit = f"{str(e.get('git_commit'))[:10]}{'+' if e.get('dirty') else ' '}"
        print(f"{e['time']:20} {e['kind']:8} {e['seconds']:8.2f}  {commit:13} "
              f"{str(e.get('host'))[:10]:10} {e['what']}")
        print(f"{'':62}-> {describe_outputs(e)}")
    print(f"{len(events)} events in {path} (commit + = dirty tree)")


def run_paces(data_dir):
    """The ns per particle-step of every run in DATA/events.jsonl, by scale, in log order."""
    path = Path(data_dir) / "events.jsonl"
    paces = {}
    for line in (path.read_text().splitlines() if path.exists() else []):
        try:
            e = json.loads(line)
        except ValueError:  # a line being written
            continue
        if e.get("kind") == "run" and e.get("ns_per_particle_step"):
            paces.setdefault(e.get("scale"), []).append(e["ns_per_particle_step"])
    return paces


def estimate(a):
    """Core-hours per figure at a scale: N x steps x (ns per particle-step), shared runs once;
    and what is left to run: the points without a fresh committed result in any figure."""
    import statistics
    import generate
    import sweep
    ns = a.ns
    if not ns:
        paces = run_paces(a.data)
        rates = paces.get(a.scale) or paces.get("quick")  # this scale's runs, else the quick ones
        ns = statistics.median(rates) if rates else 60.0
    unknown = [f for f in a.figures if f not in sweep.TARGETS]
    if unknown:
        raise SystemExit(f"estimate: unknown figure {', '.join(unknown)}; one of {', '.join(sweep.TARGETS)}")

    def hours(points):
        return sum(p["N"] * p["steps"] * ns * 1e-9 for p in points) / 3600

    def done(p):
        return any(generate.result_is_fresh(path, p)
                   for path in (Path(a.data) / "results").glob(f"*/{p['hash']}.json"))

    seen, total, left = set(), [], []
    print(f"SCALE={a.scale}, {ns:.1f} ns per particle-step on one core")
    for figure in a.figures or sweep.FIGURES:
        points = [p for pts in sweep.expand(a.paper, figure, a.scale, a.vdwgran).values()
                  for p in pts]
        new = [p for p in points if p["hash"] not in seen]
        seen.update(p["hash"] for p in points)
        to_run = [p for p in new if not done(p)]
        total += new
        left += to_run
        print(f"  {figure}: {len(points):3d} state points, {hours(points):10.2f} core-hours "
              f"({len(new)} not shared with an earlier figure); to run {len(to_run)}, "
              f"{hours(to_run):.2f} core-hours")
    print(f"  {' + '.join(a.figures) if a.figures else 'all figures'}: {len(seen)} state points, "
          f"{hours(total):.2f} core-hours; to run {len(left)}, {hours(left):.2f} core-hours")


def scene_line(rd):
    """N-independent keys that tell runs apart: phi, A, H_shift/H, seed, box."""
    import tomllib
    try:
        with open(rd / "scene.toml", "rb") as f:
            sc = tomllib.load(f)
    except (OSError, ValueError):
        return "(no scene.toml)"
    phi = sc["particles"].get("filling_fraction")
    start = (f"phi {phi:g}" if phi is not None
             else f"given state of {len(sc.get('init', {}).get('positions_d', []))} particles")
    return (f"{start}, A {sc['drive']['amplitude_d']:g} d, "
            f"H_shift/H {sc['vdw'].get('shift_scale', '-')}, seed {sc['run']['seed']}, "
            f"box {' x '.join(f'{v:g}' for v in sc['box']['size_d'])} d, "
            f"{sc['run']['steps'] * sc['run']['dt']:g} s")


def progress(runs_dir, pipe_dir=None):
    """Every run in DATA/runs without done.json: its last checkpoint, the pace since the run
    (or its last resume) started, the ETA at that pace, and whether a make is running it (it
    holds DATA/runs/H.lock while it does); then each figure planned in PIPE (its plot stamp)
    that one of them belongs to: its results made, runs under way or cut off, runs waiting, and
    the time left at the pace of the runs under way (figure_progress)."""
    import fcntl
    runs_dir = Path(runs_dir)
    rows = []
    for events_path in sorted(runs_dir.glob("*/events.jsonl")):
        rd = events_path.parent
        if (rd / "done.json").exists():
            continue
        lines = []
        for line in events_path.read_text().splitlines():
            try:
                lines.append(json.loads(line))
            except ValueError:  # a line being written
                pass
        starts = [e for e in lines if e.get("event") in ("start", "resume")]
        checkpoints = [e for e in lines if e.get("event") == "checkpoint"]
        if not starts or not checkpoints:
            continue
        steps = next(e for e in lines if e.get("event") == "start")["steps"]
        since = [c for c in checkpoints if c["time"] >= starts[-1]["time"]]
        pace = None
        if len(since) > 1 and since[-1]["step"] > since[0]["step"]:
            t0, t1 = (time.mktime(time.strptime(c["time"], "%Y-%m-%dT%H:%M:%SZ"))
                      for c in (since[0], since[-1]))
            pace = (t1 - t0) / (since[-1]["step"] - since[0]["step"])
        running = False
        lock = runs_dir / f"{rd.name}.lock"
        if lock.exists():
            with open(lock) as f:
                try:
                    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    running = True
        rows.append((rd.name, checkpoints[-1]["step"], steps, pace, running, scene_line(rd)))
    if not rows:
        print(f"{runs_dir}: no run under way or cut off")
        return
    print(f"{'run':18} {'last checkpoint':>23} {'%':>6} {'us/step':>8} {'ETA':>9}  state")
    for name, step, steps, pace, running, scene in rows:
        eta = f"{(steps - step) * pace / 60:7.1f} m" if pace else "      ?"
        print(f"{name:18} {step:>10} / {steps:<10} {100 * step / steps:6.1f} "
              f"{pace * 1e6 if pace else float('nan'):8.1f} {eta:>9}  "
              f"{'running' if running else 'cut off: the next make of its figure continues it'}")
        print(f"{'':18} {scene}")
    if pipe_dir is not None:
        figure_progress(runs_dir, Path(pipe_dir), rows)


def figure_progress(runs_dir, pipe_dir, rows):
    """Per figure variant planned in PIPE (PIPE/VARIANT.plot.json, the last `make` of it) with a
    run among `rows`: results made (fresh in any figure), runs under way, cut off and waiting,
    and the time left: each run under way at its own pace (the median pace of those listed for
    one without), each waiting run at the median ns per particle-step of the last 8 finished runs
    of its scale in the event log (the median pace listed if there are none),
    in core-hours and in hours with as many runs at a time as are under way in it (at least
    one)."""
    import statistics
    import generate
    data_dir = runs_dir.parent
    under_way = {name: (step, steps, pace, running) for name, step, steps, pace, running, _ in rows}
    finished = run_paces(data_dir)
    for stamp in sorted(pipe_dir.glob("*.plot.json")):
        try:
            spec = json.loads(stamp.read_text())
            points = [json.loads((pipe_dir / "points" / spec["figure"] / f"{q['hash']}.json")
                                 .read_text()) for q in spec["points"]]
        except (OSError, ValueError, KeyError):
            continue  # a stamp of another layout, or points removed: nothing to say
        if not any(p["hash"] in under_way for p in points):
            continue
        made = running = cut = 0
        own, untimed, waiting = 0.0, [], []  # seconds at own pace; particle-steps without one
        paces = [under_way[q["hash"]][2] / q["N"] for q in points
                 if q["hash"] in under_way and under_way[q["hash"]][2]]
        for p in points:
            if p["hash"] in under_way:
                step, steps, pace, is_running = under_way[p["hash"]]
                running += is_running
                cut += not is_running
                if pace:
                    own += (steps - step) * pace
                else:
                    untimed.append(p["N"] * (steps - step))
            elif any(generate.result_is_fresh(path, p)
                     for path in (data_dir / "results").glob(f"*/{p['hash']}.json")):
                made += 1
            else:
                waiting.append(p["N"] * p["steps"])
        line = (f"{stamp.name[:-len('.plot.json')]} ({spec['scale']}): {made} of {len(points)} "
                f"results made, {running} running, {cut} cut off, {len(waiting)} waiting")
        listed = statistics.median(paces) if paces else None
        recent = finished.get(spec["scale"], [])[-8:]  # the machine as it is now
        done_pace = statistics.median(recent) * 1e-9 if recent else listed
        if (not untimed or listed) and (not waiting or done_pace):
            seconds = own + sum(untimed) * (listed or 0) + sum(waiting) * (done_pace or 0)
            at_once = max(running, 1)
            wall = seconds / at_once
            line += (f"; {seconds / 3600:.2f} core-hours left"
                     f"{f' (waiting runs at {done_pace * 1e9:.0f} ns per particle-step)' if waiting else ''}"
                     f", about {f'{wall / 3600:.1f} h' if wall >= 3600 else f'{wall / 60:.0f} min'} "
                     f"with {at_once} at a time")
        print(line)

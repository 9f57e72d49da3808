"""`make log`: DATA/events.jsonl, one readable line per event."""
import json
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


def estimate(a):
    """Core-hours per figure at a scale: N x steps x (ns per particle-step), shared runs once."""
    import statistics
    import sweep
    ns = a.ns
    if not ns:
        path = Path(a.data) / "events.jsonl"
        lines = path.read_text().splitlines() if path.exists() else []
        rates = [e["ns_per_particle_step"] for e in map(json.loads, filter(str.strip, lines))
                 if e.get("kind") == "run" and e.get("scale") == "quick"]
        ns = statistics.median(rates) if rates else 60.0
    unknown = [f for f in a.figures if f not in sweep.FIGURES]
    if unknown:
        raise SystemExit(f"estimate: unknown figure {', '.join(unknown)}; one of {', '.join(sweep.FIGURES)}")
    seen, total = set(), 0.0
    print(f"SCALE={a.scale}, {ns:.1f} ns per particle-step on one core")
    for figure in a.figures or sweep.FIGURES:
        points = [p for pts in sweep.expand(a.paper, figure, a.scale, a.vdwgran).values()
                  for p in pts]
        cost = sum(p["N"] * p["steps"] * ns * 1e-9 for p in points)
        new = [p for p in points if p["hash"] not in seen]
        seen.update(p["hash"] for p in points)
        total += sum(p["N"] * p["steps"] * ns * 1e-9 for p in new)
        print(f"  {figure}: {len(points):3d} state points, {cost / 3600:10.2f} core-hours "
              f"({len(new)} not shared with an earlier figure)")
    print(f"  {' + '.join(a.figures) if a.figures else 'all figures'}: {len(seen)} state points, "
          f"{total / 3600:.2f} core-hours")

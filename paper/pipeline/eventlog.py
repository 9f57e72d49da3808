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

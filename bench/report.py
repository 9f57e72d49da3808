#!/usr/bin/env python3
"""`make bench`: runs bench_step (Google Benchmark, repetitions) and prints the issue-5 table.

Medians over the repetitions, which run in random order (a slow stretch of this shared machine
then slows every column alike). "2t x" is the 2-thread speed-up within one run whose thread
count alternates every 100 steps (BM_Alternating*: the same state at the same minute, which the
machine's drifts of up to 1.5x between minutes leave alone); "(medians)" the ratio of the 1- and
2-thread medians, whose repetitions fall in different minutes. Targets: <= 11 ns (phi = 0.10)
and <= 18 ns (phi = 0.20) per particle-step on one core, <= 17 ns in the coexistence state,
>= 1.8x on two threads. The peer column is LAMMPS on the same scene as `make bench-peer` last
measured it on this machine (BUILD/bench/peer.json), with the date; "-" where it has not run.

"2 runs x" is what the machine allows two threads: two 1-thread runs of the scene at once
(BM_TwoRuns*, each on a thread of its own, nothing shared but the hardware) do
2 x (1-thread ns) / (ns of each) times the work of one run alone. When one of those two runs
took more than 10% longer than the other, one core was slower than the other (on a shared
machine that lasts minutes), and the table says so: its 2-thread numbers are then below what a
quiet machine gives.
"""
import json
import os
import subprocess
import sys

TARGET = {"DiluteGas010": 11.0, "DiluteGas020": 18.0, "Coexistence020": 17.0}
LABEL = {"DiluteGas010": "dilute gas phi=0.10", "DiluteGas020": "dilute gas phi=0.20",
         "DensePlug020": "dense FCC plug phi=0.20", "AmorphousPlug020": "amorphous plug phi=0.20",
         "Coexistence020": "coexistence phi=0.20"}


def peer_record(exe):
    """make bench-peer's last medians, next to bench_step (BUILD/bench/peer.json), or {}."""
    try:
        with open(os.path.join(os.path.dirname(exe), "peer.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def main():
    exe, reps = sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else "5"
    peer = peer_record(exe)
    only = sys.argv[3] if len(sys.argv) > 3 else ""  # a regular expression of scene names
    out = subprocess.run([exe, f"--benchmark_repetitions={reps}", "--benchmark_format=json",
                          f"--benchmark_filter={only or '.'}",
                          "--benchmark_report_aggregates_only=false", "--benchmark_enable_random_interleaving=true"],
                         check=True, capture_output=True, text=True).stdout
    runs = json.loads(out)["benchmarks"]
    table = {}
    for r in runs:
        if r.get("run_type") != "iteration":
            continue
        name, threads = r["run_name"].split("/")[0].removeprefix("BM_"), int(r["run_name"].split("/")[1])
        table.setdefault((name, threads), []).append(r)

    def median(xs):
        xs = sorted(xs)
        return xs[len(xs) // 2] if len(xs) % 2 else 0.5 * (xs[len(xs) // 2 - 1] + xs[len(xs) // 2])

    print(f"{'scene':26s} {'N':>6s} {'ns/ps 1t':>9s} {'ns/ps 2t':>9s} {'2t x':>5s} {'target':>7s} {'peer':>5s}"
          f" {'(medians)':>9s} {'2 runs x':>8s} {'rebuild/1k':>10s} {'pairs':>6s} {'particles':>9s} {'nbr':>5s} {'other':>5s}"
          f" {'2t balance':>10s}")
    uneven = []
    for name in LABEL:
        one, two = table.get((name, 1), []), table.get((name, 2), [])
        if not one:
            continue
        ns1 = median([r["ns_per_particle_step"] for r in one])
        ns2 = median([r["ns_per_particle_step"] for r in two]) if two else float("nan")
        pick = lambda key: median([r[key] for r in one])
        balance = median([r["thread_balance"] for r in two]) if two else float("nan")
        alternating = table.get(("Alternating" + name, 1), [])
        speedup = median([r["speedup"] for r in alternating]) if alternating else float("nan")
        at_once = table.get(("TwoRuns" + name, 1), [])
        ceiling = 2 * ns1 / median([r["ns_per_particle_step"] for r in at_once]) if at_once else float("nan")
        if at_once and median([r["core_ratio"] for r in at_once]) > 1.1:
            uneven.append(f"{LABEL[name]} ({median([r['core_ratio'] for r in at_once]):.2f}x)")
        print(f"{LABEL[name]:26s} {pick('N'):6.0f} {ns1:9.1f} {ns2:9.1f} {speedup:5.2f} "
              f"{TARGET.get(name, float('nan')):7.1f} {format(peer[name]['lammps_ns'], '5.1f') if name in peer else '    -'} {ns1 / ns2:9.2f} {ceiling:8.2f} "
              f"{pick('rebuilds_per_1000_steps'):10.2f} {100 * pick('share_pairs'):5.0f}% "
              f"{100 * pick('share_particles'):8.0f}% {100 * pick('share_neighbours'):4.0f}% "
              f"{100 * pick('share_other'):4.0f}% {balance:10.2f}")
    print(f"(medians of {reps} repetitions in random order; output: none on steps that write nothing;"
          f" 2t x: 1 and 2 threads alternated every 100 steps in one run; (medians): ns/ps 1t over 2t;"
          f" 2 runs x: two 1-thread runs at once, the machine's limit for 2t x; shares of one thread's time:"
          f" pairs = the pair loop, particles = the force sums per particle, wall forces, kicks and drift,"
          f" nbr = neighbour rebuilds, other = wall positions and books)")
    print("peer: " + ("; ".join(f"{LABEL.get(n, n)} {r['lammps_ns']:.1f} ns (vdwgran {r['vdwgran_ns']:.1f},"
                                   f" {r['ratio']:.2f}x, make bench-peer {r['measured'][:10]})"
                                   for n, r in peer.items()) if peer else "not measured here (make bench-peer)"))
    if uneven:
        print("uneven cores: of two 1-thread runs at once, one took longer than the other by (median) "
              + ", ".join(uneven) + "; the 2-thread numbers of those scenes are below a quiet machine's")


if __name__ == "__main__":
    main()

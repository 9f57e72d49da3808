#!/usr/bin/env python3
"""bench/speed_vs_error.py: its statistics against hand-computed answers, and its --smoke path
end to end (two time steps, a few phases and seeds: seconds).

    test_speed_vs_error.py --repo REPO --build BUILD
"""
import argparse
import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile


def load(repo):
    spec = importlib.util.spec_from_file_location("speed_vs_error", os.path.join(repo, "bench", "speed_vs_error.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def close(a, b):
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15)


def statistics(m):
    s = m.spread([1.0, 2.0, 3.0, None, float("nan")])  # missing samples are left out
    assert s["n"] == 3 and close(s["mean"], 2.0) and close(s["sd"], 1.0) and close(s["se"], 1 / math.sqrt(3)), s
    one = m.spread([5.0])
    assert one["n"] == 1 and one["sd"] is None and one["se"] is None, one
    assert m.spread([])["mean"] is None
    ref = {"mean": 2.0, "sd": 0.3, "se": 0.3, "n": 4}
    # difference 1.0 over the combined SE hypot(0.4, 0.3) = 0.5: 2 SE exactly is not beyond 2 SE
    d = m.difference({"mean": 3.0, "sd": 0.8, "se": 0.4, "n": 4}, ref)
    assert close(d["diff"], 1.0) and close(d["se"], 0.5) and close(d["relative"], 0.5) and not d["distinguishable"], d
    d = m.difference({"mean": 3.01, "sd": 0.8, "se": 0.4, "n": 4}, ref)
    assert d["distinguishable"], d
    assert m.difference(one, ref)["distinguishable"] is None  # no SE, no verdict


def leave_one_out(m):
    # Reference runs 1, 2, 3 with histograms (bin width 1) and a run of seed 1 at another dt:
    # each is compared with the mean of the reference runs of the other seeds.
    def run(seed, h):
        return {"seed": seed, "q6_hist": h, "z_hist": h, "mean_q6": sum(h), "mean_z": h[0]}
    ref = [run(1, [1.0, 0.0]), run(2, [0.0, 1.0]), run(3, [0.0, 1.0])]
    out = m.structure_samples(ref, ref)
    # seed 1 against mean(seeds 2, 3) = [0, 1]: L1 2; seed 2 against [0.5, 0.5]: 1; seed 3 the same
    assert [round(x / 0.01, 9) for x in out["q6_l1"]] == [2.0, 1.0, 1.0], out  # q6 bins are 0.01 wide
    assert out["z_l1"] == [2.0, 1.0, 1.0], out
    other = m.structure_samples([run(1, [0.0, 1.0])], ref)
    assert other["z_l1"] == [0.0] and other["mean_z"] == [0.0], other


def smoke(repo, build):
    with tempfile.TemporaryDirectory() as work:
        out = os.path.join(work, "speed_vs_error.json")
        subprocess.run([sys.executable, os.path.join(repo, "bench", "speed_vs_error.py"), "--smoke", "--build", build,
                        "--out", out, "--figure", os.path.join(work, "figure"), "--cache", os.path.join(work, "cache")],
                       check=True, cwd=repo,
                       capture_output=True, text=True)
        d = json.load(open(out))
        assert os.path.getsize(os.path.join(work, "figure.png")) > 0
    rows = {(r["law"], r["dt"]): r for r in d["rows"]}
    assert set(rows) == {(law, dt) for law in ("shifted", "hamaker") for dt in (1e-6, 2e-6, 5e-6)}, sorted(rows)
    for r in rows.values():
        assert len(r["pair_restitution"]) == d["phases"] and len(r["balance_error"]) == d["seeds"], r
        assert r["stats"]["pair_restitution"]["n"] == d["phases"]
        assert r["stats"]["mean_z"]["n"] == d["seeds"], r["stats"]["mean_z"]
        assert r["stats"]["wall_restitution"]["sd"] > 0  # the onset phase moves a coarse step's rebound
    ref = rows[("shifted", 1e-6)]["vs_reference"]["pair_restitution"]
    assert ref["diff"] == 0.0 and not ref["distinguishable"]
    assert rows[("shifted", 2e-6)]["vs_production"]["mean_z"]["diff"] == 0.0
    assert rows[("hamaker", 5e-6)]["vs_production"]["balance_error"]["se"] > 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repo", required=True)
    ap.add_argument("--build", required=True)
    a = ap.parse_args()
    m = load(a.repo)
    statistics(m)
    leave_one_out(m)
    smoke(a.repo, a.build)
    print("ok")


if __name__ == "__main__":
    main()

"""Checks a summary.json written by `vdwgran analyze`: the schema keys the figure scripts
read, and the expected phase label.

usage: /usr/bin/python3 check_summary.py SUMMARY.json EXPECTED_PHASE
"""
import json
import sys

REQUIRED = ["schema", "phase", "thresholds", "dense_fraction", "crystalline_fraction",
            "q6_peaks", "mean_Z_dense", "frames", "histograms", "rdf", "x_profile", "rc_d", "N",
            "input", "scene_hash", "time_series", "nucleation", "structure",
            "largest_solid_cluster_fraction"]


def main(path, expected):
    with open(path) as f:
        s = json.load(f)
    missing = [k for k in REQUIRED if k not in s]
    assert not missing, f"missing keys {missing}"
    assert s["schema"] == 1, s["schema"]
    assert s["phase"] == expected, f"phase {s['phase']}, expected {expected}"
    assert set(s["crystalline_fraction"]) == {"dense", "overall", "plug"}
    n_frames = s["frames"]["count"]
    for key in ["crystalline_fraction", "dense_crystalline_fraction",
                "largest_solid_cluster_fraction", "plug_crystalline_fraction", "fcc_fraction",
                "hcp_fraction", "bcc_fraction", "ico_fraction", "largest_solid_cluster"]:
        assert len(s["time_series"][key]) == n_frames, key
    assert set(s["nucleation"]) >= {"size", "time", "frame"}, s["nucleation"]
    assert set(s["structure"]) >= {"fcc", "hcp", "bcc", "ico", "other"}, s["structure"]
    h = s["histograms"]
    assert len(h["q_edges"]) == len(h["q6"]) + 1 == 101
    assert len(h["z"]) == len(h["z_values"]) == 17
    assert s["rdf"]["normalisation"] in ("slab", "slab-accessible", "none", "periodic")
    assert s["rdf"]["r_d"][-1] >= 4.0
    assert any(abs(q - 0.5745) < 0.01 for q in s["q6_peaks"]), s["q6_peaks"]
    print(f"ok: {path}: {s['phase']}, q6 peaks {s['q6_peaks']}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

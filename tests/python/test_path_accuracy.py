"""The accuracy-against-time tool: `lancer bench accuracy SCENE` and lancer.bench_accuracy.

A tiny sweep (16 x 16 pixels, a few settings) must write the CSV, the markdown table and
the PNG plot, mark a Pareto front that is exactly the set of non-dominated settings,
reuse its cached reference on a second run, and show what the sweep is for: more spp
lowers the path integrator's error, and whitted's bias (no indirect light) stays whatever
its spp.
"""
import csv
import json
import subprocess

import numpy as np

import lancer
from render_helpers import REPO


def small_cornell(tmp_path):
    scene = json.loads((REPO / "scenes" / "cornell.json").read_text())
    scene["film"].update({"width": 16, "height": 16})
    path = tmp_path / "cornell16.json"
    path.write_text(json.dumps(scene))
    return path


def test_bench_accuracy_python(tmp_path):
    scene = small_cornell(tmp_path)
    lines = []
    r = lancer.bench_accuracy(scene, out_dir=tmp_path / "acc", integrators=["whitted", "path"], spp=[2, 32],
                              max_depth=[2, 6], min_contribution=[0.0], reference_spp=512, log=lines.append)
    rows = r["rows"]
    assert len(rows) == 2 * 2 * 2
    for key in ("csv", "markdown", "plot", "reference"):
        assert pathlib_exists(r[key]), key
    assert lancer.read_image(r["plot"]).shape[:2] == (660, 960)
    assert any("reference" in line for line in lines) and not r["reference_cached"]
    # the Pareto front is exactly the non-dominated set (errors within 0.01% count as equal)
    for a in rows:
        dominated = any(b is not a and b["seconds"] <= a["seconds"] and
                        b["relative_rmse"] <= a["relative_rmse"] * (1 + 1e-4) and
                        (b["seconds"] < a["seconds"] or b["relative_rmse"] < a["relative_rmse"]) for b in rows)
        assert a["pareto"] == (not dominated)
    by = {(x["integrator"], x["spp"], x["max_depth"]): x for x in rows}
    assert by[("path", 32, 6)]["relative_rmse"] < 0.6 * by[("path", 2, 6)]["relative_rmse"]
    assert all(x["rmse_over_mean"] > 0 for x in rows)
    # whitted has no indirect light: a large negative bias that spp does not remove (the
    # tiny image's mean is dominated by the lamp's few pixels, so the bounds are loose)
    assert by[("whitted", 32, 6)]["mean_bias"] < by[("path", 32, 6)]["mean_bias"] - 0.1
    assert abs(by[("path", 32, 6)]["mean_bias"]) < 0.15
    with open(r["csv"]) as f:
        table = list(csv.DictReader(f))
    assert len(table) == len(rows) and set(table[0]) >= {"integrator", "spp", "seconds", "relative_rmse", "pareto"}
    md = open(r["markdown"]).read()
    assert md.count("\n| whitted") + md.count("\n| path") == len(rows) and "**P**" in md
    # a second run reuses the cached reference
    again = lancer.bench_accuracy(scene, out_dir=tmp_path / "acc", integrators=["path"], spp=[2], max_depth=[6],
                                  min_contribution=[0.0], reference_spp=512)
    assert again["reference_cached"] and again["reference"] == r["reference"]


def pathlib_exists(p):
    import os
    return os.path.isfile(p)


def test_bench_accuracy_cli(tmp_path, lancer_cli):
    scene = small_cornell(tmp_path)
    out = tmp_path / "cli"
    r = subprocess.run([str(lancer_cli), "bench", "accuracy", str(scene), "--out", str(out), "--spp", "1,4",
                        "--max-depth", "3", "--min-contribution", "0,0.5", "--integrators", "path",
                        "--reference-spp", "64"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == [str(out / "accuracy.csv"), str(out / "accuracy.md"), str(out / "accuracy.png")]
    with open(out / "accuracy.csv") as f:
        assert len(list(csv.DictReader(f))) == 4
    bad = subprocess.run([str(lancer_cli), "bench", "accuracy", str(scene), "--spp", "1,x"], capture_output=True, text=True)
    assert bad.returncode == 1 and "--spp: expected a comma-separated list of numbers" in bad.stderr

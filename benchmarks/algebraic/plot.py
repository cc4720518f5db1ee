"""Plots the torus_accuracy benchmark: geometric error against time per ray, log-log.

    python benchmarks/algebraic/plot.py [--build BUILD] [--json FILE] [--out PNG]

Runs BUILD/bin/lancer_bench_torus_accuracy (default build dir: $LANCER_BUILD_DIR or
build/) and reads its last line (the JSON object), or reads a saved output given by
--json (the program's whole output, or only its last line). Writes the PNG (default
benchmarks/algebraic/torus_error_vs_time.png) with two panels: the mean distance of the
hits from the true torus, and the mean normal error, each against ns per ray, for the
analytic torus (one point), the meshes (one point per resolution, labelled with the
triangle count) and the implicit torus (one point per tolerance). Needs matplotlib
(python/requirements-bench.txt).
"""
import argparse
import json
import os
import pathlib
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]


def load(args):
    if args.json:
        text = pathlib.Path(args.json).read_text()
    else:
        build = pathlib.Path(args.build or os.environ.get("LANCER_BUILD_DIR", REPO / "build"))
        text = subprocess.run([str(build / "bin" / "lancer_bench_torus_accuracy")], check=True,
                              capture_output=True, text=True).stdout
        print(text, end="")
    return json.loads(text.strip().splitlines()[-1])


def label(r):
    if r["kind"] == "mesh":
        n = int(r["param"])
        return f"{n // 1000}k" if n >= 10000 else str(n)
    if r["kind"] == "implicit":
        return f"{r['param']:g}"
    return "analytic"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build")
    p.add_argument("--json")
    p.add_argument("--out", default=str(HERE / "torus_error_vs_time.png"))
    args = p.parse_args()
    data = load(args)
    results = data["results"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    styles = {"analytic": ("*", "C3", "torus (quartic, double)"), "mesh": ("o-", "C0", "triangle mesh (triangles)"),
              "implicit": ("s-", "C2", "implicit SDF (tolerance)")}
    for ax, key, title in ((axes[0], "mean_distance", "mean distance from the true torus"),
                           (axes[1], "mean_normal_deg", "mean normal error (degrees)")):
        for kind, (marker, color, name) in styles.items():
            rs = [r for r in results if r["kind"] == kind]
            xs = [r["ns_per_ray"] for r in rs]
            ys = [max(r[key], 1e-12) for r in rs]
            ax.plot(xs, ys, marker, color=color, label=name, markersize=10 if kind == "analytic" else 5)
            if kind == "implicit" and key == "mean_normal_deg":
                continue  # all at ~3e-6 degrees (the SDF's gradient): labels would overlap
            for r, x, y in zip(rs, xs, ys):
                ax.annotate(label(r), (x, y), textcoords="offset points", xytext=(4, 3), fontsize=7, color=color)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("time per ray (ns, 1 thread, median of 5)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"torus R=1, r=0.25: {data['rays']} rays, intersect + surfaceHit", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

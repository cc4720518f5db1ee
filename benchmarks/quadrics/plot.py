"""Error against time for quadric_accuracy (log-log): reads the program's output (its last
line is the JSON object) and writes benchmarks/quadrics/quadric_error_vs_time.png.

    build/bin/lancer_bench_quadric_accuracy > quadrics.log
    .venv/bin/python benchmarks/quadrics/plot.py --json quadrics.log
    .venv/bin/python benchmarks/quadrics/plot.py --build build     # runs the program first

Left: mean distance of the hits from the true surface; right: mean angle of the geometric
normal (filled) and of the shading normal (hollow) from the true normal. Meshes are joined
by lines, labelled by their segment count; the analytic primitives are stars.
"""
import argparse
import json
import pathlib
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent


def load(args):
    if args.json:
        text = pathlib.Path(args.json).read_text()
    else:
        exe = pathlib.Path(args.build) / "bin" / "lancer_bench_quadric_accuracy"
        text = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
        print(text, end="")
    return json.loads(text.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", help="saved output of lancer_bench_quadric_accuracy")
    ap.add_argument("--build", default="build", help="build folder (used when --json is absent)")
    ap.add_argument("--out", default=str(HERE / "quadric_error_vs_time.png"))
    args = ap.parse_args()
    data = load(args)
    fig, (ax_d, ax_n) = plt.subplots(1, 2, figsize=(11, 4.6))
    colours = {"sphere": "tab:blue", "ellipsoid": "tab:red"}
    floor = 1e-9  # analytic normal errors are ~1e-15 deg: clamp them onto the log axis
    for surface, colour in colours.items():
        rows = [r for r in data["results"] if r["surface"] == surface]
        meshes = sorted((r for r in rows if r["segments"]), key=lambda r: r["segments"])
        t = [r["ns_per_ray"] for r in meshes]
        ax_d.plot(t, [r["mean_dist"] for r in meshes], "o-", color=colour, label=f"{surface}: mesh")
        ax_n.plot(t, [max(r["mean_ng_deg"], floor) for r in meshes], "o-", color=colour,
                  label=f"{surface}: mesh ng")
        ax_n.plot(t, [max(r["mean_normal_deg"], floor) for r in meshes], "o--", color=colour, mfc="none",
                  label=f"{surface}: mesh ns (Phong)")
        for r in meshes:
            ax_d.annotate(str(r["segments"]), (r["ns_per_ray"], r["mean_dist"]), textcoords="offset points",
                          xytext=(4, 4), fontsize=8, color=colour)
        for r in rows:
            if r["segments"]:
                continue
            marker = "*" if r["shape"].startswith("quadric") else "P"
            label = f"{surface}: {r['shape']}"
            ax_d.plot([r["ns_per_ray"]], [r["mean_dist"]], marker, ms=12, color=colour, label=label)
            ax_n.plot([r["ns_per_ray"]], [max(r["mean_ng_deg"], floor)], marker, ms=12, color=colour, label=label)
    for ax, title, ylabel in ((ax_d, "distance of hits from the surface", "mean distance (scene units)"),
                              (ax_n, "normal error", "mean angle (degrees)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("time per ray (ns, 1 thread, median of 5)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    ax_d.legend(fontsize=7)
    ax_n.legend(fontsize=7)
    fig.suptitle(f"quadric_accuracy: {data['rays']} rays per surface, analytic vs tessellated (8..512 segments)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

"""Error against time per ray, log-log, from the last (JSON) line of a benchmark log.

    lancer_bench_patches > teapot.log; python benchmarks/patches/plot.py teapot.log teapot.png
    lancer_bench_subdiv  > subdiv.log; python benchmarks/patches/plot.py subdiv.log subdiv.png

Needs matplotlib (python/requirements-bench.txt)."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"bezier_newton": "bezier_patch + Newton (max_sphere_radius)",
          "bezier_spheres": "bezier_patch, sphere estimate (max_sphere_radius)",
          "triangles": "Embree triangles (N x N per patch)",
          "embree_subdiv": "Embree subdivision (rate)",
          "subdiv_adaptive": "subdiv adaptive, Bfr (tessellation_rate)",
          "subdiv_uniform": "subdiv uniform, Far (level)"}


def main(log, png):
    data = json.loads(open(log).read().strip().splitlines()[-1])
    teapot = data["benchmark"] == "patches_teapot"
    panels = [("mean_dist", "mean distance to the true surface"), ("mean_normal_deg", "mean normal error (degrees)")] \
        if teapot else [("mean_dt", "mean |t - t_ref| (Embree subdivision at rate 64)")]
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.8), squeeze=False)
    for ax, (key, title) in zip(axes[0], panels):
        for method in dict.fromkeys(r["method"] for r in data["rows"]):
            rows = [r for r in data["rows"] if r["method"] == method and r[key] > 0]
            if not rows:
                continue
            x, y = [r["ns_per_ray"] for r in rows], [r[key] for r in rows]
            ax.loglog(x, y, "o-", label=LABELS.get(method, method))
            for r in rows:
                ax.annotate(f'{r["param"]:g}', (r["ns_per_ray"], r[key]), fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_xlabel(f'time per ray (ns, {data["threads"]} thread, median of {data["repeats"]})')
        ax.set_ylabel(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(("Newell teapot: " if teapot else "creased cage: ") + f'{data["rays"]} camera rays')
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(f"usage: {sys.argv[0]} LOG PNG")
    main(sys.argv[1], sys.argv[2])

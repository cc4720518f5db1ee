"""Chart of lancer_bench_accel's JSON: per scene, each structure's rays per second
(primary and incoherent, closest and any hit), build time and memory, as ratios to
Embree's (log scale; the line at 1 is Embree).

    python plot.py accel_benchmark.json accel_benchmark.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(source: str, target: str) -> None:
    with open(source) as f:
        data = json.load(f)
    scenes = data["scenes"]
    panels = [
        ("primary_closest", "primary rays, closest hit: rays/s vs Embree (higher is better)"),
        ("primary_any", "primary rays, any hit: rays/s vs Embree"),
        ("incoherent_closest", "incoherent rays, closest hit: rays/s vs Embree"),
        ("incoherent_any", "incoherent rays, any hit: rays/s vs Embree"),
        ("build_vs_embree", "build time vs Embree (lower is better)"),
        ("bytes_vs_embree", "memory vs Embree (lower is better)"),
    ]
    labels = [s["label"] for s in scenes[0]["structures"]]
    fig, axes = plt.subplots(3, 2, figsize=(14, 13))
    width = 0.8 / len(labels)
    colors = plt.cm.tab10.colors
    for ax, (key, title) in zip(axes.flat, panels):
        for k, label in enumerate(labels):
            values = []
            for s in scenes:
                entry = next((x for x in s["structures"] if x["label"] == label), None)
                if entry is None:
                    values.append(0)
                    continue
                v = entry[key]
                if isinstance(v, dict):
                    v = v["vs_embree"]
                values.append(max(v, 1e-4))
            xs = [i + (k - len(labels) / 2 + 0.5) * width for i in range(len(scenes))]
            ax.bar(xs, values, width, label=label, color=colors[k % len(colors)])
        ax.set_yscale("log")
        ax.axhline(1.0, color="black", linewidth=0.8)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel("x Embree (log)")
        ax.set_xticks(range(len(scenes)))
        ax.set_xticklabels([s["name"] for s in scenes])
        ax.grid(axis="y", which="both", alpha=0.3)
    handles, names = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="upper center", ncol=5, fontsize=9, bbox_to_anchor=(0.5, 0.965))
    fig.suptitle(
        f"lancer accel plugin vs Embree: {data['threads']} threads, median of {data['runs']} runs"
        + (" (--small)" if data.get("small") else ""),
        y=0.995,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.savefig(target, dpi=90)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot.py BENCHMARK.json CHART.png")
    main(sys.argv[1], sys.argv[2])

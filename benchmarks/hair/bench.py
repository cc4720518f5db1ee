"""The big hair render and what deep shadows buy (issue: hair and fur).

    LANCER_BUILD_DIR=build .venv/bin/python benchmarks/hair/bench.py [--quick] [--out out/hair]

scenes/hair.json (kajiya_kay under whitted, two point lights and an ambient one) with
150,000 strands x 32 segments grown on the head mesh, 1024 x 1024 at 16 spp, 2 threads:

  1. the big render, deep shadows (the scene's own: 512^2 maps, 16 rays per texel,
     epsilon 0.01, depth bias 0.01) against ray-traced transparent shadows (`ray`, the reference): grooming
     and curve building (the report's `build` phase), Embree's BVH (`bvh`), the
     deep-shadow passes, the render, the peak memory;
  2. error against time: deep shadows at map resolutions 128, 256, 512, 1024 and epsilon
     0.002, 0.01, 0.05, each rendered and compared (RMSE over the image) with the `ray`
     render of the same spp and seed, so that the error is the shadow method's alone;
     drawn into OUT/hair_error_vs_time.png.

--quick: 40,000 strands x 16 segments at 512 x 512 (the same questions, a minute or two).
Times are wall-clock seconds from each run's report on a shared 2-core machine: compare
them as ratios within one run. The last line printed is one JSON object.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("LANCER_BUILD_DIR", REPO / "build")).resolve()
sys.path.insert(0, str(BUILD / "python"))


def scene_with(method, resolution=512, epsilon=0.01, rays=16, folder=None):
    """scenes/hair.json with both point lights' shadow method set, written into folder (its
    files named by absolute paths, since the copy lives elsewhere)."""
    scene = json.loads((REPO / "scenes" / "hair.json").read_text())
    data = REPO / "scenes"
    scene["objects"][0]["file"] = str(data / scene["objects"][0]["file"])
    surface = scene["objects"][1]["groom"]["surface"]
    surface["file"] = str(data / surface["file"])
    for light in scene["lights"][1:]:
        light["shadow_method"] = method
        knobs = light.pop("shadow_map", {})
        if method == "deep_shadows":
            light["shadow_map"] = {"resolution": resolution, "rays_per_texel": rays, "epsilon": epsilon,
                                   "bias": knobs.get("bias", 0.01)}
    path = folder / f"hair_{method}_{resolution}_{epsilon}.json"
    path.write_text(json.dumps(scene))
    return path


def render(scene, settings, out):
    """Renders scene with --set settings; returns (image, report)."""
    import lancer
    report = out.with_suffix(".json")
    args = [str(BUILD / "bin" / "lancer"), "render", str(scene), "-o", str(out), "--report", str(report)]
    for s in settings:
        args += ["--set", s]
    subprocess.run(args, check=True, cwd=REPO, capture_output=True, text=True)
    image = np.asarray(lancer.read_image(str(out), ["R", "G", "B"]), np.float64)
    return image, json.loads(report.read_text())


def phases(report):
    p = report["phases_seconds"]
    passes = sum(v for k, v in p.items() if k.startswith("pass"))
    return {"build": p.get("build", 0), "bvh": p.get("bvh", 0), "passes": passes, "render": p.get("render", 0),
            "peak_memory_gb": report["peak_memory_bytes"] / 2**30}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=str(REPO / "out" / "hair"))
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    strands, segments, size = (40000, 16, 512) if a.quick else (150000, 32, 1024)
    base = [f"objects[1].groom.count={strands}", f"objects[1].groom.segments={segments}", f"film.width={size}",
            f"film.height={size}", "film.spp=16"]

    results = {"strands": strands, "segments": segments, "size": size, "spp": 16}
    ref, ref_report = render(scene_with("ray", folder=out), base, out / "ray.exr")
    results["ray"] = phases(ref_report)
    deep, deep_report = render(scene_with("deep_shadows", folder=out), base, out / "deep.exr")
    results["deep_shadows"] = phases(deep_report)
    results["deep_shadows"]["rmse_vs_ray"] = float(np.sqrt(np.mean((deep - ref) ** 2)))
    print(f"hair: {strands} strands x {segments} segments, {size}^2, 16 spp, 2 threads")
    print(f"{'shadows':<14} {'build s':>8} {'bvh s':>7} {'passes s':>9} {'render s':>9} {'total s':>8} {'peak GB':>8}")
    for k in ("ray", "deep_shadows"):
        r = results[k]
        total = r["build"] + r["bvh"] + r["passes"] + r["render"]
        r["total"] = total
        print(f"{k:<14} {r['build']:8.2f} {r['bvh']:7.2f} {r['passes']:9.2f} {r['render']:9.2f} {total:8.2f} "
              f"{r['peak_memory_gb']:8.2f}")
    print(f"deep shadows / ray, shadows and render: "
          f"{(results['deep_shadows']['passes'] + results['deep_shadows']['render']) / results['ray']['render']:.2f}x; "
          f"RMSE against ray {results['deep_shadows']['rmse_vs_ray']:.4g} (image mean {ref.mean():.4g})")

    sweep = []
    for resolution in (128, 256, 512, 1024):
        for epsilon in (0.002, 0.01, 0.05):
            img, rep = render(scene_with("deep_shadows", resolution, epsilon, folder=out), base,
                              out / "sweep.exr")
            p = phases(rep)
            sweep.append({"resolution": resolution, "epsilon": epsilon, "seconds": p["passes"] + p["render"],
                          "passes": p["passes"], "rmse": float(np.sqrt(np.mean((img - ref) ** 2)))})
            s = sweep[-1]
            print(f"  map {resolution:5d}, epsilon {epsilon:5.3f}: passes {s['passes']:6.2f} s, passes + render "
                  f"{s['seconds']:6.2f} s, RMSE {s['rmse']:.4g}")
    results["sweep"] = sweep
    results["ray"]["seconds"] = results["ray"]["render"]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for epsilon in (0.002, 0.01, 0.05):
            pts = [s for s in sweep if s["epsilon"] == epsilon]
            ax.plot([s["seconds"] for s in pts], [s["rmse"] for s in pts], "o-", label=f"deep shadows, epsilon {epsilon}")
            for s in pts:
                ax.annotate(str(s["resolution"]), (s["seconds"], s["rmse"]), fontsize=7)
        ax.axvline(results["ray"]["seconds"], color="k", ls="--", label="ray-traced (reference), its time")
        ax.set_xlabel("shadow passes + render (s)")
        ax.set_ylabel("RMSE against ray-traced shadows")
        ax.set_yscale("log")
        ax.legend(fontsize=7)
        ax.set_title(f"hair: {strands} strands, {size}^2, 16 spp")
        fig.tight_layout()
        fig.savefig(out / "hair_error_vs_time.png", dpi=120)
        print(f"wrote {out / 'hair_error_vs_time.png'}")
    except ImportError:
        print("matplotlib missing: no plot")
    print(json.dumps(results))


if __name__ == "__main__":
    main()

"""Texture filtering against aliasing: the image texture's four filters on a receding plane.

    PYTHONPATH=build/python .venv/bin/python benchmarks/textures/filtered_vs_unfiltered.py
    ... filtered_vs_unfiltered.py --quick        # smoke run: 160x80, spp 1 and 4, reference 64 spp

The texture: a 512 x 512 checkerboard of 4-texel squares (128 x 128 squares, linear values
0.05 and 0.8), written by the script as an EXR into a temporary folder with
lancer.write_image (the TextureSystem's tiled, MIP-mapped copy goes to a temporary
LANCER_TEXTURE_CACHE, removed at the end with the image). It is tiled over a ground quad
200 x 400 scene units (uv_scale 62.5 x 125: a square is 0.025 units, a texel 0.006, below
the footprint of every pixel: the texture is minified everywhere), seen from 1 unit above
it looking 12 degrees below the horizon, so that a pixel's footprint grows from a texel or
two at the bottom of the image to thousands of squares at the horizon: a point-sampled
lookup aliases, more and more towards the horizon.
Shading: phong kd = the texture, one directional light straight down without shadows,
whitted: the radiance is kd / pi, the texture alone.

Filters ("filter" of the "image" texture, docs/textures.md): closest (nearest texel),
bilinear (finest level only, footprint ignored), trilinear (MIP, default), anisotropic
(OIIO's elliptical MIP filter). The footprint comes from the camera's ray differentials,
scaled by max(1/8, 1/sqrt(spp)) (core/render/renderer.cpp): at more samples each lookup
filters over a smaller area, the film's box filter averaging the rest.

Reference: "closest" at --ref-spp (1024): the value of a pixel is the texture averaged
over the pixel (the box filter of the film), and the average of point samples of the
checker as drawn (sharp squares, the texels' nearest reconstruction) converges to exactly
that as spp grows. A trilinear render at the same spp would converge to something else:
each of its samples is itself a blur over 1/8 of a pixel plus the MIP levels' own
box-downsampling, added to the film's box (its distance to the closest reference is
printed). The reference's own noise is estimated from the film's variance AOV.

Measured, for each filter and spp (1, 4, 16, 64; fixed resolution, threads; printed): the
report's render phase, median of --runs renders; RMSE of the linear RGB against the
reference, over the whole image, the near field (depth below 10 units) and the far field
(depth 10 and more; the horizon); the far field's mean against the reference's (a filter
should keep it). Nothing is asserted. A table, an "equal error" table (the cheapest closest
and bilinear settings whose error is at or below each filtered setting's), the plot (error
against time, log-log, the images at 1 spp and magnified crops of the depths 3 to 10) and,
as the last line, one JSON object.
"""
import argparse
import json
import math
import os
import platform
import shutil
import statistics
import sys
import tempfile

import numpy as np
from common import render_checked, rmse

HERE = os.path.dirname(os.path.abspath(__file__))
FILTERS = ["closest", "bilinear", "trilinear", "anisotropic"]
TEXELS, SQUARE = 512, 4  # texels per side, texels per square
DARK, LIGHT = 0.05, 0.8
SQUARE_SIZE = 0.025  # scene units: a texel (6.25e-3) is below the footprint of every pixel
GROUND_W, GROUND_D = 200.0, 400.0
EYE_HEIGHT, PITCH = 1.0, 12.0  # degrees below the horizon
FOV = 40.0  # across the image's height (its smaller dimension)
NEAR_DEPTH = 10.0


def checker_texture(path):
    ij = np.arange(TEXELS) // SQUARE
    on = (ij[:, None] + ij[None, :]) % 2 == 1
    img = np.where(on, LIGHT, DARK).astype(np.float32)
    import lancer

    lancer.write_image(np.repeat(img[..., None], 3, axis=2), path)


def scene(texture_path, filt, width, height, seed=0, aovs=()):
    tile = TEXELS // SQUARE * SQUARE_SIZE
    pitch = math.radians(PITCH)
    return {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [0, EYE_HEIGHT, 0],
                   "look_at": [0, EYE_HEIGHT - 10 * math.tan(pitch), -10], "fov": FOV},
        "film": {"width": width, "height": height, "seed": seed, "aovs": list(aovs)},
        "lights": [{"type": "directional", "direction": [0, -1, 0], "intensity": 1.0, "shadows": False}],
        "textures": {"checker": {"type": "image", "file": texture_path, "filter": filt,
                                 "uv_scale": [GROUND_W / tile, GROUND_D / tile]}},
        "materials": {"ground": {"type": "phong", "kd": {"texture": "checker"}, "ks": 0}},
        "objects": [{"type": "quad", "corner": [-GROUND_W / 2, 0, 2], "edge_u": [GROUND_W, 0, 0],
                     "edge_v": [0, 0, -GROUND_D], "material": "ground"}],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: 160x80, spp 1 and 4, reference 64 spp, 1 run")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", type=int, default=None, help="renders per timing (median); default 3, quick 1")
    ap.add_argument("--ref-spp", type=int, default=None, help="default 1024 (quick 64)")
    ap.add_argument("--spp", default=None, help="comma-separated, default 1,4,16,64 (quick 1,4)")
    ap.add_argument("--plot", default=None, help="PNG to write (default benchmarks/textures/"
                    "filtered_vs_unfiltered.png; quick: none)")
    args = ap.parse_args()
    width, height = (160, 80) if args.quick else (320, 160)
    spps = [int(s) for s in args.spp.split(",")] if args.spp else ([1, 4] if args.quick else [1, 4, 16, 64])
    ref_spp = args.ref_spp or (64 if args.quick else 1024)
    runs = args.runs or (1 if args.quick else 3)
    threads = args.threads
    plot = args.plot if args.plot is not None else ("" if args.quick else os.path.join(HERE, "filtered_vs_unfiltered.png"))

    tmp = tempfile.mkdtemp(prefix="lancer_filter_bench_")
    os.environ["LANCER_TEXTURE_CACHE"] = os.path.join(tmp, "cache")  # read by the core at load
    import lancer

    try:
        texture = os.path.join(tmp, "checker.exr")
        checker_texture(texture)
        load_before = os.getloadavg()
        tile = TEXELS // SQUARE * SQUARE_SIZE
        print(f"filtered_vs_unfiltered: lancer {lancer.__version__}, {platform.node()}, {os.cpu_count()} CPUs, "
              f"load average {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}")
        print(f"  film {width}x{height}, box filter, jitter; whitted; threads {threads}; spp {spps}; "
              f"time = median of {runs} render(s) (the report's render phase)")
        print(f"  texture: {TEXELS}x{TEXELS} EXR checker, {SQUARE}-texel squares, {DARK} / {LIGHT}; tiled "
              f"{GROUND_W / tile:g} x {GROUND_D / tile:g} over a {GROUND_W:g} x {GROUND_D:g} ground (a square = "
              f"{SQUARE_SIZE} units); eye {EYE_HEIGHT} above it, {PITCH:g} deg below the horizon, fov {FOV:g}")
        print(f"  reference: closest at {ref_spp} spp, seed 1 (the measured renders: seed 0)")
        sys.stdout.flush()

        # AOVs listed in the film's own order (albedo, normal, depth, variance): see the README
        ref_scene = scene(texture, "closest", width, height, seed=1, aovs=["depth", "variance"])
        ref_img = render_checked(lancer.load(ref_scene), ref_spp, threads)
        ref = np.asarray(ref_img, np.float64)
        var = np.asarray(ref_img.aovs["variance"], np.float64)
        depth = np.asarray(ref_img.aovs["depth"], np.float64)
        if depth.ndim == 3:
            depth = depth[..., 0]
        alpha = np.asarray(ref_img.aovs["alpha"], np.float64)
        ground = alpha > 0.999
        near = ground & (depth < NEAR_DEPTH)
        far = ground & (depth >= NEAR_DEPTH)
        ref_noise = {"all": float(math.sqrt(var.mean())), "near": float(math.sqrt(var[near].mean())),
                     "far": float(math.sqrt(var[far].mean()))}
        tri_ref = np.asarray(render_checked(lancer.load(scene(texture, "trilinear", width, height, seed=1)),
                                            ref_spp, threads), np.float64)

        rows, crops = [], {}
        for filt in FILTERS:
            s = lancer.load(scene(texture, filt, width, height))
            render_checked(s, 1, threads)  # warm-up: the TextureSystem's tiles, first-touch pages
            for spp in spps:
                walls, img = [], None
                for _ in range(runs):
                    img = render_checked(s, spp, threads)
                    walls.append(img.report["phases_seconds"]["render"])
                img = np.asarray(img, np.float64)
                rows.append({"filter": filt, "spp": spp, "render_s": statistics.median(walls),
                             "render_min_s": min(walls), "rmse_all": rmse(img, ref), "rmse_near": rmse(img, ref, near),
                             "rmse_far": rmse(img, ref, far), "far_mean": float(img[far].mean())})
                if spp == spps[0]:
                    crops[filt] = img
                print(f"  {filt:>11} {spp:>3} spp: {rows[-1]['render_s']:.3f} s, RMSE {rows[-1]['rmse_all']:.4f}",
                      file=sys.stderr)
            del s
        load_after = os.getloadavg()

        ref_far_mean = float(ref[far].mean())
        print()
        print(f"reference: mean {ref.mean():.4f} (ground {ref[ground].mean():.4f}, far field {ref_far_mean:.4f}; "
              f"the checker's mean x kd/pi = {(DARK + LIGHT) / 2 / math.pi:.4f}); its own noise (RMSE, from the variance "
              f"AOV) all {ref_noise['all']:.5f}, near {ref_noise['near']:.5f}, far {ref_noise['far']:.5f}")
        print(f"pixels: {ground.sum()} on the ground, {near.sum()} near (depth < {NEAR_DEPTH:g}), {far.sum()} far, "
              f"of {ground.size}")
        print(f"trilinear at {ref_spp} spp against the closest reference: RMSE all {rmse(tri_ref, ref):.5f}, near "
              f"{rmse(tri_ref, ref, near):.5f}, far {rmse(tri_ref, ref, far):.5f}; far mean {tri_ref[far].mean():.4f}")
        print()
        print("| filter | spp | render s | RMSE all | RMSE near | RMSE far | far mean / reference's |")
        print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
        for r in rows:
            print(f"| {r['filter']} | {r['spp']} | {r['render_s']:.3f} | {r['rmse_all']:.4f} | {r['rmse_near']:.4f} | "
                  f"{r['rmse_far']:.4f} | {r['far_mean'] / ref_far_mean:.3f} |")
        print()
        print("Equal error (RMSE all): for each filtered setting, the cheapest point-sampled setting at or below its "
              "error, and the time ratio")
        print()
        print("| filtered setting | its RMSE | its time s | cheapest closest at or below | time ratio | "
              "cheapest bilinear at or below | time ratio |")
        print("| --- | ---: | ---: | --- | ---: | --- | ---: |")
        equal = []
        for r in rows:
            if r["filter"] not in ("trilinear", "anisotropic"):
                continue
            cells, entry = [], {"filter": r["filter"], "spp": r["spp"]}
            for point in ("closest", "bilinear"):
                ok = [p for p in rows if p["filter"] == point and p["rmse_all"] <= r["rmse_all"]]
                if ok:
                    best = min(ok, key=lambda p: p["render_s"])
                    ratio = best["render_s"] / r["render_s"]
                    cells += [f"{best['spp']} spp ({best['rmse_all']:.4f}, {best['render_s']:.3f} s)", f"{ratio:.2f}"]
                    entry[point] = {"spp": best["spp"], "time_ratio": ratio}
                else:
                    cells += [f"none up to {spps[-1]} spp", ""]
                    entry[point] = None
            equal.append(entry)
            print(f"| {r['filter']} {r['spp']} spp | {r['rmse_all']:.4f} | {r['render_s']:.3f} | " + " | ".join(cells)
                  + " |")
        print()
        print(f"load average after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")
        if plot:
            write_plot(plot, rows, ref, crops, spps[0], runs, threads, width, height, ground & (depth >= 3) & (depth < 10))
            print(f"wrote {plot}")
        print(json.dumps({"benchmark": "filtered_vs_unfiltered", "lancer": lancer.__version__, "width": width,
                          "height": height, "threads": threads, "runs": runs, "ref_spp": ref_spp,
                          "load_average": [load_before[0], load_after[0]], "reference_noise": ref_noise,
                          "trilinear_reference_rmse": rmse(tri_ref, ref), "reference_far_mean": ref_far_mean,
                          "rows": rows, "equal_error": equal}))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def write_plot(path, rows, ref, crops, crop_spp, runs, threads, width, height, band_mask):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    fig = plt.figure(figsize=(14, 10))
    grid = fig.add_gridspec(3, 5, height_ratios=[1.6, 0.62, 0.62])
    for col, (key, title) in enumerate((("rmse_all", "RMSE, whole image"), ("rmse_far", "RMSE, far field"))):
        ax = fig.add_subplot(grid[0, 0:2] if col == 0 else grid[0, 2:5])
        for filt in FILTERS:
            rs = [r for r in rows if r["filter"] == filt]
            ax.loglog([r["render_s"] for r in rs], [r[key] for r in rs], "o-", label=filt)
            for r in rs:
                ax.annotate(f'{r["spp"]}', (r["render_s"], r[key]), fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
            axis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(f"render time (s, {width}x{height}, {threads} threads, median of {runs}); labels: spp")
        ax.set_ylabel(title + " against closest at high spp")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("image texture filters on a receding checkerboard")
    # the whole frame, then the band of depths 3 to 10 (squares of about one pixel to a
    # few per pixel: where the moire starts), magnified
    band_rows = np.where(band_mask.any(axis=1))[0]
    top, bottom = int(band_rows.min()), int(band_rows.max()) + 1
    panels = [("reference", ref)] + [(f"{f}, {crop_spp} spp", crops[f]) for f in FILTERS]
    for i, (title, img) in enumerate(panels):
        a = fig.add_subplot(grid[1, i])
        a.imshow(np.clip(img, 0, 1) ** (1 / 2.2), interpolation="nearest")
        a.set_title(title, fontsize=9)
        a.axis("off")
        b = fig.add_subplot(grid[2, i])
        band = img[top:bottom, width // 3: 2 * width // 3]
        b.imshow(np.clip(band, 0, 1) ** (1 / 2.2), interpolation="nearest", aspect="auto")
        b.set_title("depths 3 to 10, middle third, magnified", fontsize=8)
        b.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


if __name__ == "__main__":
    main()

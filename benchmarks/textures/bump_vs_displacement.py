"""Bump mapping against true displacement of the same height field, on a plane.

    PYTHONPATH=build/python .venv/bin/python benchmarks/textures/bump_vs_displacement.py
    ... bump_vs_displacement.py --quick          # smoke run: small image, meshes up to 128^2

The surface: the square [-1, 1] x [-1, 1] of the plane y = 0 ((u, v) along x and -z),
height F(u, v) = A sin(2 pi f u) sin(2 pi f v), A = 0.025, f = 4.25 (the "waves"
texture; f is not an integer so that the far edge v = 1 and the side edge u = 1 are wavy
and the displaced sheet has a silhouette of its own against the black background).
  bump:   a "quad" whose phong material has "bump": {"texture": waves, "scale": 1}; the
          waves texture gives the exact dF/du, dF/dv (no finite differences).
  mesh N: the same square as an inline "mesh" of N x N quads (2 N^2 triangles), every
          vertex moved by F along +y, with the exact normals of the displaced surface,
          (-2 F_u, 4, 2 F_v) normalised; the same phong material without bump.
  flat:   the quad without bump, a baseline: the error of ignoring the relief, and what
          bump costs over it (ray differentials, derivatives, shadowing factor).
Why a plane: on a plane the normal does not turn (n'_u = n'_v = 0), so the terms Blinn
drops vanish and bump mapping's normal is exactly the displaced surface's normal at the
same (u, v). What is left between the two is geometry only: bump shades the undisplaced
point (parallax: the ray meets the displaced surface elsewhere), casts no shadow of its
own relief and keeps the quad's straight outline. On a sphere the normal would carry an
O(F / R) error as well, mixed into the same figures.

Lancer's bump shading also multiplies direct light by a bump-shadowing factor
(core/integrators/shading.h, bumpShadowing: G = min(1, (ng.wi) / ((ns.wi)(ng.ns))), -G^3 + G^2 + G),
a smooth stand-in for the relief's own shadows that darkens slopes turned towards a low
light; it is 1 to within 0.5 % for a light 60 degrees up and this relief.

Two lights, one at a time, both with shadows: "grazing", a directional light 12 degrees
above the plane (below the steepest slope, 18.5 degrees: the relief shadows itself), and
"high", 60 degrees up (no self-shadowing, G ~ 1). Their intensities give the flat plane the
same irradiance. The camera looks down at 25 to 49 degrees, steeper than any slope, so no
point of the displaced surface hides another (no silhouettes inside the square).

Measured, per representation, at fixed resolution, spp and threads (printed):
  - render time (grazing light): the report's render phase, median of --runs renders, and
    the process CPU seconds of the same renders (steadier on a shared machine); every
    representation stays loaded and the renders go in rounds, one of each per round;
  - load: numpy generation of the arrays, the lancer.load() wall time (JSON encoding,
    parsing, building, Embree BVH), the BVH phase alone; triangles; the resident memory the
    loaded scene keeps (RSS after load minus before, the Python arrays freed);
  - RMSE of the linear RGB against the reference (the finest mesh at --ref-spp, under the
    same light, seed 1 where the measured renders use seed 0; the film's variance AOV
    estimates the reference's own noise):
      all              grazing light, every pixel: outline, shadows, parallax, G;
      interior         grazing light, pixels whose every sample lies inside the square
                       inset by 0.1 in (u, v): no outline; shadows, parallax, G;
      all, high        high light, every pixel: outline and parallax;
      interior, high   high light, the interior: no outline, no shadows, G ~ 1; what is
                       left of bump's error is the parallax, bump shading the undisplaced
                       point: first order in F (it would vanish seen from straight above).
    and the mean of the interior over the reference's (under each light).
  - a check of the normal without parallax: an orthographic camera straight above, shadows
    off, bump against the 256^2 mesh for lights at 12 .. 80 degrees (same seed): the
    difference left is G alone.
Ratios: for each error column, the coarsest mesh whose error is at most bump's, and its
render and load times over bump's (equal error). Nothing is asserted. The last line is a
JSON object with every figure; --plot writes the error against the triangle count (bump as
lines) and the images.
"""
import argparse
import ctypes
import gc
import json
import math
import os
import platform
import resource
import statistics
import sys
import time

import numpy as np

import lancer
from common import render_checked, rmse

HERE = os.path.dirname(os.path.abspath(__file__))

AMPLITUDE = 0.025
FREQ = 4.25
MARGIN = 0.1  # of (u, v), for the interior
LIGHTS = {"grazing": 12.0, "high": 60.0}  # elevation above the plane, degrees
FLAT_IRRADIANCE = 1.5  # of the flat plane, for either light
VIEW = {"type": "perspective", "position": [0, 1.6, 2.4], "look_at": [0, 0, -0.15], "fov": 45}
TOP = {"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "height": 2.2}
MATERIAL = {"type": "phong", "kd": 0.7, "ks": 0.15, "shininess": 30, "highlight": "blinn"}


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def release_memory():
    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except OSError:
        pass


def light(elevation, shadows=True):
    el = math.radians(elevation)
    to_light = np.array([-0.8 * math.cos(el), math.sin(el), -0.6 * math.cos(el)])
    return {"type": "directional", "direction": (-to_light).tolist(), "intensity": FLAT_IRRADIANCE / math.sin(el),
            "shadows": shadows}


def scene(obj, width, height, elevation, shadows=True, seed=0, camera=VIEW, materials=None, integrator=None):
    s = {"lancer": 1, "camera": camera,
         "film": {"width": width, "height": height, "seed": seed, "aovs": []},
         "lights": [light(elevation, shadows)],
         "textures": {"waves": {"type": "waves", "amplitude": AMPLITUDE, "fu": FREQ, "fv": FREQ}},
         "materials": materials or {"plain": MATERIAL, "bumped": dict(MATERIAL, bump={"texture": "waves", "scale": 1}),
                                    "bumped_raw": dict(MATERIAL, bump={"texture": "waves", "scale": 1,
                                                                       "shadowing": False})},
         "objects": [obj]}
    if integrator:
        s["integrator"] = integrator
    return s


def quad(material, inset=0.0):
    a, b = -1 + 2 * inset, 1 - 2 * inset
    return {"type": "quad", "corner": [a, 0, b], "edge_u": [b - a, 0, 0], "edge_v": [0, 0, a - b], "material": material}


def displaced_mesh(n):
    """The inline mesh of n x n quads (numbers rounded to 7 decimals: float precision,
    shorter JSON)."""
    t = np.linspace(0.0, 1.0, n + 1)
    u, v = np.meshgrid(t, t, indexing="xy")  # row j = v, column i = u
    w = 2 * math.pi * FREQ
    f = AMPLITUDE * np.sin(w * u) * np.sin(w * v)
    fu = AMPLITUDE * w * np.cos(w * u) * np.sin(w * v)
    fv = AMPLITUDE * w * np.sin(w * u) * np.cos(w * v)
    pos = np.stack([-1 + 2 * u, f, 1 - 2 * v], -1).reshape(-1, 3)
    # (Q_u x Q_v) with Q_u = (2, F_u, 0), Q_v = (0, F_v, -2)
    nrm = np.stack([-2 * fu, np.full_like(fu, 4.0), 2 * fv], -1).reshape(-1, 3)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    i = np.arange(n)
    a = (i[None, :] + (n + 1) * i[:, None]).ravel()  # corner (i, j) of each quad
    idx = np.stack([a, a + 1, a + n + 2, a, a + n + 2, a + n + 1], -1)  # (+u) x (+v) = +y
    return {"type": "mesh", "material": "plain",
            "vertices": np.round(pos, 7).ravel().tolist(),
            "normals": np.round(nrm, 7).ravel().tolist(),
            "indices": idx.ravel().tolist()}


def representation(name):
    if name == "flat":
        return quad("plain")
    if name in ("bump", "bump_raw"):
        return quad("bumped" if name == "bump" else "bumped_raw")
    return displaced_mesh(name)


def phase(info, name):
    return float(info.get("phases_seconds", {}).get(name, float("nan")))


def load_representation(name, width, height):
    """The representation `name` ("flat", "bump" or an int n) under each light; the load figures
    are of the first (grazing) one, the memory the mean of the two."""
    release_memory()
    rss0 = rss_bytes()
    g0 = time.perf_counter()
    obj = representation(name)
    gen = time.perf_counter() - g0
    scenes, load, info = {}, None, None
    for key, elevation in LIGHTS.items():
        d = scene(obj, width, height, elevation)
        t0 = time.perf_counter()
        scenes[key] = lancer.load(d)
        if load is None:
            load, info = time.perf_counter() - t0, scenes[key].info()
        del d
    del obj
    release_memory()
    rss1 = rss_bytes()
    tris = 2 if name in ("flat", "bump", "bump_raw") else 2 * name * name
    return scenes, {"generate_s": gen, "load_s": load, "bvh_s": phase(info, "bvh"), "triangles": tris,
                    "scene_rss_mb": (rss1 - rss0) / 1e6 / len(LIGHTS)}


def interior_mask(width, height, threads):
    """Pixels all of whose 64 samples land on the inset square (aov integrator: the
    colour is the albedo, 1 on the square, 0 off it)."""
    mats = {"white": {"type": "phong", "kd": 1.0}}
    s = lancer.load(scene(quad("white", MARGIN), width, height, 60, materials=mats, integrator={"type": "aov"}))
    img = np.asarray(render_checked(s, 64, threads))
    return img.min(axis=2) > 0.9999


def top_down_check(n, size, spp, threads):
    """Bump against the n^2 mesh seen from straight above (no parallax), shadows off."""
    out = []
    for elevation in (12, 30, 60, 80):
        img = {}
        for name in ("bump", "bump_raw", n):
            d = scene(representation(name), size, size, elevation, shadows=False, camera=TOP)
            img[name] = np.asarray(render_checked(lancer.load(d), spp, threads), np.float64)
            del d
        out.append({"elevation": elevation, "rmse": rmse(img["bump"], img[n]), "mesh_mean": float(img[n].mean()),
                    "bump_mean": float(img["bump"].mean()), "bump_raw_mean": float(img["bump_raw"].mean()),
                    "rmse_raw": rmse(img["bump_raw"], img[n])})
    release_memory()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: 160x120, meshes 16..128, spp 4, ref 32")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", type=int, default=None, help="renders per timing (median); default 3, quick 1")
    ap.add_argument("--spp", type=int, default=None, help="default 16 (quick 4)")
    ap.add_argument("--ref-spp", type=int, default=None, help="default 256 (quick 32)")
    ap.add_argument("--plot", default=None, help="PNG to write (default benchmarks/textures/"
                    "bump_vs_displacement.png; quick: none)")
    args = ap.parse_args()
    width, height = (160, 120) if args.quick else (320, 240)
    levels = [16, 32, 64, 128] if args.quick else [16, 32, 64, 128, 256, 512, 1024]
    spp = args.spp or (4 if args.quick else 16)
    ref_spp = args.ref_spp or (32 if args.quick else 256)
    runs = args.runs or (1 if args.quick else 3)
    check_n, check_size = (64, 80) if args.quick else (256, 160)
    plot = args.plot if args.plot is not None else ("" if args.quick else os.path.join(HERE, "bump_vs_displacement.png"))
    threads = args.threads

    load_before = os.getloadavg()
    print(f"bump_vs_displacement: lancer {lancer.__version__}, {platform.node()}, {os.cpu_count()} CPUs, "
          f"load average {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}")
    print(f"  film {width}x{height}, box filter, jitter; whitted (direct light, shadows); {spp} spp; threads {threads}; "
          f"time = median of {runs} render(s) (the report's render phase), grazing light")
    print(f"  height F = {AMPLITUDE} sin(2 pi {FREQ} u) sin(2 pi {FREQ} v) on [-1,1]^2 (y = 0); steepest slope "
          f"{math.degrees(math.atan(AMPLITUDE * 2 * math.pi * FREQ / 2)):.1f} deg; directional lights "
          + ", ".join(f"{k} {v:g} deg" for k, v in LIGHTS.items())
          + f" above the plane; camera {VIEW['position']} -> {VIEW['look_at']}, fov {VIEW['fov']}")
    print(f"  reference: mesh {levels[-1]}^2 ({2 * levels[-1] ** 2:,} triangles) at {ref_spp} spp, seed 1 (the "
          f"measured renders: seed 0); interior: every sample inside the square inset by {MARGIN} in (u,v)")
    sys.stdout.flush()

    mask = interior_mask(width, height, threads)
    ref = {}
    finest = levels[-1]
    obj = displaced_mesh(finest)  # the reference: the finest mesh, another seed, the variance AOV
    for key, elevation in LIGHTS.items():
        d = scene(obj, width, height, elevation, seed=1)
        d["film"]["aovs"] = ["variance"]
        img = render_checked(lancer.load(d), ref_spp, threads)
        del d
        ref[key] = np.asarray(img, np.float64)
        var = np.asarray(img.aovs["variance"], np.float64)  # of each pixel's mean
        ref[key + "_noise"] = float(math.sqrt(var.mean()))
        ref[key + "_noise_interior"] = float(math.sqrt(var[mask].mean()))
        ref[key + "_mean_interior"] = float(ref[key][mask].mean())
        del img
    del obj

    # Every representation stays loaded; the timed renders go in rounds, each round
    # rendering every representation once (a change in machine load hits all of them).
    names = ["flat", "bump", "bump_raw"] + levels
    loaded, rows = {}, []
    for name in names:
        loaded[name], row = load_representation(name, width, height)
        label = {"flat": "flat quad (no relief)", "bump": "bump",
                 "bump_raw": "bump, shadowing false"}.get(name, f"mesh {name}^2")
        row.update({"name": label, "n": {"flat": -1, "bump": 0, "bump_raw": 0.5}.get(name, name)})
        rows.append(row)
        render_checked(loaded[name]["grazing"], 1, threads)  # warm-up (first-touch page faults)
    walls = {name: [] for name in names}
    cpus = {name: [] for name in names}
    last = {}
    for _ in range(runs):
        for name in names:
            c0 = cpu_seconds()
            img = render_checked(loaded[name]["grazing"], spp, threads)
            cpus[name].append(cpu_seconds() - c0)
            walls[name].append(img.report["phases_seconds"]["render"])
            last[name] = np.asarray(img, np.float32)
    for name, row in zip(names, rows):
        img = last[name]
        img_high = np.asarray(render_checked(loaded[name]["high"], spp, threads), np.float32)
        row.update({"render_s": statistics.median(walls[name]), "render_cpu_s": statistics.median(cpus[name]),
                    "rmse_all": rmse(img, ref["grazing"]), "rmse_interior": rmse(img, ref["grazing"], mask),
                    "rmse_all_high": rmse(img_high, ref["high"]),
                    "rmse_interior_high": rmse(img_high, ref["high"], mask),
                    "mean_interior_ratio": float(img[mask].mean() / ref["grazing"][mask].mean()),
                    "mean_interior_high_ratio": float(img_high[mask].mean() / ref["high"][mask].mean())})
        if name == "bump":
            row["image"], row["image_high"] = img, img_high
        print(f"  {row['name']:>12}: {row['render_s']:.3f} s, RMSE {row['rmse_all']:.4f}", file=sys.stderr)
    del loaded
    release_memory()
    rows.sort(key=lambda r: r["n"])  # flat (n = -1), bump (0), bump without the terminator term (0.5), the meshes
    bump, meshes = rows[1], [r for r in rows if r["n"] >= 1]
    check = top_down_check(check_n, check_size, spp, threads)
    load_after = os.getloadavg()

    print()
    print(f"reference, grazing light: mean over the interior {ref['grazing_mean_interior']:.4f}; its own noise (RMSE, "
          f"from the variance AOV) all {ref['grazing_noise']:.5f}, interior {ref['grazing_noise_interior']:.5f}")
    print(f"reference, high light: mean over the interior {ref['high_mean_interior']:.4f}; its own noise interior "
          f"{ref['high_noise_interior']:.5f}; interior = {int(mask.sum())} of {mask.size} pixels")
    print()
    print("| representation | triangles | generate s | load s | of which BVH s | scene RSS MB | render s | "
          "CPU s | RMSE grazing, all | grazing, interior | high, all | high, interior | interior mean / reference's, "
          "grazing; high |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(f"| {r['name']} | {r['triangles']:,} | {r['generate_s']:.3f} | {r['load_s']:.3f} | {r['bvh_s']:.3f} | "
              f"{max(r['scene_rss_mb'], 0.0):.1f} | {r['render_s']:.3f} | {r['render_cpu_s']:.3f} | {r['rmse_all']:.4f} | "
              f"{r['rmse_interior']:.4f} | {r['rmse_all_high']:.4f} | {r['rmse_interior_high']:.4f} | "
              f"{r['mean_interior_ratio']:.3f}; {r['mean_interior_high_ratio']:.3f} |")
    print()
    print("Equal error: the coarsest mesh with an RMSE at most bump's, and its times over bump's")
    print()
    print("| error | bump RMSE | coarsest mesh at or below | its RMSE | render time / bump's | CPU time / bump's | "
          "load time / bump's |")
    print("| --- | ---: | --- | ---: | ---: | ---: | ---: |")
    ratios = {}
    for key, label in (("rmse_all", "grazing light, all pixels"), ("rmse_interior", "grazing light, interior"),
                       ("rmse_all_high", "high light, all pixels"), ("rmse_interior_high", "high light, interior")):
        match = next((r for r in meshes if r[key] <= bump[key]), None)
        if match is None:
            print(f"| {label} | {bump[key]:.4f} | none (the finest is {meshes[-1][key]:.4f}) | | | | |")
            ratios[key] = None
            continue
        rt, lt = match["render_s"] / bump["render_s"], match["load_s"] / bump["load_s"]
        ct = match["render_cpu_s"] / bump["render_cpu_s"]
        ratios[key] = {"mesh": match["n"], "render_ratio": rt, "cpu_ratio": ct, "load_ratio": lt}
        coarsest = " (the coarsest tried)" if match is meshes[0] else ""
        print(f"| {label} | {bump[key]:.4f} | {match['name']}{coarsest} | {match[key]:.4f} | {rt:.2f} | {ct:.2f} | {lt:.1f} |")
    print()
    print(f"The normal without parallax: orthographic camera straight down, {check_size}x{check_size}, {spp} spp, "
          f"shadows off, bump against mesh {check_n}^2 (same seed)")
    print()
    print("| light elevation | RMSE bump - mesh | mean mesh | mean bump | bump / mesh | "
          "RMSE, shadowing false | its mean / mesh |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for c in check:
        print(f"| {c['elevation']} deg | {c['rmse']:.5f} | {c['mesh_mean']:.4f} | {c['bump_mean']:.4f} | "
              f"{c['bump_mean'] / c['mesh_mean']:.3f} | {c['rmse_raw']:.5f} | {c['bump_raw_mean'] / c['mesh_mean']:.3f} |")
    print()
    print(f"load average after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")

    if plot:
        write_plot(plot, rows, ref, mask, spp, runs, threads, width, height)
        print(f"wrote {plot}")
    out = {"benchmark": "bump_vs_displacement", "lancer": lancer.__version__, "width": width, "height": height,
           "spp": spp, "ref_spp": ref_spp, "threads": threads, "runs": runs,
           "load_average": [load_before[0], load_after[0]], "amplitude": AMPLITUDE, "frequency": FREQ,
           "lights_deg": LIGHTS, "interior_pixels": int(mask.sum()),
           "reference": {k: v for k, v in ref.items() if not isinstance(v, np.ndarray)},
           "rows": [{k: v for k, v in r.items() if not k.startswith("image")} for r in rows],
           "equal_error": ratios, "top_down_check": check}
    print(json.dumps(out))


def write_plot(path, rows, ref, mask, spp, runs, threads, width, height):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 10.5))
    grid = fig.add_gridspec(3, 3, height_ratios=[1.3, 1, 1])
    ax = fig.add_subplot(grid[0, :])
    bump, meshes = rows[1], [r for r in rows if r["n"] >= 1]
    for key, label, colour in (("rmse_all", "grazing light, all pixels", "C0"),
                               ("rmse_interior", "grazing light, interior", "C1"),
                               ("rmse_all_high", "high light, all pixels", "C3"),
                               ("rmse_interior_high", "high light, interior", "C2")):
        ax.loglog([r["triangles"] for r in meshes], [r[key] for r in meshes], "o-", color=colour,
                  label=f"displaced mesh, {label}")
        ax.axhline(bump[key], color=colour, linestyle="--", linewidth=1, label=f"bump, {label}")
    for r in meshes:
        ax.annotate(f'{r["n"]}², {r["render_s"]:.2f} s', (r["triangles"], r["rmse_all"]), fontsize=7,
                    xytext=(3, 4), textcoords="offset points")
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(f"triangles of the displaced mesh (labels: N² quads, render time at {width}x{height}, {spp} spp, "
                  f"{threads} threads, median of {runs}; bump: {bump['render_s']:.2f} s)")
    ax.set_ylabel("RMSE against the finest mesh at high spp")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="center right")
    ax.set_title("bump mapping against displacement (waves on a plane)")

    def show(axis, img, title):
        axis.imshow(np.clip(np.asarray(img), 0, 1) ** (1 / 2.2))
        axis.set_title(title, fontsize=9)
        axis.axis("off")

    for row_index, (key, image_key, label) in enumerate((("grazing", "image", "grazing light"),
                                                         ("high", "image_high", "high light"))):
        show(fig.add_subplot(grid[1 + row_index, 0]), ref[key], f"reference (mesh), {label}")
        show(fig.add_subplot(grid[1 + row_index, 1]), bump[image_key], f"bump, {label}, {spp} spp")
        diff = np.abs(np.asarray(bump[image_key], np.float64) - ref[key]).mean(axis=2)
        a = fig.add_subplot(grid[1 + row_index, 2])
        a.imshow(diff, cmap="magma", vmin=0, vmax=0.3)
        a.contour(mask, levels=[0.5], colors="cyan", linewidths=0.6)
        a.set_title("|bump - reference|, 0 to 0.3 (cyan: the interior)", fontsize=9)
        a.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


if __name__ == "__main__":
    main()

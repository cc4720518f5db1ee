"""Heterogeneous media: what the majorant grid buys over one global majorant and over
fixed-step ray marching (issue 13, benchmarks/volumes/README.md).

    LANCER_BUILD_DIR=build .venv/bin/python benchmarks/volumes/bench.py \
        [--scenes smoke,cloud] [--size 512] [--spp 4,16,64] [--ref-spp 1024] [--chunk-spp 64]

Scenes (volume_scenes.py, written into OUT): the shared smoke grid (LANCER_ASSETS, default
../shared/assets; skipped with a message when absent) and the 256^3 procedural cloud
(generated into OUT by lancer_make_volume_grids), lit by a directional sun and a sky,
path tracing with max_depth 16. For each scene:

  1. a converged reference: --ref-spp with the majorant grid (majorant_cell 8), rendered
     in chunks of --chunk-spp with independent seeds; its own noise (the variance of the
     mean of the chunks) is subtracted from every MSE below;
  2. sweeps over --spp of
       grid4, grid8, grid16   delta tracking against the majorant grid, majorant_cell 4/8/16
       global                 delta tracking against one majorant for the whole grid
       march0.5 ... march8    integration ray_march, step 0.5, 1, 2, 4, 8 voxels (biased:
                              its error floors at the bias, which the sweep shows; the
                              table also gives each image's mean against the reference's)
     each render timed (the render phase of the report, wall clock; and the process's CPU
     seconds over the render), its RMSE against the reference;
  3. a table with, per configuration and spp, time, CPU, RMSE and the equal-error ratio
     against `global` at the same spp: (time x MSE of global) / (time x MSE of this one),
     by CPU seconds (the machine is shared: wall clocks are noisy); and OUT/volumes_error_vs_time.png
     (log-log RMSE against CPU seconds, one line per configuration and scene).

Each measured row is kept in OUT/rows/ (keyed by scene, size, reference spp, configuration
and spp) and reused by a later run with the same keys, marked "cached" in the table, so that
configurations or spp can be added to a sweep without rendering the others again (delete
OUT/rows to measure everything anew).

Every render runs in its own subprocess (the lancer Python module, 2 threads). The load
average is printed next to the timings. The last line printed is one JSON object.
Benchmarks print figures; nothing here asserts a time.
"""
import argparse
import json
import os
import pathlib
import resource
import subprocess
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
import volume_scenes  # noqa: E402

CONFIGS = {
    "grid4": {"majorant": "grid", "majorant_cell": 4},
    "grid8": {"majorant": "grid", "majorant_cell": 8},
    "grid16": {"majorant": "grid", "majorant_cell": 16},
    "global": {"majorant": "global"},
    "march0.5": {"integration": "ray_march", "step": 0.5},
    "march1": {"integration": "ray_march", "step": 1},
    "march2": {"integration": "ray_march", "step": 2},
    "march4": {"integration": "ray_march", "step": 4},
    "march8": {"integration": "ray_march", "step": 8},
}


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def loadavg():
    return os.getloadavg()[0]


# --- worker (a subprocess per render) ------------------------------------------------
def worker(args):
    import lancer
    scene = json.loads(pathlib.Path(args.scene).read_text())
    images, walls, cpus = [], [], []
    for k in range(args.chunks):
        if args.chunks > 1:
            scene["film"]["seed"] = 1000 + k
        s = lancer.load(scene, base_dir=str(pathlib.Path(args.scene).parent))
        if k == 0:
            s.render(spp=1, threads=args.threads)  # warm (page faults of the first frame)
        c0 = cpu_seconds()
        img = s.render(spp=int(args.spp), threads=args.threads)
        walls.append(img.report["phases_seconds"]["render"])
        cpus.append(cpu_seconds() - c0)
        images.append(np.asarray(img, np.float32)[..., :3])
    stack = np.stack(images)
    np.save(args.output, stack.mean(0))
    if args.chunks > 1:
        np.save(args.output.replace(".npy", ".var.npy"), stack.var(0, ddof=1) / args.chunks)
    print(json.dumps({"seconds": sum(walls), "cpu_seconds": sum(cpus), "rays": img.report["rays"]}))


def run_worker(scene_path, spp, output, chunks=1, threads=2):
    env = dict(os.environ)
    build = volume_scenes.build_dir()
    env["PYTHONPATH"] = os.pathsep.join([str(build / "python"), env.get("PYTHONPATH", "")])
    cmd = [sys.executable, __file__, "--worker", "--scene", str(scene_path), "--spp", str(spp), "--output",
           str(output), "--chunks", str(chunks), "--threads", str(threads)]
    load = loadavg()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{scene_path.name}: {r.stderr.strip()}")
    out = json.loads(r.stdout.strip().splitlines()[-1])
    out["load_average"] = round((load + loadavg()) / 2, 2)
    return out


def rmse(img, ref, ref_var):
    mse = float(np.mean((img.astype(np.float64) - ref) ** 2) - np.mean(ref_var))
    return float(np.sqrt(max(mse, 0.0)))


def write_config(scene, name, size, folder):
    s = json.loads(json.dumps(scene))
    s["film"].update({"width": size, "height": size, "aovs": []})
    medium = s["media"]["smoke"]
    medium.update(CONFIGS[name])
    path = folder / f"{s['_name']}_{name}.json"
    s.pop("_name")
    path.write_text(json.dumps(s, indent=1))
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("--scene")
    ap.add_argument("--output")
    ap.add_argument("--chunks", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scenes", default="smoke,cloud")
    ap.add_argument("--configs", default=",".join(CONFIGS))
    ap.add_argument("--size", type=int, default=512, help="film width and height")
    ap.add_argument("--spp", default="4,16,64", help="comma-separated (the worker: one number)")
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--chunk-spp", type=int, default=64)
    ap.add_argument("--out", default=str(REPO / "out" / "volumes"))
    args = ap.parse_args()
    if args.worker:
        return worker(args)

    out = pathlib.Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    spps = [int(x) for x in args.spp.split(",")]
    configs = [c for c in args.configs.split(",") if c]
    results = {"size": args.size, "spp": spps, "ref_spp": args.ref_spp, "scenes": {}}
    print(f"volumes: {args.size}x{args.size}, spp {spps}, reference {args.ref_spp} spp "
          f"({args.ref_spp // args.chunk_spp} x {args.chunk_spp}), 2 threads, {os.cpu_count()} cores")
    for name in args.scenes.split(","):
        if name == "smoke":
            made = volume_scenes.smoke(out)
            if made is None:
                print(f"smoke: SKIPPED: {volume_scenes.assets_dir() / 'volumes' / 'smoke1.vdb'} is absent "
                      f"(set LANCER_ASSETS to the folder holding volumes/smoke1.vdb)")
                results["scenes"]["smoke"] = {"skipped": "smoke1.vdb absent"}
                continue
        elif name == "cloud":
            made = volume_scenes.cloud(out)
        else:
            raise SystemExit(f"unknown scene {name}")
        scene, info = made
        scene["_name"] = name
        print(f"{name}: {info['active_voxels']} active voxels, index box {info['index_min']}-{info['index_max']}, "
              f"max density {info['max']:.3g}", flush=True)
        ref_path = out / f"{name}_{args.size}_ref{args.ref_spp}.npy"
        ref_scene = write_config(scene, "grid8", args.size, out)
        if not ref_path.exists():
            chunks = max(2, args.ref_spp // args.chunk_spp)
            t = run_worker(ref_scene, args.ref_spp // chunks, ref_path, chunks=chunks)
            print(f"  reference: grid8, {chunks} x {args.ref_spp // chunks} spp, {t['seconds']:.1f} s "
                  f"(load {t['load_average']})", flush=True)
        ref = np.load(ref_path)
        ref_var = np.load(str(ref_path).replace(".npy", ".var.npy"))
        rows = []
        (out / "rows").mkdir(exist_ok=True)
        for config in configs:
            path = write_config(scene, config, args.size, out)
            for spp in spps:
                cached = out / "rows" / f"{name}_{args.size}_ref{args.ref_spp}_{config}_{spp}.json"
                if cached.exists():
                    row = json.loads(cached.read_text())
                    row["cached"] = True
                else:
                    t = run_worker(path, spp, out / f"{name}_{config}.npy")
                    img = np.load(out / f"{name}_{config}.npy")
                    row = {"config": config, "spp": spp, "seconds": t["seconds"], "cpu_seconds": t["cpu_seconds"],
                           "rmse": rmse(img, ref, ref_var), "mean": img.reshape(-1, 3).mean(0).tolist(),
                           "load_average": t["load_average"]}
                    cached.write_text(json.dumps(row))
                rows.append(row)
                print(f"  {config:9s} {spp:5d} spp {row['seconds']:8.2f} s  cpu {row['cpu_seconds']:8.2f} s  "
                      f"RMSE {row['rmse']:.5f}  (load {row['load_average']}{', cached' if row.get('cached') else ''})",
                      flush=True)
        for r in rows:
            g = next((x for x in rows if x["config"] == "global" and x["spp"] == r["spp"]), None)
            if g and r["rmse"] > 0:
                r["equal_error_vs_global_cpu"] = (g["cpu_seconds"] * g["rmse"] ** 2) / (r["cpu_seconds"] * r["rmse"] ** 2)
                r["equal_error_vs_global_wall"] = (g["seconds"] * g["rmse"] ** 2) / (r["seconds"] * r["rmse"] ** 2)
        results["scenes"][name] = {"info": info, "reference_mean": ref.reshape(-1, 3).mean(0).tolist(),
                                   "reference_noise_rmse": float(np.sqrt(np.mean(ref_var))), "rows": rows}
        print(table(name, results["scenes"][name]), flush=True)
    plot(results, out)
    print(json.dumps(results))


def table(name, r):
    lines = [f"{name}: reference mean {np.round(r['reference_mean'], 4).tolist()}, its own noise (RMSE) "
             f"{r['reference_noise_rmse']:.5f}",
             f"  {'config':9s} {'spp':>5s} {'time s':>8s} {'CPU s':>8s} {'load':>5s} {'RMSE':>9s} {'mean vs ref':>11s} "
             f"{'time x MSE vs global (CPU; wall)':>34s}"]
    ref_mean = float(np.mean(r["reference_mean"]))
    for x in r["rows"]:
        ratio = (f"{x['equal_error_vs_global_cpu']:.2f}x; {x['equal_error_vs_global_wall']:.2f}x"
                 if "equal_error_vs_global_cpu" in x else "")
        bias = 100 * (float(np.mean(x["mean"])) / ref_mean - 1)
        lines.append(f"  {x['config']:9s} {x['spp']:5d} {x['seconds']:8.2f} {x['cpu_seconds']:8.2f} "
                     f"{x['load_average']:5.1f} {x['rmse']:9.5f} {bias:+10.2f}% {ratio:>34s}"
                     f"{'  (cached)' if x.get('cached') else ''}")
    return "\n".join(lines)


def plot(results, out):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing (pip install -r python/requirements-bench.txt): no plot")
        return
    scenes = [(n, r) for n, r in results["scenes"].items() if "rows" in r]
    if not scenes:
        return
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.5 * len(scenes), 4.2), squeeze=False)
    styles = {"grid": "o-", "global": "s-k", "march": "^--"}
    for ax, (name, r) in zip(axes[0], scenes):
        for config in dict.fromkeys(x["config"] for x in r["rows"]):
            pts = [x for x in r["rows"] if x["config"] == config]
            style = next(v for k, v in styles.items() if config.startswith(k))
            ax.plot([x["cpu_seconds"] for x in pts], [x["rmse"] for x in pts], style, label=config, ms=4)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render CPU seconds (2 threads)")
        ax.set_ylabel("RMSE against the converged reference")
        ax.set_title(f"{name}, {results['size']}^2, spp {results['spp']}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "volumes_error_vs_time.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

"""lancer's path integrator against Mitsuba 3 (scalar_rgb, llvm_ad_rgb) on the same scenes.

    .venv/bin/pip install -r python/requirements-bench.txt        # mitsuba 3.9, matplotlib
    apt-get install libllvm19                                      # for llvm_ad_rgb only
    LANCER_BUILD_DIR=build .venv/bin/python benchmarks/peers/mitsuba/bench.py \
        [--scenes cornell,whitted,spheres10k,envmap] [--spp 64] [--ref-spp 1024] [--repeat 3]

For each scene, each renderer renders the same camera, resolution, materials, lights and
max_depth (convert.py maps each lancer type to its Mitsuba counterpart) at equal spp:
  - render time: wall-clock seconds of the render alone (lancer: the report's render phase;
    Mitsuba: mi.render and the evaluation of its result; scene loading excluded; for
    llvm_ad_rgb a first render of the same spp and seed compiles the kernels, and the
    second, timed one reuses them, so JIT time is excluded), the best of --repeat runs;
    also the process CPU seconds of that run (less sensitive to other load on the machine);
  - RMSE against each renderer's own converged reference (--ref-spp, rendered in chunks of
    independent seeds; the reference's own noise, estimated from the spread of its chunks,
    is subtracted from the MSE), so that equal spp can be compared at equal error;
  - the relative difference of the two converged references' means (per channel), which
    must be within 1%.
Every render runs in its own subprocess (the Mitsuba variant is chosen at import, and
DRJIT_LIBLLVM_PATH must be set before it). Results: a table on stdout, and
out/peers/mitsuba/results.json + results.md. References are cached under
out/peers/mitsuba/cache/ by a hash of the scene, the renderer and the spp.
"""
import argparse
import hashlib
import json
import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(HERE))

LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


# --- workers (run in a subprocess) ---------------------------------------------------
def worker(args):
    import scenes
    scene, base = scenes.load(args.scene)
    settings = json.loads(args.settings)
    apply_settings(scene, settings)
    sampler = settings.get("sampler")  # None: each renderer's default (lancer zsobol, Mitsuba independent)
    out = {}
    if args.renderer == "lancer":
        if sampler:
            scene["film"]["sampler"] = sampler
        import lancer
        t0 = time.perf_counter()
        s = lancer.load(scene, base_dir=base)
        out["load_seconds"] = time.perf_counter() - t0
        s.render(spp=1, threads=args.threads)  # warm caches (page faults of the first frame)
        images, walls, cpus = [], [], []
        for k in range(args.chunks):
            if args.chunks > 1:
                scene["film"]["seed"] = 1000 + k
                s = lancer.load(scene, base_dir=base)
            for _ in range(args.repeat):
                c0 = cpu_seconds()
                img = s.render(spp=args.spp, threads=args.threads)
                # The render loop's own time (the Python binding polls the worker every
                # 50 ms, which would round short renders up).
                walls.append(img.report["phases_seconds"]["render"])
                cpus.append(cpu_seconds() - c0)
            images.append(np.asarray(img, np.float32))
            out["nonfinite_samples"] = img.report["nonfinite_samples"]
    else:
        if args.renderer == "llvm_ad_rgb":
            os.environ.setdefault("DRJIT_LIBLLVM_PATH", LLVM)
        import drjit as dr
        import mitsuba as mi
        from convert import to_mitsuba
        mi.set_variant(args.renderer)
        tmp = tempfile.mkdtemp(prefix="lancer-mitsuba-")
        t0 = time.perf_counter()
        description = to_mitsuba(scene, str(base), tmp)
        if sampler:
            description["sensor"]["sampler"]["type"] = sampler
        ms = mi.load_dict(description)
        out["load_seconds"] = time.perf_counter() - t0
        images, walls, cpus = [], [], []
        seed = int(scene["film"].get("seed", 0))
        for k in range(args.chunks):
            if args.chunks > 1:
                seed = 1000 + k
            # Warm-up: the same spp and seed, so that llvm's kernels are compiled and cached.
            if k == 0:
                warm = mi.render(ms, spp=args.spp, seed=seed)
                dr.eval(warm)
                dr.sync_thread()
            for _ in range(args.repeat):
                c0, t0 = cpu_seconds(), time.perf_counter()
                img = mi.render(ms, spp=args.spp, seed=seed)
                dr.eval(img)
                dr.sync_thread()
                walls.append(time.perf_counter() - t0)
                cpus.append(cpu_seconds() - c0)
            images.append(np.array(img, np.float32)[..., :3])
        # what it rendered: samplers that need a square or a prime square round spp up
        out["sample_count"] = int(ms.sensors()[0].sampler().sample_count())
    stack = np.stack(images)
    mean = stack.mean(0)
    np.save(args.output, mean)
    if args.chunks > 1:
        # the variance of the mean of the chunks, per pixel and channel
        np.save(str(args.output).replace(".npy", ".var.npy"), stack.var(0, ddof=1) / args.chunks)
    best = int(np.argmin(walls))
    out.update({"seconds": walls[best], "cpu_seconds": cpus[best], "all_seconds": walls})
    print(json.dumps(out))


def apply_settings(scene, settings):
    film = scene["film"]
    if "scale" in settings:
        film["width"] = max(1, round(film.get("width", 512) * settings["scale"]))
        film["height"] = max(1, round(film.get("height", 512) * settings["scale"]))
    film["aovs"] = []


# --- driver -------------------------------------------------------------------------
def run_worker(renderer, scene, spp, settings, output, chunks=1, repeat=1, threads=2):
    cmd = [sys.executable, __file__, "--worker", "--renderer", renderer, "--scene", scene, "--spp", str(spp),
           "--settings", json.dumps(settings), "--output", str(output), "--chunks", str(chunks),
           "--repeat", str(repeat), "--threads", str(threads)]
    env = dict(os.environ)
    build = pathlib.Path(env.get("LANCER_BUILD_DIR", REPO / "build")).resolve()
    env["PYTHONPATH"] = os.pathsep.join([str(build / "python"), str(HERE), env.get("PYTHONPATH", "")])
    if renderer == "llvm_ad_rgb":
        env.setdefault("DRJIT_LIBLLVM_PATH", LLVM)
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{renderer} {scene}: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode}")
    # the worker's result is its last JSON line (Mitsuba's warnings may end in a colour code
    # before it, on the same line)
    line = next(line for line in reversed(r.stdout.strip().splitlines()) if '{"' in line)
    return json.loads(line[line.index('{"'):])


def scene_hash(name, settings):
    import scenes
    scene, _ = scenes.load(name)
    apply_settings(scene, settings)
    text = json.dumps(scene, sort_keys=True) + (HERE / "convert.py").read_text()
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def reference(renderer, name, settings, ref_spp, chunk_spp, cache):
    key = f"{name}-{renderer}-{ref_spp}-{scene_hash(name, settings)}"
    path = cache / f"{key}.npy"
    if not path.exists():
        chunks = max(2, ref_spp // chunk_spp)
        print(f"  reference: {renderer} {name} {chunks} x {chunk_spp} spp ...", flush=True)
        run_worker(renderer, name, chunk_spp, settings, path, chunks=chunks)
    return np.load(path), np.load(str(path).replace(".npy", ".var.npy"))


def rmse(img, ref, ref_var):
    mse = float(np.mean((img.astype(np.float64) - ref) ** 2) - np.mean(ref_var))
    return float(np.sqrt(max(mse, 0.0)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("--renderer")
    ap.add_argument("--scene")
    ap.add_argument("--settings", default="{}")
    ap.add_argument("--output")
    ap.add_argument("--chunks", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scenes", default="cornell,whitted,whitted_box,spheres10k,envmap")
    ap.add_argument("--variants", default="scalar_rgb,llvm_ad_rgb")
    ap.add_argument("--lancer-samplers", default="zsobol,independent",
                    help="film.sampler of lancer's timed renders; the first is 'lancer' in the ratios")
    ap.add_argument("--mitsuba-samplers", default="independent,ldsampler,multijitter,orthogonal",
                    help="Mitsuba's samplers; each variant is compared at its best")
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--chunk-spp", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scale", type=float, default=1.0, help="film resolution factor (both renderers)")
    ap.add_argument("--out", default=str(REPO / "out" / "peers" / "mitsuba"))
    args = ap.parse_args()
    if args.worker:
        return worker(args)
    import scenes

    out = pathlib.Path(args.out)
    cache = out / "cache"
    cache.mkdir(parents=True, exist_ok=True)
    settings = {"scale": args.scale} if args.scale != 1.0 else {}
    variants = [v for v in args.variants.split(",") if v]
    results = []
    for name in args.scenes.split(","):
        print(f"{name}:", flush=True)
        try:
            scenes.load(name)
        except FileNotFoundError as e:
            print(f"  SKIPPED: {e}", flush=True)
            continue
        ref_l, var_l = reference("lancer", name, settings, args.ref_spp, args.chunk_spp, cache)
        ref_m, var_m = reference("scalar_rgb", name, settings, args.ref_spp, args.chunk_spp, cache)
        mean_l, mean_m = ref_l.reshape(-1, 3).mean(0), ref_m.reshape(-1, 3).mean(0)
        rel = (mean_l / mean_m - 1).tolist()
        row = {"scene": name, "width": ref_l.shape[1], "height": ref_l.shape[0], "spp": args.spp,
               "ref_spp": args.ref_spp, "converged_mean_lancer": mean_l.tolist(), "converged_mean_mitsuba": mean_m.tolist(),
               "converged_relative_difference": rel,
               "converged_rmse_between": rmse(ref_l, ref_m, var_l + var_m)}
        timings = {}
        runs = [("lancer", smp) for smp in args.lancer_samplers.split(",")] + \
               [(v, smp) for v in variants for smp in args.mitsuba_samplers.split(",")]
        for renderer, sampler in runs:
            key = f"{renderer}:{sampler}"
            path = cache / f"{name}-{renderer}-{sampler}-timed.npy"
            try:
                t = run_worker(renderer, name, args.spp, dict(settings, sampler=sampler), path, repeat=args.repeat)
            except RuntimeError as e:
                print(f"  {key}: failed: {e}")
                timings[key] = {"error": str(e)}
                continue
            img = np.load(path)
            ref, var = (ref_l, var_l) if renderer == "lancer" else (ref_m, var_m)
            t["rmse"] = rmse(img, ref, var)
            t["rmse_vs_other_reference"] = rmse(img, ref_m if renderer == "lancer" else ref_l,
                                                var_m if renderer == "lancer" else var_l)
            t["mean"] = img.reshape(-1, 3).mean(0).tolist()
            # time to equal error: seconds x MSE is constant for an unbiased estimator
            t["work"] = t["seconds"] * t["rmse"] ** 2
            t["cpu_work"] = t["cpu_seconds"] * t["rmse"] ** 2
            timings[key] = t
            count = f" ({t['sample_count']} spp)" if t.get("sample_count", args.spp) != args.spp else ""
            print(f"  {key:26s} {t['seconds']:8.3f} s  cpu {t['cpu_seconds']:8.3f} s  RMSE {t['rmse']:.5f}{count}", flush=True)
        row["renderers"] = timings
        lancer_key = f"lancer:{args.lancer_samplers.split(',')[0]}"
        lt = timings[lancer_key]
        row["lancer"] = lancer_key
        for v in variants:
            done = {k: t for k, t in timings.items() if k.startswith(v + ":") and "seconds" in t}
            if not done or "seconds" not in lt:
                continue
            best = min(done, key=lambda k: done[k]["work"])
            m = done[best]
            row[f"best_{v}"] = best
            row[f"speedup_vs_{v}"] = m["seconds"] / lt["seconds"]
            row[f"cpu_speedup_vs_{v}"] = m["cpu_seconds"] / lt["cpu_seconds"]
            row[f"efficiency_vs_{v}"] = m["work"] / lt["work"]
            row[f"cpu_efficiency_vs_{v}"] = m["cpu_work"] / lt["cpu_work"]
            independent = done.get(f"{v}:independent")
            if independent:
                row[f"efficiency_vs_{v}_independent"] = independent["work"] / lt["work"]
        print(f"  converged means: lancer {np.round(mean_l, 5)}, mitsuba {np.round(mean_m, 5)}, "
              f"relative difference {np.round(rel, 4)}", flush=True)
        results.append(row)
    (out / "results.json").write_text(json.dumps(results, indent=2))
    (out / "results.md").write_text(markdown(results, variants))
    print(markdown(results, variants))


def markdown(results, variants):
    """One row per renderer and sampler; 'at equal error' is the other's time x MSE over
    lancer's (its first sampler): how many times longer it takes to reach lancer's error.
    Each variant's best sampler is in bold."""
    lines = ["| scene | size | renderer:sampler | time (s) | CPU (s) | RMSE | lancer at equal error (wall; CPU) | converged mean diff |",
             "| --- | --- | --- | ---: | ---: | ---: | --- | --- |"]
    for r in results:
        diff = ", ".join(f"{100 * d:+.2f}%" for d in r["converged_relative_difference"])
        lt = r["renderers"][r["lancer"]]
        best = {r.get(f"best_{v}") for v in variants}
        for name, t in r["renderers"].items():
            if "seconds" not in t:
                lines.append(f"| {r['scene']} | | {name} | failed | | | | |")
                continue
            eff = "" if name == r["lancer"] or "work" not in lt else \
                f"{t['work'] / lt['work']:.2f}x; {t['cpu_work'] / lt['cpu_work']:.2f}x"
            label = f"**{name}**" if name in best else name
            count = f" ({t['sample_count']} spp)" if t.get("sample_count", r["spp"]) != r["spp"] else ""
            lines.append(f"| {r['scene']} | {r['width']}x{r['height']} | {label}{count} | {t['seconds']:.3f} | "
                         f"{t['cpu_seconds']:.3f} | {t['rmse']:.5f} | {eff} | {diff if name == r['lancer'] else ''} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()

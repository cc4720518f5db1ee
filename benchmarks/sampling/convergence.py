"""Error against samples and against time for each film.sampler, on scenes of scenes/.

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python benchmarks/sampling/convergence.py \
        [--scenes cornell,whitted] [--size 128] [--max-spp 256] [--plot docs/images/sampler_convergence.png]

For each scene: a converged reference (`independent`, 8 chunks of 512 spp with independent
seeds; its own noise, from the spread of the chunks, is subtracted from every MSE), then
renders at spp = 1, 2, 4 ... --max-spp with each sampler and 3 seeds. It prints the RMSE,
the render time (the report's render phase, best of the 3) and the slope of log RMSE
against log spp over the upper half of the range, and draws RMSE against spp and against
time (needs matplotlib, python/requirements-bench.txt). The reference is cached in
out/sampling/. No figure here is asserted: the sampler tests are tests/cpp/test_samplers.cpp.
"""
import argparse
import pathlib
import sys

import numpy as np

import lancer

REPO = pathlib.Path(__file__).resolve().parents[2]
SAMPLERS = ["independent", "stratified", "zsobol"]
SCENES = {"cornell": "scenes/cornell.json", "whitted": "benchmarks/peers/mitsuba/whitted_path.json"}


def load(scene, size, extra):
    base = [f"film.width={size}", f"film.height={size * 3 // 4 if 'whitted' in scene else size}",
            "integrator.type=path", "film.aovs=[]", "film.filter=box"]
    return lancer.load(str(REPO / SCENES[scene]), overrides=base + extra)


def reference(scene, size, cache):
    path = cache / f"{scene}-{size}.npz"
    if not path.exists():
        chunks = [np.asarray(load(scene, size, ["film.sampler=independent", f"film.seed={100 + k}"]).render(
            spp=512, threads=2), np.float64)[..., :3] for k in range(8)]
        stack = np.stack(chunks)
        np.savez(path, mean=stack.mean(0), var=stack.var(0, ddof=1) / len(chunks))
    data = np.load(path)
    return data["mean"], float(np.mean(data["var"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", default="cornell,whitted")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--max-spp", type=int, default=256)
    ap.add_argument("--plot", default="")
    args = ap.parse_args()
    cache = REPO / "out" / "sampling"
    cache.mkdir(parents=True, exist_ok=True)
    spps = [1 << k for k in range(args.max_spp.bit_length()) if (1 << k) <= args.max_spp]
    results = {}
    for scene in args.scenes.split(","):
        ref, ref_var = reference(scene, args.size, cache)
        print(f"{scene} ({args.size} px wide; reference noise RMSE {np.sqrt(ref_var):.5f})")
        print(f"  {'sampler':12s} " + " ".join(f"{s:>9d}" for s in spps) + "   slope   t*MSE vs independent")
        for sampler in SAMPLERS:
            errors, times = [], []
            for spp in spps:
                mses, secs = [], []
                for seed in range(3):
                    img = load(scene, args.size, [f"film.sampler={sampler}", f"film.seed={seed}"]).render(spp=spp, threads=2)
                    mses.append(np.mean((np.asarray(img, np.float64)[..., :3] - ref) ** 2) - ref_var)
                    secs.append(img.report["phases_seconds"]["render"])
                errors.append(float(np.sqrt(max(np.mean(mses), 1e-12))))
                times.append(min(secs))
            half = len(spps) // 2
            slope = np.polyfit(np.log(spps[half:]), np.log(errors[half:]), 1)[0]
            results[(scene, sampler)] = (errors, times, slope)
            work = times[-1] * errors[-1] ** 2
            base = results[(scene, "independent")]
            gain = (base[1][-1] * base[0][-1] ** 2) / work
            print(f"  {sampler:12s} " + " ".join(f"{e:9.5f}" for e in errors) + f"   {slope:5.2f}   {gain:5.2f}x")
            print(f"  {'  seconds':12s} " + " ".join(f"{t:9.3f}" for t in times))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        scenes = args.scenes.split(",")
        fig, axes = plt.subplots(2, len(scenes), figsize=(5 * len(scenes), 8), squeeze=False)
        for j, scene in enumerate(scenes):
            for sampler in SAMPLERS:
                errors, times, slope = results[(scene, sampler)]
                axes[0][j].loglog(spps, errors, "o-", label=f"{sampler} (slope {slope:.2f})")
                axes[1][j].loglog(times, errors, "o-", label=sampler)
            axes[0][j].set_title(f"{scene}, {args.size} px wide: RMSE against spp")
            axes[0][j].set_xlabel("samples per pixel")
            axes[1][j].set_title(f"{scene}: RMSE against render time (2 threads)")
            axes[1][j].set_xlabel("seconds")
            for ax in (axes[0][j], axes[1][j]):
                ax.set_ylabel("RMSE")
                ax.grid(True, which="both", alpha=0.3)
                ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=90)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    sys.exit(main())

"""Batch rendering on Dask (docs/batch.md): frames per minute on one and two local workers,
each rendering with one thread; the Dask path's overhead against a plain loop; the time to
resume after the batch is killed.

    LANCER_BUILD_DIR=build .venv/bin/python benchmarks/batch/bench.py [--frames 16] [--spp 64] [--repeat 3]

Fixed: scenes/turntable.json (240 x 160, whitted, a 7k-triangle mesh and an image texture),
film.spp as given, frames 0..N-1, one render thread per task, a LocalCluster of worker
processes with one Dask thread each. Times are wall times of whole runs, cluster start-up
included (it is part of what a user waits for); the table also gives the per-frame rate.
Prints a table and, last, one JSON line. Run it on a quiet machine.
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BUILD = os.path.abspath(os.environ.get("LANCER_BUILD_DIR", os.path.join(REPO, "build")))
sys.path.insert(0, os.path.join(BUILD, "python"))

import lancer  # noqa: E402
import lancer.batch  # noqa: E402

SCENE = os.path.join(REPO, "scenes", "turntable.json")


def plain_loop(frames, overrides, out):
    """The same frames in this process, one after the other: what Dask's path is against."""
    os.makedirs(out, exist_ok=True)
    start = time.perf_counter()
    for f in frames:
        scene = lancer.load(SCENE, overrides=overrides + [f"frame={f}"])
        scene.render(threads=1)
        scene.write(os.path.join(out, f"turntable.{f:04d}.exr"))
    return time.perf_counter() - start


def batch(frames, overrides, out, workers):
    start = time.perf_counter()
    report = lancer.batch.render(SCENE, out=out, frames=frames, workers=workers, overrides=overrides,
                                 progress=False)
    assert not report["failed"], report["failed"]
    return time.perf_counter() - start, report


def resume_after_kill(frames, overrides, out):
    """Kills a running `python -m lancer.batch` (client, scheduler and workers: its whole
    process group) once a third of the frames landed, then reruns it: the rerun's wall time,
    and how many frames it rendered."""
    env = dict(os.environ, PYTHONPATH=os.path.join(BUILD, "python"))
    args = [sys.executable, "-m", "lancer.batch", SCENE, "-o", out, "--frames", f"0-{len(frames) - 1}",
            "--workers", "2", "--no-progress"] + sum((["--set", o] for o in overrides), [])
    run = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           start_new_session=True)
    manifest = os.path.join(out, "manifest.json")
    while run.poll() is None:
        time.sleep(0.05)
        try:
            with open(manifest) as f:
                if len(json.load(f)["outputs"]) >= len(frames) // 3:
                    break
        except (OSError, ValueError):
            pass
    os.killpg(run.pid, signal.SIGKILL)
    run.wait()
    with open(manifest) as f:
        landed = len(json.load(f)["outputs"])
    start = time.perf_counter()
    report = lancer.batch.render(SCENE, out=out, frames=frames, workers=2, overrides=overrides, progress=False)
    seconds = time.perf_counter() - start
    rendered = sum(1 for f in report["frames"] if f["status"] == "rendered")
    return seconds, landed, rendered


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=16)
    parser.add_argument("--spp", type=int, default=64)
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the medians are reported")
    args = parser.parse_args()
    frames = list(range(args.frames))
    overrides = [f"film.spp={args.spp}"]
    tmp = tempfile.mkdtemp(prefix="lancer-bench-batch-")
    runs = {"loop": [], "one": [], "two": []}
    try:
        for r in range(args.repeat):  # interleaved, so that a slow spell of the machine hits all three
            runs["loop"].append((plain_loop(frames, overrides, os.path.join(tmp, f"loop{r}")), None))
            runs["one"].append(batch(frames, overrides, os.path.join(tmp, f"one{r}"), 1))
            runs["two"].append(batch(frames, overrides, os.path.join(tmp, f"two{r}"), 2))
        resume_s, landed, rerendered = resume_after_kill(frames, overrides, os.path.join(tmp, "resume"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    median = {k: sorted(v, key=lambda run: run[0])[len(v) // 2] for k, v in runs.items()}
    loop_s, (one_s, one), (two_s, two) = median["loop"][0], median["one"], median["two"]
    print("wall seconds of each run: " + "; ".join(f"{k} " + ", ".join(f"{t:.2f}" for t, _ in v)
                                                   for k, v in runs.items()))
    per_frame = loop_s / len(frames)
    fpm = {"loop": 60 * len(frames) / loop_s, "one": 60 * len(frames) / one_s, "two": 60 * len(frames) / two_s}
    task_s = {n: sum(f["seconds"] for f in r["frames"]) / len(frames) for n, r in (("one", one), ("two", two))}
    print(f"scene: turntable, {len(frames)} frames, {args.spp} spp, one render thread per task; "
          f"medians of {args.repeat} runs")
    print(f"{'run':34} {'wall s':>8} {'frames/min':>11} {'task s/frame':>13}")
    print(f"{'plain loop (one process)':34} {loop_s:8.2f} {fpm['loop']:11.1f} {per_frame:13.3f}")
    print(f"{'lancer.batch, 1 worker':34} {one_s:8.2f} {fpm['one']:11.1f} {task_s['one']:13.3f}")
    print(f"{'lancer.batch, 2 workers':34} {two_s:8.2f} {fpm['two']:11.1f} {task_s['two']:13.3f}")
    # Without the cluster's start-up (about a second, once per batch, however long it runs):
    # the rate a long batch settles at.
    steady = {n: 60 * len(frames) / (r["wall_seconds"] - r["cluster_seconds"]) for n, r in (("one", one), ("two", two))}
    print(f"2 workers / 1 worker (frames per minute): {fpm['two'] / fpm['one']:.2f} with the cluster's start-up, "
          f"{steady['two'] / steady['one']:.2f} without it ({one['cluster_seconds']:.2f} s and "
          f"{two['cluster_seconds']:.2f} s)  (target 1.8)")
    print(f"Dask path, 1 worker / plain loop (wall time): {one_s / loop_s:.2f}")
    print(f"resume after a kill: {landed} frames had landed; the rerun rendered {rerendered} in {resume_s:.2f} s "
          f"({resume_s - rerendered * per_frame / 2:.2f} s beyond their render time on 2 workers)")
    print(json.dumps({"frames": len(frames), "spp": args.spp, "repeat": args.repeat, "loop_seconds": loop_s, "one_worker_seconds": one_s,
                      "two_worker_seconds": two_s, "speedup_two_over_one": fpm["two"] / fpm["one"],
                      "speedup_two_over_one_without_startup": steady["two"] / steady["one"],
                      "dask_overhead_ratio": one_s / loop_s, "resume_seconds": resume_s,
                      "resume_landed": landed, "resume_rendered": rerendered}))


if __name__ == "__main__":
    main()

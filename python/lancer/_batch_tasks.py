"""What a Dask worker runs for lancer.batch: one frame or one tile of a frame.

The functions here are imported by name on the workers (the task graph holds references,
not code). A worker keeps what it read for the next task: the lancer module, its plugins,
and the process's asset cache (core/plugin/asset_cache.h) with every mesh, texture and
OpenVDB grid already parsed, so frame after frame of one shot reads each file once.
"""
import hashlib
import os
import time

import lancer


def scene_payload(payload):
    """The scene of a batch as a task of its own: it reaches each worker once, keyed by its
    content hash, and a worker that joins later (or replaces one that died) fetches it
    again from the scheduler, which can always recompute it."""
    return payload


def load(payload, frame, extra_overrides=()):
    """The scene of `payload` at `frame` (kinds: "json" text, "function" pickled)."""
    overrides = list(payload["overrides"]) + list(extra_overrides)
    if payload["kind"] == "function":
        import cloudpickle
        make = cloudpickle.loads(payload["function"])
        scene = make(frame)
        return lancer.load(scene, base_dir=payload["base_dir"], overrides=overrides + [f"frame={frame}"])
    return lancer.Scene(lancer._lancer.load_json(payload["text"], payload["name"], payload["base_dir"],
                                                 overrides + [f"frame={frame}"], 0))


def film_size(payload, frame):
    """(width, height) of the frame's film: the tiled render's probe (it also fills this
    worker's asset cache for the tiles that follow)."""
    scene = load(payload, frame)
    return scene.width, scene.height


def sha256_of(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def render_job(payload, job, out_dir, threads):
    """Renders one job (a frame, or a tile of one: job["crop"]) into out_dir/job["output"]
    and its report beside it; both are written to temporary names and renamed, so a reader
    never sees half of either. Returns the job's record for the batch report. A scene error
    (LancerError) is returned, not raised: it would fail the same way on any worker, so it is
    reported once and not retried; anything else raises, and Dask retries it elsewhere."""
    start = time.perf_counter()
    record = {"key": job["key"], "output": job["output"], "frame": job["frame"], "tile": job.get("tile"),
              "worker_pid": os.getpid()}
    extra = [f"film.crop={list(job['crop'])}"] if job.get("crop") else []
    counts_before = lancer._lancer.asset_counts()
    try:
        scene = load(payload, job["frame"], extra)
        image = scene.render(threads=threads)
        path = os.path.join(out_dir, job["output"])
        scene.write(path)
    except lancer.LancerError as e:
        record.update(status="failed", error=str(e), seconds=time.perf_counter() - start)
        return record
    report = image.report
    counts = lancer._lancer.asset_counts()
    record.update(
        status="rendered",
        sha256=sha256_of(path),
        bytes=os.path.getsize(path),
        seconds=time.perf_counter() - start,
        render_seconds=report["phases_seconds"].get("render", 0.0),
        rays=report["rays"]["total"],
        nonfinite_samples=report["nonfinite_samples"],
        effects=[e["name"] for e in report["effects"] if e["runs"]],
        assets_read=sum(c["loads"] - counts_before.get(k, {}).get("loads", 0) for k, c in counts.items()),
        assets_reused=sum(c["reuses"] - counts_before.get(k, {}).get("reuses", 0) for k, c in counts.items()),
    )
    return record

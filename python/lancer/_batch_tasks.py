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
    overrides = list(payload["overrides"]) + list(extra_overrides) + [f"frame={frame}"]
    if payload["kind"] == "function":
        import cloudpickle
        make = cloudpickle.loads(payload["function"])
        return lancer.load(make(frame), base_dir=payload["base_dir"], overrides=overrides,
                           max_memory=payload["max_memory"])
    return lancer.Scene(lancer._lancer.load_json(payload["text"], payload["name"], payload["base_dir"], overrides,
                                                 lancer._memory_limit(payload["max_memory"])))


def file_identities(paths):
    """[path, size, mtime_ns] of each file: what a rerun compares before it skips a frame."""
    out = []
    for path in paths:
        try:
            st = os.stat(path)
            out.append([path, st.st_size, st.st_mtime_ns])
        except OSError:
            out.append([path, None, None])
    return out


def film_size(payload, frame):
    """The frame's film and scene hash, for a tiled render: {"width", "height",
    "scene_hash"}, or {"error"} for a scene error (the frame then fails once, as a whole).
    It also fills this worker's asset cache for the tiles that follow."""
    try:
        scene = load(payload, frame)
    except lancer.LancerError as e:
        return {"error": str(e)}
    return {"width": scene.width, "height": scene.height, "scene_hash": scene.info()["scene_hash"]}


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
    (LancerError while loading or rendering) is returned, not raised: it would fail the same
    way on any worker, so it is reported once and not retried. Anything else raises (a full
    disk while writing, an error of this code), and Dask runs the task once more."""
    start = time.perf_counter()
    record = {"key": job["key"], "output": job["output"], "frame": job["frame"], "tile": job.get("tile"),
              "worker_pid": os.getpid()}
    extra = [f"film.crop={list(job['crop'])}"] if job.get("crop") else []
    counts_before = lancer._lancer.asset_counts()
    try:
        scene = load(payload, job["frame"], extra)
        image = scene.render(threads=threads)
    except lancer.LancerError as e:
        record.update(status="failed", error=str(e), seconds=time.perf_counter() - start)
        return record
    path = os.path.join(out_dir, job["output"])
    try:
        scene.write(path)
    except lancer.LancerError as e:  # the output, not the scene: worth another attempt
        raise OSError(str(e)) from None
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
        inputs=file_identities(scene.input_files),
        assets_read=sum(c["loads"] - counts_before.get(k, {}).get("loads", 0) for k, c in counts.items()),
        assets_reused=sum(c["reuses"] - counts_before.get(k, {}).get("reuses", 0) for k, c in counts.items()),
    )
    return record

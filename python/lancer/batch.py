"""Batch rendering on Dask: the frames of an animated scene, or the tiles of one large
image, each one task; fault tolerant and resumable. docs/batch.md is the user's guide.

    import lancer.batch
    result = lancer.batch.render("scenes/turntable.json", out="out/shot", frames=range(8),
                                 workers=2, overrides=["film.spp=4"])
    result["failed"]       # [] when every frame landed
    # tiles of one image, merged into out/big/big.0000.exr:
    lancer.batch.render("scenes/cornell.json", out="out/big", tiles=(4, 4))

    python -m lancer.batch SCENE --frames 0-7 --workers 2 -o DIR [--tiles 4x4]
                          [--scheduler ADDRESS] [--set KEY=VALUE ...]   (also `lancer batch`)

- The cluster: a LocalCluster of `workers` processes on this machine (one thread each,
  rendering with `threads` threads), or any running scheduler (`scheduler="tcp://..."`)
  whose workers were started with `dask worker ADDRESS` and can import lancer.
- The scene (a JSON file, a dict, or a function frame -> dict) is one task keyed by its
  content hash: it goes to the scheduler once and to each worker once, not with every task.
  Paths in it resolve on the workers, against the scene file's folder (a farm shares it).
- Outputs: DIR/NAME.FFFF.exr (every AOV) and DIR/NAME.FFFF.report.json, each written to a
  temporary name and renamed; DIR/manifest.json records each finished output's SHA-256.
  A rerun skips every output whose file still matches the manifest for the same job (same
  scene content, overrides, frame and tile), and renders the rest.
- Faults: a task whose worker dies is retried on another (distributed.scheduler.allowed-
  failures, default here 3); a task that killed that many workers fails with KilledWorker.
  A frame that fails with a scene error (LancerError) is reported once and not retried;
  the other frames finish. The exit status (CLI) is 1 when any job failed.
- DIR/batch_report.json and DIR/batch_report.md: time, rays and effects per frame, the
  wall time and frames per minute.
"""
import argparse
import hashlib
import json
import math
import os
import sys
import time

import numpy as np

import lancer
from . import _batch_tasks

MANIFEST = "manifest.json"
TILES_DIR = ".tiles"
DEFAULT_ALLOWED_FAILURES = 3


class BatchError(lancer.LancerError):
    """A batch that cannot start (a bad argument, an unreadable scene)."""


# ---------------------------------------------------------------------------- the scene


def _scene_payload(scene, base_dir, overrides, max_memory):
    """(payload, display name, content hash): what the workers need to load the scene. The
    hash covers the scene's content, its folder, the overrides, the memory limit and
    lancer's version; the files the scene reads are checked per output (the manifest)."""
    overrides = [str(o) for o in overrides]
    if callable(scene):
        import cloudpickle
        import marshal
        function = cloudpickle.dumps(scene)
        payload = {"kind": "function", "function": function, "name": getattr(scene, "__name__", "scene"),
                   "base_dir": os.path.abspath(base_dir or os.getcwd()), "overrides": overrides}
        # cloudpickle names a function of an importable module instead of copying it: its
        # code goes into the hash too, so that an edited function renders again.
        code = getattr(scene, "__code__", None)
        content = function + (marshal.dumps(code) if code is not None else b"")
    elif isinstance(scene, dict):
        text, found = lancer._dict_to_json(scene, "<dict>")
        if found:
            path, token = found[0]
            raise BatchError(f"<dict>: {path}: expected a finite number, got {token}")
        payload = {"kind": "json", "text": text, "name": "<dict>",
                   "base_dir": os.path.abspath(base_dir or os.getcwd()), "overrides": overrides}
        content = text.encode()
    else:
        path = os.fspath(scene)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise BatchError(f"{path}: cannot open scene file: {e.strerror}") from None
        payload = {"kind": "json", "text": data.decode("utf-8", errors="replace"), "name": path,
                   "base_dir": os.path.dirname(os.path.abspath(path)), "overrides": overrides}
        content = data
    payload["max_memory"] = max_memory
    digest = hashlib.sha256()
    for part in (content, payload["base_dir"].encode(), json.dumps(overrides).encode(), str(max_memory).encode(),
                 lancer.__version__.encode()):
        digest.update(hashlib.sha256(part).digest())
    return payload, payload["name"], digest.hexdigest()


def _stem(payload):
    if payload["kind"] == "json" and payload["name"] != "<dict>":
        return os.path.splitext(os.path.basename(payload["name"]))[0]
    return payload["name"].strip("<>") or "scene"


def parse_frames(text):
    """ "0-7", "3", "0,2,5", "0-10:2" -> a list of frames."""
    frames = []
    for part in str(text).split(","):
        part = part.strip()
        step = 1
        if ":" in part:
            part, step_text = part.split(":", 1)
            step = int(step_text)
        if "-" in part[1:]:
            a, b = part.split("-", 1)
            frames.extend(range(int(a), int(b) + 1, step))
        else:
            frames.append(int(part))
    if not frames or any(f < 0 for f in frames) or step < 1:
        raise ValueError(text)
    return frames


def parse_tiles(text):
    """ "4x4" -> (4, 4)."""
    nx, ny = (int(v) for v in str(text).lower().split("x"))
    if nx < 1 or ny < 1:
        raise ValueError(text)
    return nx, ny


def tile_windows(width, height, nx, ny):
    """The crops [x0, y0, x1, y1) of nx x ny tiles, row by row; their edges at round(i W / nx)."""
    xs = [round(i * width / nx) for i in range(nx + 1)]
    ys = [round(j * height / ny) for j in range(ny + 1)]
    return [(xs[i], ys[j], xs[i + 1], ys[j + 1]) for j in range(ny) for i in range(nx)
            if xs[i + 1] > xs[i] and ys[j + 1] > ys[j]]


# ------------------------------------------------------------------- manifest and files


def _read_manifest(out):
    try:
        with open(os.path.join(out, MANIFEST)) as f:
            manifest = json.load(f)
        if isinstance(manifest, dict) and isinstance(manifest.get("outputs"), dict):
            return manifest
    except (OSError, ValueError):
        pass
    return {"version": 1, "outputs": {}}


def _write_text_atomic(path, text):
    tmp = f"{os.path.dirname(path) or '.'}/.{os.path.basename(path)}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _write_json_atomic(path, data):
    _write_text_atomic(path, json.dumps(data, indent=1) + "\n")


def _finished(out, manifest, output, key):
    """True when output is in the manifest for this job, its file still matches, and every
    file its scene read (mesh, texture, grid) still has the size and date it had then."""
    entry = manifest["outputs"].get(output)
    path = os.path.join(out, output)
    if not entry or entry.get("key") != key or not os.path.isfile(path):
        return False
    inputs = entry.get("inputs", [])
    if _batch_tasks.file_identities([i[0] for i in inputs]) != inputs:
        return False
    return os.path.getsize(path) == entry.get("bytes") and _batch_tasks.sha256_of(path) == entry.get("sha256")


def _job_key(scene_hash, frame, crop):
    return hashlib.sha256(f"{scene_hash}|{frame}|{crop}".encode()).hexdigest()[:32]


def _merge_tiles(out, output, tile_records, width, height, scene_hash):
    """Merges the tiles' EXRs (each the full film, its crop rendered) into out/output, and
    their reports into its report; returns the merged file's record."""
    merged, names, attributes = None, None, None
    for record in tile_records:
        data, tile_names, tile_attributes = lancer._lancer.read_exr(os.path.join(out, record["output"]))
        if merged is None:
            merged = np.zeros((height, width, len(tile_names)), np.float32)
            names = tile_names
            attributes = {k: v for k, v in tile_attributes.items() if k.startswith("lancer:")}
        x0, y0, x1, y1 = record["crop"]
        merged[y0:y1, x0:x1] = data[y0:y1, x0:x1]
    attributes["lancer:scene_hash"] = scene_hash  # the uncropped scene's, not a tile's
    attributes["lancer:tiles"] = len(tile_records)
    path = os.path.join(out, output)
    lancer._lancer.write_exr(merged, names, attributes, path)
    tiles = []
    for record in tile_records:
        with open(os.path.join(out, record["output"][:-4] + ".report.json")) as f:
            tiles.append(json.load(f))
    _write_json_atomic(os.path.join(out, output[:-4] + ".report.json"), {
        "scene_hash": scene_hash, "tiles": len(tiles), "crops": [r["crop"] for r in tile_records],
        "rays": {"total": sum(t["rays"]["total"] for t in tiles)},
        "nonfinite_samples": sum(t["nonfinite_samples"] for t in tiles),
        "render_seconds": sum(t["phases_seconds"]["render"] for t in tiles), "tile_reports": tiles})
    return {"sha256": _batch_tasks.sha256_of(path), "bytes": os.path.getsize(path)}


# ----------------------------------------------------------------------------- the run


def _progress_bar(total, enabled):
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit="job", desc="lancer batch", file=sys.stderr, dynamic_ncols=True)


def render(scene, out, frames=None, tiles=None, workers=2, threads=1, scheduler=None, overrides=(),
           base_dir=None, allowed_failures=DEFAULT_ALLOWED_FAILURES, progress=True, log=None, max_memory=None):
    """Renders `frames` of `scene` (a JSON path, a dict, or a function frame -> dict) into
    the folder `out`, each frame (or each of its tiles=(nx, ny)) one Dask task. frames:
    an iterable of frames, default the scene's animation.frames (or its frame). workers:
    processes of a LocalCluster, used when scheduler (an address) is None. threads: the
    render threads of each task. max_memory: what each frame's scene may take ("8G"), as
    lancer.load's. allowed_failures: worker deaths a task may cause (the client's Dask
    config, which a local cluster's scheduler reads; an external scheduler reads its own:
    DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES). Returns the batch report as a dict; it
    is also written to out/batch_report.json and .md."""
    try:
        from dask import config as dask_config
        from distributed import Client, LocalCluster, as_completed
        from distributed.scheduler import KilledWorker
    except ImportError:
        raise BatchError("batch rendering needs Dask: pip install distributed tqdm "
                         "(or pip install lancer, which brings them)") from None

    wall_start = time.perf_counter()
    say = log or (lambda line: None)
    lancer._memory_limit(max_memory)  # a bad size fails here, once
    payload, name, scene_hash = _scene_payload(scene, base_dir, overrides, max_memory)
    if frames is None:
        if payload["kind"] != "json":
            raise BatchError("render: frames: a scene function needs its frames")
        first, last = lancer._lancer.animation_frames(payload["text"], payload["name"], payload["overrides"])
        frames = range(first, last + 1)
    frames = [int(f) for f in frames]
    if not frames or any(f < 0 for f in frames):
        raise BatchError(f"render: frames: expected non-negative frames, got {frames!r}")
    if tiles is not None:
        tiles = parse_tiles(f"{tiles[0]}x{tiles[1]}") if not isinstance(tiles, str) else parse_tiles(tiles)
    os.makedirs(out, exist_ok=True)
    if tiles:
        os.makedirs(os.path.join(out, TILES_DIR), exist_ok=True)
    stem = _stem(payload)
    manifest = _read_manifest(out)

    cluster = None
    # worker-saturation 1.0: a worker holds only the tasks it runs (one per thread), none
    # queued behind them, so that a worker's death counts against its running task alone
    # (the scheduler counts a death against every task assigned to that worker).
    with dask_config.set({"distributed.scheduler.allowed-failures": int(allowed_failures),
                          "distributed.scheduler.worker-saturation": 1.0}):
        cluster_start = time.perf_counter()
        if scheduler is None:
            # The workers import lancer from where this process did.
            package_parent = os.path.dirname(os.path.dirname(os.path.abspath(lancer.__file__)))
            path = os.environ.get("PYTHONPATH", "")
            if package_parent not in path.split(os.pathsep):
                os.environ["PYTHONPATH"] = package_parent + (os.pathsep + path if path else "")
            # The asset cache of each worker: a share of a quarter of the memory, unless given.
            os.environ.setdefault("LANCER_ASSET_CACHE",
                                  str(lancer._lancer.default_memory_limit() // 4 // max(1, int(workers))))
            cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=40)
            client = Client(cluster)
        else:
            client = Client(scheduler)
        cluster_seconds = time.perf_counter() - cluster_start
        try:
            report = _run(client, payload, name, scene_hash, stem, frames, tiles, out, manifest, threads,
                          progress, say, as_completed, KilledWorker)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    report["wall_seconds"] = time.perf_counter() - wall_start
    report["cluster_seconds"] = cluster_seconds  # starting (or joining) the cluster, in wall_seconds
    done = [f for f in report["frames"] if f["status"] in ("rendered", "skipped")]
    report["frames_per_minute"] = 60 * len(done) / report["wall_seconds"] if report["wall_seconds"] > 0 else 0
    _write_reports(out, report)
    return report


def _run(client, payload, name, scene_hash, stem, frames, tiles, out, manifest, threads, progress, say,
         as_completed, KilledWorker):
    scene_future = client.submit(_batch_tasks.scene_payload, payload, key=f"lancer-scene-{scene_hash}", pure=False)
    # On every worker before the renders start, so that no worker is preferred for holding it.
    client.replicate([scene_future])
    frame_output = {f: f"{stem}.{f:04d}.exr" for f in frames}
    records = {}  # output -> record (frames, and tiles while they merge)
    jobs = []
    for f in frames:
        key = _job_key(scene_hash, f, tiles)
        if _finished(out, manifest, frame_output[f], key):
            records[frame_output[f]] = {"output": frame_output[f], "frame": f, "tile": None, "status": "skipped",
                                        "key": key}
            if tiles:  # tiles a run merged but had no time to remove
                _remove_files(os.path.join(out, TILES_DIR), _glob_literal(f"{stem}.{f:04d}.tile") + "*")
            continue
        jobs.append((f, key))
    skipped = len(records)
    if skipped:
        say(f"{skipped} of {len(frames)} frames already finished: skipped")

    tile_jobs = {}  # frame -> list of its tile jobs
    pending = []
    failed_frames = set()
    if tiles:
        probes = [client.submit(_batch_tasks.film_size, scene_future, f, pure=False, retries=1) for f, _ in jobs]
        for (f, frame_key), probe in zip(jobs, probes):
            try:
                film = probe.result()
            except Exception as e:  # KilledWorker, or a fault of this code: the frame fails, the rest go on
                film = {"error": f"{type(e).__name__}: {e}"}
            probe.release()
            if "error" in film:
                records[frame_output[f]] = {"output": frame_output[f], "frame": f, "tile": None, "status": "failed",
                                            "error": film["error"]}
                say(f"frame {f}: {film['error']}")
                failed_frames.add(f)
                continue
            width, height = film["width"], film["height"]
            windows = tile_windows(width, height, *tiles)
            tile_jobs[f] = {"key": frame_key, "size": (width, height), "scene_hash": film["scene_hash"], "tiles": []}
            for i, crop in enumerate(windows):
                output = f"{TILES_DIR}/{stem}.{f:04d}.tile{i:03d}.exr"
                job = {"key": _job_key(scene_hash, f, crop), "output": output, "frame": f, "tile": i, "crop": crop}
                tile_jobs[f]["tiles"].append(job)
                if _finished(out, manifest, output, job["key"]):
                    records[output] = dict(job, status="skipped")
                else:
                    pending.append(job)
    else:
        pending = [{"key": key, "output": frame_output[f], "frame": f, "tile": None, "crop": None} for f, key in jobs]

    bar = _progress_bar(len(pending), progress)
    # retries=1: a task that raised (a full disk, not a scene error, which is returned) runs
    # once more; a worker's death is counted apart, by allowed-failures.
    futures = {client.submit(_batch_tasks.render_job, scene_future, job, os.path.abspath(out), int(threads),
                             key=f"lancer-render-{job['key']}-{int(time.time() * 1e6)}", pure=False, retries=1): job
               for job in pending}
    # A finished task's result is released at once: Dask recomputes a lost result that a
    # client still holds, so a worker dying later would otherwise render that frame again.
    for future in as_completed(list(futures)):
        job = futures.pop(future)
        try:
            record = future.result()
        except KilledWorker:
            record = dict(job, status="failed",
                          error="its worker died on each of the allowed attempts (KilledWorker); not retried further")
        except Exception as e:  # a worker-side bug: the batch goes on, the job is reported
            record = dict(job, status="failed", error=f"{type(e).__name__}: {e}")
        future.release()
        record["crop"] = job.get("crop")
        records[job["output"]] = record
        if record["status"] == "rendered":
            manifest["outputs"][job["output"]] = {"key": job["key"], "sha256": record["sha256"],
                                                   "bytes": record["bytes"], "inputs": record["inputs"]}
            _write_json_atomic(os.path.join(out, MANIFEST), manifest)
        else:
            # An output of another job (an earlier scene) would pass for this job's frame.
            entry = manifest["outputs"].get(job["output"])
            if entry and entry.get("key") != job["key"]:
                _remove_files(out, _glob_literal(job["output"][:-4] + ".") + "*")
                del manifest["outputs"][job["output"]]
                _write_json_atomic(os.path.join(out, MANIFEST), manifest)
            if job["frame"] not in failed_frames:  # a frame's error once, not once per tile
                say(f"frame {job['frame']}: {record['error']}")
            failed_frames.add(job["frame"])
        if bar:
            bar.update(1)
    if bar:
        bar.close()

    # Tiles: a frame whose tiles all landed is merged; then its tiles go.
    for f, info in tile_jobs.items():
        tile_records = [records[t["output"]] | {"crop": t["crop"]} for t in info["tiles"]]
        if any(r["status"] == "failed" for r in tile_records):
            records[frame_output[f]] = {"output": frame_output[f], "frame": f, "tile": None, "status": "failed",
                                        "error": "a tile failed: " + next(r["error"] for r in tile_records
                                                                          if r["status"] == "failed")}
            continue
        merged = _merge_tiles(out, frame_output[f], tile_records, *info["size"], info["scene_hash"])
        inputs = next((r["inputs"] for r in tile_records if "inputs" in r),
                      manifest["outputs"].get(info["tiles"][0]["output"], {}).get("inputs", []))
        manifest["outputs"][frame_output[f]] = {"key": info["key"], **merged, "inputs": inputs}
        for t in info["tiles"]:
            manifest["outputs"].pop(t["output"], None)
        _write_json_atomic(os.path.join(out, MANIFEST), manifest)
        for t in info["tiles"]:
            for suffix in (".exr", ".report.json"):
                try:
                    os.remove(os.path.join(out, t["output"][:-4] + suffix))
                except OSError:
                    pass
        rendered = [r for r in tile_records if r["status"] == "rendered"]
        records[frame_output[f]] = {
            "output": frame_output[f], "frame": f, "tile": None, "status": "rendered", "tiles": len(tile_records),
            "seconds": sum(r["seconds"] for r in rendered), "rays": sum(r["rays"] for r in rendered),
            "render_seconds": sum(r["render_seconds"] for r in rendered),
            "effects": rendered[0]["effects"] if rendered else [], **merged}
        for t in info["tiles"]:
            records.pop(t["output"], None)

    _remove_stale_temporaries(out, stem)
    frames_out = sorted((r for r in records.values() if r.get("tile") is None), key=lambda r: r["frame"])
    return {"scene": name, "scene_hash": scene_hash, "out": os.path.abspath(out), "workers": _worker_count(client),
            "tiles": list(tiles) if tiles else None, "frames": frames_out,
            "failed": [r for r in frames_out if r["status"] == "failed"], "skipped": skipped}


def _glob_literal(text):
    import glob
    return glob.escape(text)


def _remove_files(folder, pattern):
    import glob
    for path in glob.glob(os.path.join(glob.escape(folder), pattern)):
        try:
            os.remove(path)
        except OSError:
            pass


def _remove_stale_temporaries(out, stem):
    """Every task is over: a temporary of this batch's outputs left in out (".NAME.tmp-PID-N",
    the write of a worker killed mid-file) belongs to no live writer and is removed. Other
    files in out (another program's temporaries) are left alone."""
    for pattern in (f".{_glob_literal(stem)}.*.tmp-*", f"{TILES_DIR}/.{_glob_literal(stem)}.*.tmp-*",
                    f".{MANIFEST}.tmp-*", ".batch_report.*.tmp-*"):
        _remove_files(out, pattern)


def _worker_count(client):
    try:
        return len(client.scheduler_info()["workers"])
    except Exception:
        return None


def _write_reports(out, report):
    _write_json_atomic(os.path.join(out, "batch_report.json"), report)
    lines = [f"# Batch report: {report['scene']}", "",
             f"- workers: {report['workers']}; wall time {report['wall_seconds']:.2f} s; "
             f"{report['frames_per_minute']:.1f} frames per minute",
             f"- frames: {len(report['frames'])}, skipped (already finished): {report['skipped']}, "
             f"failed: {len(report['failed'])}", "",
             "| frame | output | status | seconds | render s | rays | effects |",
             "| ---: | --- | --- | ---: | ---: | ---: | --- |"]
    for r in report["frames"]:
        seconds = f"{r['seconds']:.2f}" if "seconds" in r else ""
        render_s = f"{r['render_seconds']:.2f}" if "render_seconds" in r else ""
        status = r["status"] + (f": {r['error']}" if r.get("error") else "")
        lines.append(f"| {r['frame']} | {r['output']} | {status} | {seconds} | {render_s} | {r.get('rays', '')} | "
                     f"{', '.join(r.get('effects', []))} |")
    _write_text_atomic(os.path.join(out, "batch_report.md"), "\n".join(lines) + "\n")


# ------------------------------------------------------------------------ command line


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and status 1, as the rest of lancer's command line
        print(f"lancer batch: {message}", file=sys.stderr)
        sys.exit(1)


def main(argv=None):
    parser = _Parser(prog="lancer batch", description="render frames or tiles of a scene on Dask")
    parser.add_argument("scene", help="scene file (JSON)")
    parser.add_argument("-o", "--out", required=True, help="output folder")
    parser.add_argument("--frames", help="frames: 0-7, 3, 0,2,5 or 0-10:2 (default: the scene's animation.frames)")
    parser.add_argument("--tiles", help="split each frame into NXxNY tiles, e.g. 4x4, merged into one EXR")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    parser.add_argument("--threads", type=int, default=1, help="render threads per task (default 1)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")
    parser.add_argument("--set", action="append", default=[], dest="overrides", metavar="KEY=VALUE",
                        help="override a scene value, e.g. film.spp=4")
    parser.add_argument("--allowed-failures", type=int, default=DEFAULT_ALLOWED_FAILURES,
                        help="worker deaths a task may cause before it fails (default 3; an external "
                             "scheduler reads its own DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES)")
    parser.add_argument("--max-memory", help="memory each frame's scene may take, e.g. 8G (as lancer render's)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)

    def usage_error(message):
        print(f"lancer batch: {message}", file=sys.stderr)
        return 1

    try:
        frames = parse_frames(args.frames) if args.frames else None
    except ValueError:
        return usage_error(f"--frames: expected 0-7, 3, 0,2,5 or 0-10:2, got {args.frames!r}")
    try:
        tiles = parse_tiles(args.tiles) if args.tiles else None
    except ValueError:
        return usage_error(f"--tiles: expected NXxNY such as 4x4, got {args.tiles!r}")
    if args.workers < 1:
        return usage_error(f"--workers: expected a positive integer, got {args.workers}")
    if not 0 <= args.threads <= lancer.MAX_THREADS:
        return usage_error(f"--threads: expected 0 (every core) to {lancer.MAX_THREADS}, got {args.threads}")
    try:
        report = render(args.scene, args.out, frames=frames, tiles=tiles, workers=args.workers,
                        threads=args.threads, scheduler=args.scheduler, overrides=args.overrides,
                        allowed_failures=args.allowed_failures, progress=not args.no_progress,
                        max_memory=args.max_memory,
                        log=lambda line: print(line, file=sys.stderr))
    except lancer.LancerError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    rendered = sum(1 for f in report["frames"] if f["status"] == "rendered")
    print(f"{rendered} rendered, {report['skipped']} skipped, {len(report['failed'])} failed; "
          f"{report['wall_seconds']:.1f} s, {report['frames_per_minute']:.1f} frames/min; "
          f"report: {os.path.join(args.out, 'batch_report.md')}")
    return 1 if report["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())

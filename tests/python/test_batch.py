"""Batch rendering on Dask (python/lancer/batch.py): frames and tiles on a LocalCluster of
two worker processes, identical to serial renders; a worker killed mid-run; a rerun that
renders only what is missing; a broken frame; asset loads counted per worker."""
import json
import os
import shutil
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import lancer
import lancer.batch
from lancer import _lancer

SCENE = os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "turntable.json")
SMALL = ["film.width=48", "film.height=32", "film.spp=2"]


def exr(path):
    data, names, _ = _lancer.read_exr(str(path))
    return data, names


def serial(frame, overrides, tmp_path):
    """The frame rendered in this process with one thread, written and read back."""
    scene = lancer.load(SCENE, overrides=list(overrides) + [f"frame={frame}"])
    scene.render(threads=1)
    path = tmp_path / f"serial.{frame}.exr"
    scene.write(path)
    return exr(path)


def test_two_workers_render_frames_identical_to_serial(tmp_path):
    out = tmp_path / "shot"
    report = lancer.batch.render(SCENE, out=out, frames=range(8), workers=2, overrides=SMALL, progress=False)
    assert report["failed"] == [] and report["workers"] == 2
    assert [f["frame"] for f in report["frames"]] == list(range(8))
    assert len({f["worker_pid"] for f in report["frames"]}) == 2  # both workers rendered
    for f in (0, 5, 7):
        batch, names = exr(out / f"turntable.{f:04d}.exr")
        reference, reference_names = serial(f, SMALL, tmp_path)
        assert names == reference_names and np.array_equal(batch, reference)
    # The control: the animation moves things, so frames differ.
    assert not np.array_equal(exr(out / "turntable.0000.exr")[0], exr(out / "turntable.0007.exr")[0])
    # Each worker read the vase and the poster once, then reused them frame after frame.
    per_worker = {}
    for f in report["frames"]:
        read, reused = per_worker.get(f["worker_pid"], (0, 0))
        per_worker[f["worker_pid"]] = (read + f["assets_read"], reused + f["assets_reused"])
    assert sorted(per_worker.values()) == sorted((2, 2 * (n - 1)) for n in
                                                 [sum(1 for f in report["frames"] if f["worker_pid"] == pid)
                                                  for pid in per_worker])
    manifest = json.loads((out / "manifest.json").read_text())
    assert sorted(manifest["outputs"]) == [f"turntable.{f:04d}.exr" for f in range(8)]
    md = (out / "batch_report.md").read_text()
    assert "| 3 | turntable.0003.exr | rendered |" in md and "frames per minute" in md


def test_assets_are_read_once_per_process():
    _lancer.clear_asset_cache()
    before = _lancer.asset_counts().get("mesh", {"loads": 0, "reuses": 0})
    for frame in range(4):
        scene = lancer.load(SCENE, overrides=SMALL + [f"frame={frame}"])
        assert scene.info()["assets"] == [{"kind": "texture", "file": "data/poster.png", "reused": frame > 0},
                                          {"kind": "mesh", "file": "data/vase.obj", "reused": frame > 0}]
    after = _lancer.asset_counts()["mesh"]
    assert after["loads"] - before["loads"] == 1 and after["reuses"] - before["reuses"] == 3


@pytest.mark.parametrize("name, kinds", [("smoke", {"vdb grids"}), ("envmap", {"image"}), ("teapot", {"patches"}),
                                         ("hair", {"mesh"})])
def test_every_kind_of_asset_is_reused(name, kinds):
    """The second load of a scene reads none of its files again (OpenVDB grids, images,
    patch files, meshes); the control is the first load, which read them."""
    path = os.path.join(os.path.dirname(SCENE), f"{name}.json")
    _lancer.clear_asset_cache()
    first = lancer.load(path, overrides=SMALL).info()["assets"]
    second = lancer.load(path, overrides=SMALL).info()["assets"]
    assert kinds <= {a["kind"] for a in first}
    assert not any(a["reused"] for a in first if a["kind"] in kinds)
    assert [a["file"] for a in second] == [a["file"] for a in first] and all(a["reused"] for a in second)


def test_rerun_renders_only_what_is_missing(tmp_path):
    out = tmp_path / "shot"
    lancer.batch.render(SCENE, out=out, frames=range(8), workers=2, overrides=SMALL, progress=False)
    # An interrupted run: two frames never written, one cut short (what a crash of a tool
    # writing in place would leave), and one whose bytes were changed.
    os.remove(out / "turntable.0002.exr")
    os.remove(out / "turntable.0006.exr")
    data = (out / "turntable.0004.exr").read_bytes()
    (out / "turntable.0004.exr").write_bytes(data[: len(data) // 2])
    data = bytearray((out / "turntable.0001.exr").read_bytes())
    data[-10] ^= 0xFF
    (out / "turntable.0001.exr").write_bytes(bytes(data))
    report = lancer.batch.render(SCENE, out=out, frames=range(8), workers=2, overrides=SMALL, progress=False)
    rendered = sorted(f["frame"] for f in report["frames"] if f["status"] == "rendered")
    assert rendered == [1, 2, 4, 6] and report["skipped"] == 4
    # Another override is another job: everything renders again.
    report = lancer.batch.render(SCENE, out=out, frames=range(2), workers=1, overrides=SMALL + ["film.seed=3"],
                                 progress=False)
    assert report["skipped"] == 0


def test_a_rerun_renders_again_what_an_edited_asset_changed(tmp_path):
    # The scene's folder, copied: its mesh is edited between the runs (same content,
    # another date), which no hash of the scene's JSON would see.
    shutil.copytree(os.path.dirname(SCENE), tmp_path / "scenes", ignore=shutil.ignore_patterns("*.vdb", "*.exr"))
    scene = tmp_path / "scenes" / "turntable.json"
    out = tmp_path / "shot"
    lancer.batch.render(scene, out=out, frames=range(3), workers=1, overrides=SMALL, progress=False)
    again = lancer.batch.render(scene, out=out, frames=range(3), workers=1, overrides=SMALL, progress=False)
    assert again["skipped"] == 3  # the control: nothing changed, nothing renders
    mesh = tmp_path / "scenes" / "data" / "vase.obj"
    os.utime(mesh, ns=(mesh.stat().st_atime_ns, mesh.stat().st_mtime_ns + 10**9))
    edited = lancer.batch.render(scene, out=out, frames=range(3), workers=1, overrides=SMALL, progress=False)
    assert edited["skipped"] == 0 and [f["status"] for f in edited["frames"]] == ["rendered"] * 3


def test_a_killed_worker_still_yields_every_frame(tmp_path):
    from distributed import Client, LocalCluster
    out = tmp_path / "shot"
    slow = ["film.width=96", "film.height=64", "film.spp=160"]  # about a second a frame
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=50) as cluster, Client(cluster) as client:
        result = {}
        run = threading.Thread(target=lambda: result.update(lancer.batch.render(
            SCENE, out=out, frames=range(8), scheduler=cluster.scheduler_address, overrides=slow, progress=False)))
        run.start()
        killed = None
        deadline = time.time() + 120
        while killed is None and time.time() < deadline and run.is_alive():
            time.sleep(0.1)
            manifest = out / "manifest.json"
            landed = json.loads(manifest.read_text())["outputs"] if manifest.exists() else {}
            if not landed:
                continue  # wait for one frame to land, so that the kill falls mid-run
            busy = [address for address, keys in client.processing().items()
                    if any(str(k).startswith("lancer-render-") for k in keys)]
            if busy:
                pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(pid, signal.SIGKILL)  # a real process kill: no cleanup runs in it
                killed = pid
                before_kill = set(landed)
        run.join(timeout=300)
    assert killed is not None, "no render task was running to kill"
    assert not run.is_alive()
    assert result["failed"] == [] and len(result["frames"]) == 8
    # What the killed worker had not finished ran again elsewhere (or on its restarted process).
    assert all(f["worker_pid"] != killed for f in result["frames"] if f["output"] not in before_kill)
    manifest = json.loads((out / "manifest.json").read_text())
    for f in range(8):
        path = out / f"turntable.{f:04d}.exr"
        assert lancer._batch_tasks.sha256_of(path) == manifest["outputs"][path.name]["sha256"], (
            path.name, killed, before_kill, [(r["output"], r["worker_pid"]) for r in result["frames"]])
        exr(path)  # every frame reads whole
    assert not [n for n in os.listdir(out) if n.startswith(".") and n != ".tiles"]  # no temporaries


def test_a_broken_frame_fails_clearly_while_the_others_finish(tmp_path):
    scene = json.loads(open(SCENE).read())
    # Frame 3 names a material that does not exist; a string key holds, so only frame 3.
    scene["animation"]["keys"]["objects[0].material"] = [[0, "glaze"], [3, "nope"], [4, "glaze"]]
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(scene))
    for name in ("data",):
        os.symlink(os.path.join(os.path.dirname(SCENE), name), tmp_path / name)
    out = tmp_path / "shot"
    run = subprocess.run([*lancer_batch_cli(), str(path), "--frames", "0-5", "-o", str(out), "--no-progress",
                          *sum((["--set", o] for o in SMALL), [])], capture_output=True, text=True)
    assert run.returncode == 1
    errors = [line for line in run.stderr.splitlines() if line.startswith("frame ")]
    assert len(errors) == 1 and errors[0].startswith(f"frame 3: {path}: objects[0].material: "), run.stderr
    assert "nope" in errors[0]
    report = json.loads((out / "batch_report.json").read_text())
    assert [f["frame"] for f in report["failed"]] == [3]
    assert sorted(int(n.split(".")[1]) for n in os.listdir(out) if n.endswith(".exr")) == [0, 1, 2, 4, 5]
    assert "5 rendered, 0 skipped, 1 failed" in run.stdout
    # A frame 3 of an earlier job (here: the scene before the breakage) does not stay beside
    # the new frames as if it were one of them.
    good = dict(scene)
    good["animation"] = json.loads(open(SCENE).read())["animation"]
    path.write_text(json.dumps(good))
    subprocess.run([*lancer_batch_cli(), str(path), "--frames", "3", "-o", str(out), "--no-progress",
                    *sum((["--set", o] for o in SMALL), [])], check=True, capture_output=True)
    assert (out / "broken.0003.exr").exists()
    path.write_text(json.dumps(scene))
    subprocess.run([*lancer_batch_cli(), str(path), "--frames", "3", "-o", str(out), "--no-progress",
                    *sum((["--set", o] for o in SMALL), [])], capture_output=True)
    assert not (out / "broken.0003.exr").exists() and not (out / "broken.0003.report.json").exists()
    assert "broken.0003.exr" not in json.loads((out / "manifest.json").read_text())["outputs"]


def test_a_tiled_render_merges_bit_identical(tmp_path):
    out = tmp_path / "big"
    overrides = ["film.width=61", "film.height=37", "film.spp=2"]  # tiles of unequal sizes
    report = lancer.batch.render(SCENE, out=out, frames=[5], tiles=(3, 2), workers=2, overrides=overrides,
                                 progress=False)
    assert report["failed"] == [] and report["frames"][0]["tiles"] == 6
    merged, names = exr(out / "turntable.0005.exr")
    reference, reference_names = serial(5, overrides, tmp_path)
    assert names == reference_names and np.array_equal(merged, reference)
    assert not os.listdir(out / ".tiles")  # merged, then removed
    # The control: another seed is another image.
    other, _ = serial(5, overrides + ["film.seed=1"], tmp_path)
    assert not np.array_equal(merged, other)
    # A rerun finds the merged frame finished.
    again = lancer.batch.render(SCENE, out=out, frames=[5], tiles=(3, 2), workers=1, overrides=overrides,
                                progress=False)
    assert again["skipped"] == 1


def test_a_broken_frame_of_a_tiled_render_fails_alone(tmp_path):
    scene = json.loads(open(SCENE).read())
    scene["animation"]["keys"]["objects[0].material"] = [[0, "glaze"], [1, "nope"], [2, "glaze"]]
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(scene))
    os.symlink(os.path.join(os.path.dirname(SCENE), "data"), tmp_path / "data")
    lines = []
    report = lancer.batch.render(path, out=tmp_path / "t", frames=range(3), tiles=(2, 2), workers=2,
                                 overrides=SMALL, progress=False, log=lines.append)
    assert [f["frame"] for f in report["failed"]] == [1]
    assert [f["frame"] for f in report["frames"] if f["status"] == "rendered"] == [0, 2]
    assert len([line for line in lines if line.startswith("frame 1:")]) == 1
    merged = json.loads((tmp_path / "t" / "broken.0002.report.json").read_text())
    assert merged["tiles"] == 4 and merged["rays"]["total"] == sum(t["rays"]["total"] for t in merged["tile_reports"])


def test_a_scene_function_gives_each_frame(tmp_path):
    base = json.loads(open(SCENE).read())
    del base["animation"]

    def shot(frame):
        scene = json.loads(json.dumps(base))
        scene["camera"]["fov"] = 30 + 2 * frame
        return scene

    out = tmp_path / "fn"
    report = lancer.batch.render(shot, out=out, frames=[0, 4], workers=1, overrides=SMALL,
                                 base_dir=os.path.dirname(SCENE), progress=False)
    assert report["failed"] == []
    direct = lancer.load(shot(4), base_dir=os.path.dirname(SCENE), overrides=SMALL + ["frame=4"])
    direct.render(threads=1)
    direct.write(tmp_path / "direct.exr")
    assert np.array_equal(exr(out / "shot.0004.exr")[0], exr(tmp_path / "direct.exr")[0])
    with pytest.raises(lancer.LancerError, match="a scene function needs its frames"):
        lancer.batch.render(shot, out=out)


def test_command_line_errors_are_one_line(tmp_path):
    for args, message in [(["--frames", "7-x"], "lancer batch: --frames: expected 0-7, 3, 0,2,5 or 0-10:2, got '7-x'"),
                          (["--tiles", "4"], "lancer batch: --tiles: expected NXxNY such as 4x4, got '4'"),
                          (["--workers", "0"], "lancer batch: --workers: expected a positive integer, got 0")]:
        run = subprocess.run([*lancer_batch_cli(), SCENE, "-o", str(tmp_path), *args], capture_output=True, text=True)
        assert (run.returncode, run.stderr.strip()) == (1, message)
    run = subprocess.run([*lancer_batch_cli(), str(tmp_path / "none.json"), "-o", str(tmp_path)],
                         capture_output=True, text=True)
    assert run.returncode == 1 and run.stderr.strip().startswith(f"error: {tmp_path / 'none.json'}: cannot open scene file")


def lancer_batch_cli():
    """`lancer batch` of the build under test: the C++ executable, which forwards to Python."""
    from conftest import BUILD_DIR
    return [str(BUILD_DIR / "bin" / "lancer"), "batch"]


def test_a_frame_that_kills_every_worker_fails_as_killed_worker(tmp_path):
    base = json.loads(open(SCENE).read())

    def shot(frame):
        if frame == 2:
            os._exit(3)  # the worker process dies, as in a crash of the renderer
        return base

    lines = []
    report = lancer.batch.render(shot, out=tmp_path / "k", frames=range(4), workers=2, overrides=SMALL,
                                 base_dir=os.path.dirname(SCENE), allowed_failures=1, progress=False,
                                 log=lines.append)
    assert [f["frame"] for f in report["failed"]] == [2]
    assert "KilledWorker" in report["failed"][0]["error"]
    assert [f["frame"] for f in report["frames"] if f["status"] == "rendered"] == [0, 1, 3]
    assert [line for line in lines if line.startswith("frame 2:")] == [f"frame 2: {report['failed'][0]['error']}"]

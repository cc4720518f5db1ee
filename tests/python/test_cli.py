"""The command line's behaviour (outputs, summary line, info, errors, SIGINT) and the
Python side's interruption and progress reporting."""
import json
import os
import pathlib
import pty
import re
import select
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import lancer

from render_helpers import drain_pty

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
WHITTED = REPO_ROOT / "scenes" / "whitted.json"
SMALL = ["--set", "film.width=48", "--set", "film.height=36", "--spp", "1"]
# Big enough to take far longer than the tests wait (> 5 s on any machine we run on).
LONG = ["--set", "film.width=1600", "--set", "film.height=1200", "--spp", "64"]

SUMMARY = re.compile(
    r"lancer: (?P<image>\S+\.exr): 48x36, 1 spp, \d+ threads?, \d+\.\d\d s, \d+(\.\d+)? [kMG]?rays/s, "
    r"\d+ NaN/Inf samples\n")


def run(cli, *args, cwd=REPO_ROOT, timeout=60):
    return subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout)


def exr_channels(path):
    """(channels as stored, the lancer:channels metadata) of an EXR, via oiiotool."""
    if not shutil.which("oiiotool"):
        pytest.skip("oiiotool (openimageio-tools) is not installed")
    info = subprocess.run(["oiiotool", "--info", "-v", str(path)], capture_output=True, text=True, check=True).stdout
    stored = re.search(r"channel list: (.*)", info).group(1).split(", ")
    meta = re.search(r'lancer:channels: "(.*)"', info)
    return stored, meta.group(1).split(",") if meta else None


EXPECTED_CHANNELS = ["R", "G", "B", "A", "albedo.R", "albedo.G", "albedo.B", "N.X", "N.Y", "N.Z", "Z"]


def test_render_writes_image_report_and_preview(lancer_cli, out_dir):
    image, preview = out_dir / "X.exr", out_dir / "X.png"
    r = run(lancer_cli, "render", str(WHITTED), "-o", str(image), "--preview", str(preview), *SMALL)
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    # Not a terminal: no progress bar, exactly one summary line.
    assert SUMMARY.fullmatch(r.stderr), r.stderr
    assert SUMMARY.fullmatch(r.stderr).group("image") == str(image)
    assert sorted(p.name for p in out_dir.iterdir()) == ["X.exr", "X.png", "X.report.json"]
    assert preview.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    report = json.loads((out_dir / "X.report.json").read_text())
    assert report["settings"]["width"] == 48 and report["settings"]["height"] == 36
    assert report["settings"]["spp"] == 1
    assert "effects" in report

    stored, declared = exr_channels(image)
    # OpenEXR keeps channels sorted by name (OIIO lists RGBA first); the order of the
    # contract is recorded in the lancer:channels attribute.
    assert sorted(stored) == sorted(EXPECTED_CHANNELS)
    assert declared == EXPECTED_CHANNELS


def test_render_without_preview(lancer_cli, out_dir):
    r = run(lancer_cli, "render", str(WHITTED), "-o", str(out_dir / "X.exr"), *SMALL)
    assert r.returncode == 0, r.stderr
    assert SUMMARY.fullmatch(r.stderr), r.stderr
    assert sorted(p.name for p in out_dir.iterdir()) == ["X.exr", "X.report.json"]


def test_info_prints_json_and_writes_nothing(lancer_cli, out_dir):
    scenes_before = sorted(os.listdir(WHITTED.parent))
    r = run(lancer_cli, "info", str(WHITTED), cwd=out_dir)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    info = json.loads(r.stdout)
    assert isinstance(info["effects"], list) and info["effects"]
    assert list(out_dir.iterdir()) == []
    assert sorted(os.listdir(WHITTED.parent)) == scenes_before


def test_info_takes_overrides(lancer_cli):
    r = run(lancer_cli, "info", str(WHITTED), "--set", "film.width=64")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["settings"]["width"] == 64


def test_frame_flag_is_set_frame(lancer_cli):
    """--frame N is --set frame=N, applied after the other --set; the report names the frame."""
    def frame(*args):
        r = run(lancer_cli, "info", str(WHITTED), *args)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)["settings"]["frame"]
    assert frame() == 0  # control: the default
    assert frame("--frame", "7") == 7
    assert frame("--set", "frame=3") == 3
    assert frame("--frame", "5", "--set", "frame=3") == 5
    r = run(lancer_cli, "info", str(WHITTED), "--set", "frame=-1")
    assert r.returncode == 1
    assert r.stderr == f"lancer: {WHITTED}: frame: expected an integer >= 0, got -1\n"


def test_plugin_accelerator_refuses_curves(lancer_cli, out_dir, build_dir):
    """A plugin accelerator given a scene it cannot trace (here the test-only curves) fails
    in one line naming the file, the object's JSON path and its shape; the same scene with
    Embree renders (control)."""
    scene = out_dir / "curves.json"
    scene.write_text(json.dumps({
        "film": {"width": 16, "height": 12, "spp": 1},
        "camera": {"type": "perspective", "position": [0, 0, 4], "look_at": [0, 0, 0]},
        "accelerator": {"type": "octree"},
        "objects": [{"type": "sphere", "radius": 0.3},
                    {"type": "test_curves", "basis": "catmull_rom", "curve": "flat",
                     "points": [-1, 0, 0, 0, 0.5, 0, 1, 0, 0], "radius": 0.05}]}))
    env = dict(os.environ, LANCER_PLUGIN_PATH=str(build_dir / "tests" / "plugins"))
    image = out_dir / "c.exr"
    r = subprocess.run([str(lancer_cli), "render", "curves.json", "-o", str(image)], cwd=out_dir, env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1
    assert r.stderr == ("lancer: curves.json: objects[1]: the 'octree' accelerator cannot trace 'test_curves' "
                        "(curves: 2 flat catmull_rom segments); use \"accelerator\": {\"type\": \"embree\"}\n")
    assert not image.exists()
    r = subprocess.run([str(lancer_cli), "render", "curves.json", "-o", str(image), "--set", "accelerator.type=embree"],
                       cwd=out_dir, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert image.exists()


@pytest.mark.parametrize("assignment, message", [
    ("film.widht=10", "scenes/whitted.json: film.widht: unknown key"),
    ("objects[7].radius=1", "--set objects[7].radius=1: objects[7] is not an existing list entry"),
    ("objects[x].radius=1", "--set objects[x].radius=1: expected a list index, got '[x]'"),
    ("film..width=3", "--set film..width=3: empty key name in 'film..width'"),
    ("background.x=1", "--set background.x=1: background is not an object"),
    ("film.width", "--set film.width: expected KEY=VALUE, e.g. film.width=256"),
    ("film.width=0", "scenes/whitted.json: film.width: expected an integer >= 1, got 0"),
])
def test_bad_override(lancer_cli, out_dir, assignment, message):
    r = run(lancer_cli, "render", "scenes/whitted.json", "-o", str(out_dir / "X.exr"), "--set", assignment)
    assert r.returncode == 1
    assert r.stderr == "lancer: " + message + "\n"
    assert list(out_dir.iterdir()) == []


@pytest.mark.parametrize("outputs, message", [
    (["-o", "{out}/X.exr", "--preview", "{out}/X.bmp"],
     '{out}/X.bmp: unsupported preview format ".bmp" (expected .png, .jpg or .jpeg)'),
    (["-o", "{out}/X.exr", "--preview", "{out}/no/X.png"], "{out}/no/X.png: folder {out}/no does not exist"),
    (["-o", "{out}/no/X.exr"], "{out}/no/X.exr: folder {out}/no does not exist"),
    (["-o", "{out}/X.exr", "--report", "{out}/no/X.json"], "{out}/no/X.json: folder {out}/no does not exist"),
    (["-o", "{out}"], "{out}: is a folder, not a file"),
])
def test_bad_output_path_fails_before_rendering(lancer_cli, out_dir, outputs, message):
    # LONG: were the paths checked only after the render, this would take many seconds.
    args = [a.format(out=out_dir) for a in outputs]
    r = run(lancer_cli, "render", str(WHITTED), *args, *LONG, timeout=10)
    assert r.returncode == 1
    assert r.stderr == "lancer: " + message.format(out=out_dir) + "\n"
    assert list(out_dir.iterdir()) == []


def test_python_write_with_bad_preview_writes_nothing(out_dir):
    scene = lancer.load(str(WHITTED), overrides=["film.width=16", "film.height=12"])
    scene.render(spp=1)
    with pytest.raises(lancer.LancerError, match=r'X\.bmp: unsupported preview format ".bmp"'):
        scene.write(out_dir / "X.exr", preview=out_dir / "X.bmp")
    assert list(out_dir.iterdir()) == []
    scene.write(out_dir / "X.exr", preview=out_dir / "X.png")
    assert sorted(p.name for p in out_dir.iterdir()) == ["X.exr", "X.png", "X.report.json"]


def test_missing_scene_file(lancer_cli, out_dir):
    r = run(lancer_cli, "render", "nothere.json", "-o", str(out_dir / "X.exr"), cwd=out_dir)
    assert r.returncode == 1
    assert r.stderr == "lancer: nothere.json: cannot open scene file\n"
    assert list(out_dir.iterdir()) == []
    r = run(lancer_cli, "info", "nothere.json", cwd=out_dir)
    assert (r.returncode, r.stderr, r.stdout) == (1, "lancer: nothere.json: cannot open scene file\n", "")


@pytest.mark.parametrize("args, message", [
    (["render", str(WHITTED), "-o", "X.exr", "--bogus"], "The following argument was not expected: --bogus"),
    (["render", str(WHITTED)], "--output is required"),
    (["render", str(WHITTED), "-o", "X.exr", "--spp", "0"], "--spp: expected a positive integer, got '0'"),
    (["render", str(WHITTED), "-o", "X.exr", "--spp", "2.5"], "--spp: expected a positive integer, got '2.5'"),
    (["render", str(WHITTED), "-o", "X.exr", "--spp"], "--spp: 1 required INT missing"),
    (["render", str(WHITTED), "-o", "X.exr", "--threads", "1000000000"],
     "--threads: expected 0 (every core) to 1024, got '1000000000'"),
    (["render", str(WHITTED), "-o", "X.exr", "--threads", "99999999999999999999"],
     "--threads: expected 0 (every core) to 1024, got '99999999999999999999'"),
    (["render", str(WHITTED), "-o", "X.exr", "--threads", "-1"],
     "--threads: expected 0 (every core) to 1024, got '-1'"),
    (["render", str(WHITTED), "-o", "X.exr", "--threads", "two"],
     "--threads: expected 0 (every core) to 1024, got 'two'"),
    (["render", str(WHITTED), "-o", "X.exr", "--frame", "-3"], "--frame: expected a non-negative integer, got '-3'"),
    (["info", str(WHITTED), "--frame", "x"], "--frame: expected a non-negative integer, got 'x'"),
    (["bench", "accuracy", str(WHITTED), "--threads", "5000"],
     "--threads: expected 0 (every core) to 1024, got '5000'"),
    (["bench", "accuracy", str(WHITTED), "--scale", "0"], "--scale: expected a positive number, got '0'"),
    (["render", str(WHITTED), "-o", "X.exr", "--max-memory", "lots"],
     "--max-memory: expected a memory size such as 512M, 8G or 1T, got 'lots'"),
    (["render", str(WHITTED), "-o", "X.exr", "--max-memory", "0"],
     "--max-memory: expected a memory size such as 512M, 8G or 1T, got '0'"),
    (["info", str(WHITTED), "--max-memory", "8Q"],
     "--max-memory: expected a memory size such as 512M, 8G or 1T, got '8Q'"),
    (["frobnicate", str(WHITTED)], "A subcommand is required"),
    ([], "A subcommand is required"),
])
def test_bad_command_line(lancer_cli, out_dir, args, message):
    """Every command-line error exits 1 with one line, as scene errors do (CLI11's own
    exit codes 104-114 and its second line 'Run with --help' are gone)."""
    r = run(lancer_cli, *args, cwd=out_dir)
    assert (r.returncode, r.stderr, r.stdout) == (1, "lancer: " + message + "\n", "")
    assert list(out_dir.iterdir()) == []


def test_help_still_exits_0(lancer_cli, out_dir):
    r = run(lancer_cli, "render", "--help", cwd=out_dir)
    assert r.returncode == 0, r.stderr
    assert "--max-memory" in r.stdout and "--threads" in r.stdout
    assert run(lancer_cli, "--help", cwd=out_dir).returncode == 0


def test_threads_at_the_bound_renders(lancer_cli, out_dir):
    # Control for the refusals above: the bound itself is accepted (and does not crash TBB).
    r = run(lancer_cli, "render", str(WHITTED), "-o", str(out_dir / "X.exr"), *SMALL, "--threads", "1024")
    assert r.returncode == 0, r.stderr
    assert (out_dir / "X.exr").is_file()


@pytest.mark.parametrize("sig, code, line", [
    (signal.SIGINT, 130, "lancer: interrupted; no output written"),
    (signal.SIGTERM, 143, "lancer: interrupted by SIGTERM; no output written"),
    (signal.SIGHUP, 129, "lancer: interrupted by SIGHUP; no output written"),
])
def test_signal_stops_render_without_output(lancer_cli, out_dir, sig, code, line):
    # stderr on a terminal, so that the progress bar shows when the render is running:
    # a fixed sleep would race with a slow start on a loaded machine.
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [str(lancer_cli), "render", str(WHITTED), "-o", str(out_dir / "X.exr"), "--preview", str(out_dir / "X.png"),
         *LONG], cwd=out_dir, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    seen = b""
    try:
        deadline = time.monotonic() + 60
        while b"%" not in seen:  # the bar: "[####------] 12%  ..."
            assert proc.poll() is None, "the render finished before it could be interrupted"
            assert time.monotonic() < deadline, seen
            if select.select([master], [], [], 0.1)[0]:
                seen += os.read(master, 4096)
        proc.send_signal(sig)
        sent = time.monotonic()
        proc.wait(timeout=5)
        elapsed = time.monotonic() - sent
        seen += drain_pty(master)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        os.close(master)
    assert proc.returncode == code, seen
    assert elapsed < 1.0, f"took {elapsed:.2f} s to stop"
    assert seen.decode().replace("\r", "\n").strip().splitlines()[-1] == line
    assert list(out_dir.iterdir()) == []  # no image, preview, report or temporary


def test_concurrent_renders_to_one_path(lancer_cli, out_dir):
    """Two renders of different sizes to the same path at once: both succeed, and what is
    left is one complete image and the report of that same render (no temporary)."""
    procs = [subprocess.Popen([str(lancer_cli), "render", str(WHITTED), "-o", str(out_dir / "X.exr"), "--spp", "1",
                               "--threads", "1", "--set", f"film.width={w}", "--set", "film.height=36"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for w in (48, 50)]
    for p in procs:
        _, err = p.communicate(timeout=60)
        assert p.returncode == 0, err
    assert sorted(p.name for p in out_dir.iterdir()) == ["X.exr", "X.report.json"]
    width = lancer.read_image(out_dir / "X.exr").shape[1]
    assert width in (48, 50)
    report = json.loads((out_dir / "X.report.json").read_text())
    assert report["outputs"]["image"] == str(out_dir / "X.exr")
    assert report["settings"]["width"] == width  # the image's own report


def python_env(build_dir):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(build_dir / "python")] + ([env["PYTHONPATH"]] if "PYTHONPATH" in env else []))
    return env


def test_keyboard_interrupt_stops_python_render(build_dir, out_dir):
    script = textwrap.dedent(f"""
        import sys, lancer
        scene = lancer.load({str(WHITTED)!r}, overrides=["film.width=1600", "film.height=1200"])
        print("rendering", flush=True)
        scene.render(spp=64)
        print("finished", flush=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=out_dir, env=python_env(build_dir),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()  # blocks until the render starts
        assert line == "rendering\n", proc.stderr.read()
        time.sleep(1.0)
        assert proc.poll() is None, "the render finished before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        stdout, stderr = proc.communicate(timeout=10)
        elapsed = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    # An uncaught KeyboardInterrupt prints its traceback; CPython (3.8 and later) then
    # ends itself by SIGINT so that its parent sees the interruption (not exit code 1).
    assert proc.returncode == -signal.SIGINT, stderr
    assert stderr.startswith("Traceback (most recent call last):"), stderr
    assert stderr.splitlines()[-1] == "KeyboardInterrupt", stderr
    assert "finished" not in stdout
    assert elapsed < 1.5, f"took {elapsed:.2f} s to stop"
    assert list(out_dir.iterdir()) == []


def test_progress_callback():
    scene = lancer.load(str(WHITTED), overrides=["film.width=320", "film.height=240"])
    fractions = []
    scene.render(spp=16, threads=2, progress=fractions.append)
    assert fractions, "progress was never called"
    assert all(isinstance(f, float) and 0.0 <= f <= 1.0 for f in fractions), fractions
    assert all(a <= b for a, b in zip(fractions, fractions[1:])), fractions
    assert fractions[-1] == 1.0
    assert any(0.0 < f < 1.0 for f in fractions), fractions  # reported while rendering


def test_progress_callback_exception_stops_render():
    scene = lancer.load(str(WHITTED), overrides=["film.width=1600", "film.height=1200"])
    calls = []

    def progress(fraction):
        calls.append(fraction)
        raise RuntimeError("stop here")

    start = time.monotonic()
    with pytest.raises(RuntimeError, match="stop here"):
        scene.render(spp=64, progress=progress)
    assert len(calls) == 1
    assert time.monotonic() - start < 2.0

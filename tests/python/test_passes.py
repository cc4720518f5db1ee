"""Passes (core/passes/): run inside render() with progress and cancel, timed in the
report, kept by name, cached by content; `lancer info` runs none. And effects declared
by a plugin integrator. The pass and the integrator are the test plugin
tests/plugin/test_passes.cpp (test_busy, test_pass_colour), found through
LANCER_PLUGIN_PATH; every case runs the command line in its own process."""
import json
import os
import pty
import select
import signal
import subprocess
import time

import numpy as np
import pytest

import lancer

from render_helpers import drain_pty


def scene(units=40, unit_ms=2.0, value=(0.2, 0.4, 0.6), radius=1.0, camera_x=0.0, cacheable=True,
          integrator=None, medium=False):
    s = {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [camera_x, 0, 0], "look_at": [0, 0, -3], "fov": 60},
        "film": {"width": 16, "height": 12, "spp": 1, "aovs": []},
        "passes": [{"type": "test_busy", "name": "busy", "units": units, "unit_ms": unit_ms, "value": list(value),
                    "cacheable": cacheable}],
        "integrator": integrator or {"type": "test_pass_colour", "pass": "busy"},
        "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 5}],
        "materials": {"glass": {"type": "dielectric"}},
        "objects": [{"type": "sphere", "center": [0, 0, -3], "radius": radius, "material": "glass"}],
    }
    return s


@pytest.fixture
def env(tmp_path, build_dir):
    return dict(os.environ, LANCER_PLUGIN_PATH=str(build_dir / "tests" / "plugins"),
                LANCER_CACHE_DIR=str(tmp_path / "cache"))


def write(tmp_path, s, name="s.json"):
    path = tmp_path / name
    path.write_text(json.dumps(s))
    return path


def render_cli(lancer_cli, env, tmp_path, s, name="s"):
    path = write(tmp_path, s, name + ".json")
    out = tmp_path / (name + ".exr")
    proc = subprocess.run([str(lancer_cli), "render", str(path), "-o", str(out), "--threads", "2"], env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    report = json.loads((tmp_path / (name + ".report.json")).read_text())
    return report, out


def cache_entries(env):
    folder = os.path.join(env["LANCER_CACHE_DIR"], "passes", "test_busy")
    return sorted(os.listdir(folder)) if os.path.isdir(folder) else []


def test_pass_runs_in_the_render_and_its_result_reaches_the_integrator(lancer_cli, env, tmp_path):
    report, out = render_cli(lancer_cli, env, tmp_path, scene())
    [p] = report["passes"]
    assert p["name"] == "busy" and p["type"] == "test_busy"
    assert p["cacheable"] is True and p["reused"] is False and len(p["key"]) == 32
    assert p["seconds"] > 0 and report["phases_seconds"]["passes"] >= p["seconds"]
    assert report["phases_seconds"]["pass busy"] == p["seconds"]
    rgb = np.asarray(lancer.read_image(str(out)))[..., :3]
    assert np.allclose(rgb[6, 8], [0.2, 0.4, 0.6], atol=1e-6)  # the sphere shows the pass's value
    assert np.allclose(rgb[0, 0], 0)
    assert cache_entries(env) == [p["key"] + ".bin"]


def test_unchanged_scene_and_other_camera_reuse_the_cache_a_changed_one_does_not(lancer_cli, env, tmp_path):
    first, _ = render_cli(lancer_cli, env, tmp_path, scene(), "a")
    again, _ = render_cli(lancer_cli, env, tmp_path, scene(), "b")
    moved, _ = render_cli(lancer_cli, env, tmp_path, scene(camera_x=0.5), "c")
    changed, _ = render_cli(lancer_cli, env, tmp_path, scene(radius=0.9), "d")  # control: the world changed
    key = first["passes"][0]["key"]
    assert again["passes"][0]["reused"] is True and again["passes"][0]["key"] == key
    assert moved["passes"][0]["reused"] is True and moved["passes"][0]["key"] == key
    assert changed["passes"][0]["reused"] is False and changed["passes"][0]["key"] != key
    other_value, _ = render_cli(lancer_cli, env, tmp_path, scene(value=(0.3, 0.4, 0.6)), "e")  # its own parameters
    assert other_value["passes"][0]["reused"] is False


def test_a_pass_that_is_not_cacheable_runs_every_time(lancer_cli, env, tmp_path):
    a, _ = render_cli(lancer_cli, env, tmp_path, scene(cacheable=False), "a")
    b, _ = render_cli(lancer_cli, env, tmp_path, scene(cacheable=False), "b")
    assert not a["passes"][0]["reused"] and not b["passes"][0]["reused"] and b["passes"][0]["key"] == ""
    assert cache_entries(env) == []


def test_info_runs_no_pass(lancer_cli, env, tmp_path):
    path = write(tmp_path, scene(units=100000, unit_ms=10))  # some 17 minutes if it ran
    proc = subprocess.run([str(lancer_cli), "info", str(path)], env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["passes"] == [{"name": "busy", "type": "test_busy", "cacheable": True}]
    assert "passes" not in info["phases_seconds"]
    assert cache_entries(env) == []


@pytest.mark.parametrize("sig, code, line", [
    (signal.SIGINT, 130, b"lancer: interrupted; no output written"),
    (signal.SIGTERM, 143, b"lancer: interrupted by SIGTERM; no output written"),
    (signal.SIGHUP, 129, b"lancer: interrupted by SIGHUP; no output written"),
])
def test_pass_shows_progress_and_a_signal_stops_it_within_a_second_leaving_no_output(lancer_cli, env, tmp_path,
                                                                                     sig, code, line):
    path = write(tmp_path, scene(units=4000, unit_ms=5))  # 20 s of work
    out = tmp_path / "s.exr"
    master, slave = pty.openpty()  # stderr on a terminal: the progress bar is drawn
    proc = subprocess.Popen([str(lancer_cli), "render", str(path), "-o", str(out)], env=env,
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    seen = b""
    deadline = time.monotonic() + 30
    try:
        while b"pass busy:" not in seen or b"(0/" in seen.rsplit(b"pass busy:", 1)[-1]:
            assert time.monotonic() < deadline, seen[-200:]
            ready, _, _ = select.select([master], [], [], 0.2)
            if ready:
                seen += os.read(master, 4096)
        sent = time.monotonic()
        proc.send_signal(sig)
        returned = proc.wait(timeout=10)
        stopped = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
        seen += drain_pty(master)
        os.close(master)
    assert returned == code
    assert stopped < 1.0, f"{sig.name} took {stopped:.2f} s to stop the pass"
    assert line in seen
    assert not out.exists() and not (tmp_path / "s.report.json").exists()
    assert cache_entries(env) == []  # a cancelled pass is not cached


def test_plugin_integrator_gets_its_effects_right(lancer_cli, env, tmp_path):
    report, _ = render_cli(lancer_cli, env, tmp_path, scene())
    effects = {e["name"]: e for e in report["effects"]}
    fill = effects["test_pass_colour_fill"]
    assert fill["runs"] is True and "pass 'busy'" in fill["why"]
    for name in ("refraction", "reflection", "direct_lighting"):
        assert effects[name]["runs"] is False
        assert f"the 'test_pass_colour' integrator does not handle '{name}'" in effects[name]["why"]
    assert effects["shadow_rays lights[0] (point)"]["runs"] is False
    assert effects["pass busy"]["runs"] is True
    assert report["rays"]["refraction"] == 0 and report["rays"]["shadow"] == 0
    # Control: the same scene under path refracts and casts shadow rays.
    path_report, _ = render_cli(lancer_cli, env, tmp_path, scene(integrator={"type": "path", "max_depth": 4}), "p")
    path_effects = {e["name"]: e for e in path_report["effects"]}
    assert path_effects["refraction"]["runs"] is True and "test_pass_colour_fill" not in path_effects
    assert path_report["rays"]["refraction"] > 0


def test_unknown_pass_type_names_the_json_path(lancer_cli, env, tmp_path):
    s = scene()
    s["passes"][0]["type"] = "test_nosuchpass"
    path = write(tmp_path, s)
    proc = subprocess.run([str(lancer_cli), "info", str(path)], env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert proc.stderr.startswith(f"lancer: {path}: passes[0].type: unknown pass type 'test_nosuchpass'")
    assert len(proc.stderr.strip().splitlines()) == 1


def test_two_processes_on_one_key_compute_it_once(lancer_cli, env, tmp_path):
    # Two renders of the same scene start together (the workers of a batch): the second
    # waits on the key's lock and reads the first one's result instead of computing it.
    path = write(tmp_path, scene(units=150, unit_ms=4.0))
    procs = [subprocess.Popen([str(lancer_cli), "render", str(path), "-o", str(tmp_path / f"r{i}.exr"),
                               "--threads", "1"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for i in range(2)]
    for p in procs:
        assert p.wait(timeout=120) == 0, p.stderr.read()
    passes = [json.loads((tmp_path / f"r{i}.report.json").read_text())["passes"][0] for i in range(2)]
    assert sorted(p["reused"] for p in passes) == [False, True]
    assert len(cache_entries(env)) == 1  # the result, and no lock file left
    # The control: a key nobody holds is computed at once, and a second key beside it too.
    report, _ = render_cli(lancer_cli, env, tmp_path, scene(units=150, unit_ms=4.0, value=(0.1, 0.1, 0.1)), "other")
    assert report["passes"][0]["reused"] is False

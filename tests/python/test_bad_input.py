"""The bad-input corpus: every scene in tests/broken_scenes must be refused with exactly
the one-line message of expected_errors.json, exit code 1 and no file left behind, by
the CLI (render and info) and by the Python API. Non-finite numbers, which strict JSON
cannot hold, are tested through the dict path."""
import concurrent.futures
import json
import math
import os
import pathlib
import subprocess

import pytest

import lancer

BROKEN = pathlib.Path(__file__).resolve().parents[1] / "broken_scenes"
EXPECTED = json.loads((BROKEN / "expected_errors.json").read_text())


def run_cli(cli, *args):
    # cwd is the corpus folder and scenes are named bare, so messages do not depend on
    # where the repository is checked out.
    return subprocess.run([str(cli), *args], cwd=BROKEN, capture_output=True, text=True, timeout=60)


@pytest.fixture(scope="session")
def render_results(lancer_cli, tmp_path_factory):
    """`lancer render NAME -o OUT/out.exr --preview OUT/out.png` for every scene, each
    with its own empty OUT, run concurrently (a lancer process takes ~0.2 s to start)."""
    root = tmp_path_factory.mktemp("bad_input")

    def one(name):
        out = root / name.removesuffix(".json")
        out.mkdir()
        return name, (run_cli(lancer_cli, "render", name, "-o", str(out / "out.exr"),
                              "--preview", str(out / "out.png")), out)

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2)) as pool:
        return dict(pool.map(one, sorted(EXPECTED)))


def test_every_broken_scene_has_an_expected_error():
    scenes = {p.name for p in BROKEN.glob("*.json")} - {"expected_errors.json"}
    listed = set(EXPECTED)
    assert scenes - listed == set(), "scenes without an expected error"
    assert listed - scenes == set(), "expected errors without a scene"
    assert len(scenes) >= 30


def test_expected_errors_are_well_formed():
    for name, message in EXPECTED.items():
        assert "\n" not in message, name
        # Each names the scene first ("FILE: JSONPATH: ..." or "FILE:LINE: ..."), errors
        # inside a file it references too ("FILE: objects[0].file: meshes/x.obj:3: ...").
        assert message.startswith((name + ": ", name + ":")), (name, message)


def assert_same_error(actual, expected):
    """Exact comparison, except that an unknown-type message's "(known: ...)" list may
    name more types than the expected one: plugins add types, and each must still be listed."""
    marker = " (known: "
    if marker in expected and marker in actual:
        head, known = expected.split(marker)
        actual_head, actual_known = actual.split(marker)
        assert actual_head == head
        assert set(known.rstrip(")").split(", ")) <= set(actual_known.rstrip(")").split(", "))
    else:
        assert actual == expected


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_render_refuses(name, render_results):
    r, out = render_results[name]
    assert r.returncode == 1, r.stderr
    assert r.stderr.endswith("\n") and r.stderr.count("\n") == 1
    assert_same_error(r.stderr[:-1], "lancer: " + EXPECTED[name])
    assert r.stdout == ""
    assert list(out.iterdir()) == []  # no image, preview, report or temporary


# `info` loads the same way as render; a few kinds of failure suffice.
@pytest.mark.parametrize("name", ["objects_negative_radius.json", "json_nan_token.json",
                                  "mesh_corrupt_bad_vertex_obj.json", "version_2.json"])
def test_info_refuses(name, lancer_cli):
    r = run_cli(lancer_cli, "info", name)
    assert r.returncode == 1, r.stderr
    assert r.stderr == "lancer: " + EXPECTED[name] + "\n"
    assert r.stdout == ""


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_python_load_refuses(name, monkeypatch):
    monkeypatch.chdir(BROKEN)
    with pytest.raises(lancer.LancerError) as info:
        lancer.load(name)
    assert_same_error(str(info.value), EXPECTED[name])


def test_load_error_is_a_value_error(monkeypatch):
    monkeypatch.chdir(BROKEN)
    with pytest.raises(ValueError):
        lancer.load("objects_negative_radius.json")


# --- non-finite numbers through the dict path ---------------------------------------

def small_scene():
    return {
        "lancer": 1,
        "film": {"width": 8, "height": 8, "spp": 1},
        "camera": {"type": "perspective", "position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 40},
        "materials": {"red": {"type": "phong", "kd": [0.7, 0.1, 0.1]}},
        "lights": [{"type": "point", "position": [2, 3, 4], "intensity": 20}],
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "red"}],
    }


def test_small_scene_is_valid():
    scene = lancer.load(small_scene())
    assert (scene.width, scene.height) == (8, 8)


NAN, INF = float("nan"), float("inf")


def _set(path, value):
    def edit(s):
        node = s
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return edit


@pytest.mark.parametrize("edit, message", [
    (_set(["objects", 0, "radius"], NAN), "<dict>: objects[0].radius: expected a positive number, got NaN"),
    (_set(["lights", 0, "intensity"], INF),
     "<dict>: lights[0].intensity: expected a non-negative number or a triple of them, got Infinity"),
    (_set(["lights", 0, "intensity"], [1, -INF, 1]),
     "<dict>: lights[0].intensity: expected a non-negative number or a triple of them, got [1,-Infinity,1]"),
    (_set(["camera", "fov"], INF), "<dict>: camera.fov: expected a positive number, got Infinity"),
    (_set(["camera", "position"], [0, NAN, 4]), "<dict>: camera.position: expected three numbers, got [0,NaN,4]"),
    (_set(["film", "width"], NAN), "<dict>: film.width: expected an integer >= 1, got NaN"),
    (_set(["materials", "red", "kd"], NAN),
     "<dict>: materials.red.kd: expected a non-negative number or a triple of them, got NaN"),
    (_set(["objects", 0, "material"], NAN), "<dict>: objects[0].material: expected a string, got NaN"),
    (_set(["objects", 0, "transform"], [{"rotate": [0, 1, 0, NAN]}]),
     "<dict>: objects[0].transform[0].rotate[3]: expected a number, got NaN"),
    (_set(["objects", 0], {"type": "mesh", "vertices": [0, 0, 0, 1, 0, 0, 0, INF, 0], "indices": [0, 1, 2]}),
     "<dict>: objects[0].vertices[7]: expected a number, got Infinity"),
    (_set(["background"], NAN), "<dict>: background: expected a non-negative number or a triple of them, got NaN"),
])
def test_dict_nonfinite_refused(edit, message):
    scene = small_scene()
    edit(scene)
    with pytest.raises(lancer.LancerError) as info:
        lancer.load(scene)
    assert str(info.value) == message


def test_dict_nonfinite_does_not_modify_the_dict():
    scene = small_scene()
    scene["objects"][0]["radius"] = NAN
    with pytest.raises(lancer.LancerError):
        lancer.load(scene)
    assert math.isnan(scene["objects"][0]["radius"])


def test_dict_errors_name_the_dict():
    scene = small_scene()
    scene["objects"][0]["radius"] = -1
    with pytest.raises(lancer.LancerError) as info:
        lancer.load(scene)
    assert str(info.value) == "<dict>: objects[0].radius: expected a positive number, got -1"


# --- numbers beyond a float, and what is not a scene file ----------------------------

def test_dict_number_beyond_float_refused():
    scene = small_scene()
    scene["objects"][0]["radius"] = 1e39
    with pytest.raises(lancer.LancerError) as info:
        lancer.load(scene)
    assert str(info.value) == "<dict>: objects[0].radius: 1e+39 is beyond the range of a float (|x| <= 3.4e38)"
    scene["objects"][0]["radius"] = 3.4e38  # control: the largest float's neighbourhood loads
    assert lancer.load(scene).width == 8


def test_set_number_beyond_float_refused(lancer_cli):
    r = run_cli(lancer_cli, "info", "objects_negative_radius.json", "--set", "objects[0].radius=-1e300")
    assert (r.returncode, r.stderr) == (
        1, "lancer: objects_negative_radius.json: objects[0].radius: -1e+300 is beyond the range of a float "
        "(|x| <= 3.4e38)\n")
    # 1e400 overflows a double: taken as the bare word it is, which is not a number.
    r = run_cli(lancer_cli, "info", "objects_negative_radius.json", "--set", "objects[0].radius=1e400")
    assert (r.returncode, r.stderr) == (
        1, 'lancer: objects_negative_radius.json: objects[0].radius: expected a positive number, got "1e400"\n')


@pytest.mark.parametrize("path, problem", [("/dev/zero", "not a regular file"), ("meshes", "is a directory")])
def test_scene_that_is_not_a_file_refused(lancer_cli, path, problem):
    r = run_cli(lancer_cli, "info", path)
    assert (r.returncode, r.stderr, r.stdout) == (1, f"lancer: {path}: cannot open scene file: {problem}\n", "")

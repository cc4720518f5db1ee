"""The Python API against hostile input: every bad scene dict raises LancerError naming
its JSON path (never TypeError, RecursionError, ValueError or RuntimeError), numpy
scalars and arrays are numbers and vectors, render()'s keyword arguments are checked,
max_memory= bounds what a scene may take, and concurrent writes to one path leave one
complete image and report. Each refusal has a control that the same code accepts."""
import json
import threading

import numpy as np
import pytest

import lancer


def sphere_scene(**film):
    f = {"width": 16, "height": 12, "spp": 1}
    f.update(film)
    return {"lancer": 1, "film": f,
            "camera": {"type": "perspective", "position": [0, 0, 0], "look_at": [0, 0, -3], "fov": 60},
            "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 5}],
            "objects": [{"type": "sphere", "center": [0, 0, -3], "radius": 1}]}


def refused(scene, **kwargs):
    with pytest.raises(lancer.LancerError) as e:
        lancer.load(scene, **kwargs)
    return str(e.value)


def test_non_string_keys_name_the_object():
    s = sphere_scene()
    s["objects"][0][1] = 2
    assert refused(s) == "<dict>: objects[0]: expected string keys, got 1 (int)"
    s = sphere_scene()
    s[("a", "b")] = 1
    assert refused(s) == "<dict>: (root): expected string keys, got ('a', 'b') (tuple)"
    lancer.load(sphere_scene())  # control


@pytest.mark.parametrize("value, kind", [({"albedo"}, "set"), (b"albedo", "bytes"), (1j, "complex"),
                                         (object(), "object")])
def test_values_json_cannot_hold_name_their_path(value, kind):
    s = sphere_scene()
    s["film"]["aovs"] = value
    assert refused(s) == (f"<dict>: film.aovs: expected a JSON value (a dict, list, string, number, bool or None), "
                          f"got {kind}")
    s["film"]["aovs"] = ["albedo"]  # control: the list form
    assert lancer.load(s).width == 16


def nested(depth):
    root = node = {}
    for _ in range(depth - 1):
        node["x"] = {}
        node = node["x"]
    return root


def test_deep_nesting_is_refused_at_its_path_without_recursion():
    s = sphere_scene()
    s["film"] = nested(10_000)
    assert refused(s) == "<dict>: film" + ".x" * 511 + f": nested deeper than {lancer.MAX_DEPTH} levels"
    # Control: one level less passes the conversion and reaches the loader, which refuses
    # the film's unknown key "x" instead.
    s["film"] = nested(lancer.MAX_DEPTH - 1)
    assert "nested deeper" not in refused(s)


def test_deep_nesting_of_lists_too():
    deep = []
    for _ in range(10_000):
        deep = [deep]
    s = sphere_scene()
    s["objects"][0]["center"] = deep
    # objects, [0], center: three levels; the value at the 512th is refused.
    assert refused(s) == "<dict>: objects[0].center" + "[0]" * 509 + f": nested deeper than {lancer.MAX_DEPTH} levels"


def test_circular_reference_names_where_it_closes():
    s = sphere_scene()
    s["objects"][0]["center"] = s["objects"]
    assert refused(s) == "<dict>: objects[0].center: circular reference: the value contains itself"
    s = sphere_scene()
    s["objects"].append(s)
    assert refused(s) == "<dict>: objects[1]: circular reference: the value contains itself"
    # Control: one value used twice is not a cycle.
    s = sphere_scene()
    shared = [0, 0, -3]
    s["objects"] = [dict(s["objects"][0], center=shared), dict(s["objects"][0], center=shared, radius=0.5)]
    lancer.load(s)


def test_integer_beyond_a_double():
    s = sphere_scene(width=10 ** 5000)
    assert refused(s) == "<dict>: film.width: expected a finite number, got an integer too large for a double"
    s = sphere_scene()
    s["objects"][0]["radius"] = -(10 ** 400)
    assert refused(s) == "<dict>: objects[0].radius: expected a finite number, got an integer too large for a double"
    # Control: an integer beyond 64 bits but within a double reaches the loader's checks.
    s = sphere_scene()
    s["objects"][0]["radius"] = 10 ** 30
    assert lancer.load(s).width == 16


def test_non_finite_floats_still_name_their_path():
    s = sphere_scene()
    s["objects"][0]["radius"] = float("nan")
    assert refused(s) == "<dict>: objects[0].radius: expected a positive number, got NaN"
    s["objects"][0]["radius"] = np.float32("inf")
    assert refused(s) == "<dict>: objects[0].radius: expected a positive number, got Infinity"


def test_numpy_scalars_and_arrays_are_numbers_and_vectors():
    s = sphere_scene(width=np.int64(16), height=np.int32(12), spp=np.uint8(1), jitter=np.bool_(False))
    s["camera"]["position"] = np.zeros(3, dtype=np.float32)
    s["camera"]["look_at"] = np.array([0.0, 0.0, -3.0])
    s["camera"]["fov"] = np.float32(60)
    s["objects"][0]["center"] = np.array([0, 0, -3])
    s["objects"][0]["radius"] = np.float64(1)
    s["lights"][0]["intensity"] = np.array(5.0)  # a 0-d array is a scalar
    scene = lancer.load(s)
    assert (scene.width, scene.height) == (16, 12)
    image = scene.render(spp=np.int64(1), threads=np.int32(1))
    reference = lancer.load(sphere_scene(jitter=False)).render(spp=1, threads=1)
    assert np.array_equal(np.asarray(image), np.asarray(reference))
    assert np.asarray(image).max() > 0


@pytest.mark.parametrize("kwargs, message", [
    ({"spp": 0}, "render: spp: expected a positive integer, got 0"),
    ({"spp": -1}, "render: spp: expected a positive integer, got -1"),
    ({"spp": 1.5}, "render: spp: expected a positive integer, got 1.5"),
    ({"spp": True}, "render: spp: expected a positive integer, got True"),
    ({"spp": "4"}, "render: spp: expected a positive integer, got '4'"),
    ({"threads": -1}, "render: threads: expected 0 (every core) to 1024, got -1"),
    ({"threads": 10 ** 9}, "render: threads: expected 0 (every core) to 1024, got 1000000000"),
    ({"threads": 2 ** 40}, "render: threads: expected 0 (every core) to 1024, got 1099511627776"),
])
def test_render_arguments_are_checked(kwargs, message):
    scene = lancer.load(sphere_scene())
    with pytest.raises(lancer.LancerError) as e:
        scene.render(**kwargs)
    assert str(e.value) == message


def test_render_defaults_are_none():
    scene = lancer.load(sphere_scene(spp=2))
    assert scene.render().report["settings"]["spp"] == 2  # None: the film's spp
    assert scene.render(spp=3, threads=0).report["settings"]["spp"] == 3
    assert scene.render(spp=None, threads=None).report["settings"]["spp"] == 2


def test_native_render_guards_itself():
    native = lancer.load(sphere_scene())._native
    with pytest.raises(lancer.LancerError, match=r"^render: spp: expected a positive integer, got -1$"):
        native.render(spp=-1, threads=0, progress=None)
    with pytest.raises(lancer.LancerError, match=r"^threads: expected 0 \(every core\) to 1024, got 5000$"):
        native.render(spp=1, threads=5000, progress=None)


def test_max_memory_refuses_a_film_before_allocating_it():
    s = sphere_scene(width=2000, height=1500)
    # 3,000,000 pixels x (44 bytes of sums + 2 x 11 float channels) = 377.7 MiB.
    assert refused(s, max_memory="64M") == ("<dict>: film: the film (2000 x 1500, 11 channels) would need 377.7 MiB, "
                                            "more than the memory limit of 64.0 MiB")
    assert refused(s, max_memory=1 << 20).endswith("more than the memory limit of 1.0 MiB")
    assert lancer.load(s, max_memory="1G").width == 2000  # control


@pytest.mark.parametrize("value, shown", [("abc", "'abc'"), ("0", "'0'"), ("8X", "'8X'"), ("-1G", "'-1G'"),
                                          (0, "'0'"), ("", "''")])
def test_bad_max_memory(value, shown):
    assert refused(sphere_scene(), max_memory=value) == (
        f"load: max_memory: expected a memory size such as 512M, 8G or 1T, got {shown}")


def test_max_memory_of_a_wrong_type():
    assert refused(sphere_scene(), max_memory=1.5) == (
        "load: max_memory: expected a memory size such as 512M, 8G or 1T, or a number of bytes, got 1.5")


def test_concurrent_writes_to_one_path_leave_one_complete_image_and_report(tmp_path):
    scenes = [lancer.load(sphere_scene(width=64, height=48)) for _ in range(4)]
    for s in scenes:
        s.render(spp=1, threads=1)
    errors = []

    def write(scene):
        try:
            for _ in range(10):
                scene.write(tmp_path / "X.exr")
        except Exception as e:  # noqa: BLE001 - collected and reported below
            errors.append(e)

    threads = [threading.Thread(target=write, args=(s,)) for s in scenes]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["X.exr", "X.report.json"]  # no temporary left
    report = json.loads((tmp_path / "X.report.json").read_text())
    assert report["outputs"]["image"] == str(tmp_path / "X.exr")
    assert lancer.read_image(tmp_path / "X.exr").shape == (48, 64, 11)

"""scenes/quadrics.json (the seven quadrics of plugin quadrics) against a stored reference.

The reference: tests/reference/quadrics_96x72.npy holds R, G, B (float32, 72 x 96 x 3) of
the scene rendered at 96 x 72 with its default 8 spp; quadrics_96x72.exr is the same render
written by Scene.write, for people to look at. Both come from one render; regenerate them,
after a change meant to alter the image, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \
        tests/python/test_scene_quadrics.py --regenerate

Tolerance: the same build reproduces the reference bit for bit (measured: RMSE 0, max abs
0). The tolerance leaves room for other compilers, CPUs and Embree versions: rounding moves
hit points by ulps and may flip a sample across a silhouette or a shadow edge; at 8 spp one
flipped sample changes its pixel by up to 1/8 of the local contrast (~0.05 here), hence the
looser max abs. The control: hyperboloid1's c from 0.45 to 0.47 (its profile changes by
4%, one or two pixels at its rim at this size) must fall outside both; measured RMSE
6.1e-3 and max abs 0.25, 6x and 4x outside (printed with pytest -s).
"""
import json
import pathlib

import numpy as np

import lancer
from render_helpers import REPO, render
from reference_images import load_reference, main, max_abs, rmse

SCENE = REPO / "scenes" / "quadrics.json"
REFERENCE_NPY = REPO / "tests" / "reference" / "quadrics_96x72.npy"
REFERENCE_EXR = REPO / "tests" / "reference" / "quadrics_96x72.exr"
SETTINGS = ["film.width=96", "film.height=72"]
RMSE_TOL = 1e-3
MAX_ABS_TOL = 6e-2


def object_index(name):
    objects = json.loads(SCENE.read_text())["objects"]
    return next(i for i, o in enumerate(objects) if o.get("name") == name)


def reference():
    return load_reference(REFERENCE_NPY, (72, 96, 3))


def test_scene_loads_the_quadrics_plugin_and_every_kind():
    info = lancer.load(SCENE).info()
    plugins = {p["name"]: set(p["types"]) for p in info["plugins"]}
    assert plugins.get("quadrics") == {"quadric", "polygon"}, info["plugins"]
    kinds = {o["kind"] for o in json.loads(SCENE.read_text())["objects"] if o["type"] == "quadric"}
    assert kinds == {"ellipsoid", "cylinder", "cone", "paraboloid", "hyperbolic_paraboloid", "hyperboloid1",
                     "hyperboloid2"}


def test_matches_reference_image():
    ref = reference()
    img = render(SCENE, spp=None, overrides=SETTINGS)
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}, bit-exact {np.array_equal(np.asarray(img), ref)}")
    assert e_rmse < RMSE_TOL
    assert e_max < MAX_ABS_TOL


def test_reference_tolerance_catches_a_small_change():
    ref = reference()
    i = object_index("hyperboloid1")
    img = render(SCENE, spp=None, overrides=SETTINGS + [f"objects[{i}].c=0.47"])
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"hyperboloid1 c 0.45 -> 0.47: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse > RMSE_TOL
    assert e_max > MAX_ABS_TOL


def test_reference_exr_is_present():
    assert REFERENCE_EXR.exists() and REFERENCE_EXR.stat().st_size > 0


def regenerate():
    REFERENCE_NPY.parent.mkdir(parents=True, exist_ok=True)
    scene = lancer.load(SCENE, overrides=SETTINGS)
    img = scene.render()
    scene.write(REFERENCE_EXR)
    np.save(REFERENCE_NPY, np.asarray(img, np.float32))
    report = pathlib.Path(str(REFERENCE_EXR) + ".report.json")
    for stray in (report, REFERENCE_EXR.with_suffix(".report.json")):
        if stray.exists():
            stray.unlink()
    print(f"wrote {REFERENCE_EXR} and {REFERENCE_NPY}")


if __name__ == "__main__":
    main(regenerate)

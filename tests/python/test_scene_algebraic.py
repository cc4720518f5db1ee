"""scenes/torus.json, a brass torus standing on a floor beside a clay blob (four Wyvill
blobs), against a stored reference. It needs the algebraic and implicit plugins.

The reference: tests/reference/torus_96x72.exr is the CLI's render of scenes/torus.json at
96 x 72 and the scene's 4 spp (kept for people to look at); torus_96x72.npy holds its
R, G, B as a float32 72 x 96 x 3 array, which is what the test reads. Regenerate both,
after a change that is meant to alter the image, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \
        tests/python/test_scene_algebraic.py --regenerate
"""
import json
import math

import numpy as np
import pytest

import lancer
from render_helpers import REPO, render
from reference_images import load_reference, main, max_abs, regenerate_reference, rmse

SCENE = REPO / "scenes" / "torus.json"
REFERENCE_EXR = REPO / "tests" / "reference" / "torus_96x72.exr"
REFERENCE_NPY = REPO / "tests" / "reference" / "torus_96x72.npy"
SETTINGS = ["film.width=96", "film.height=72"]
SPP = 4

# Tolerance. The same build reproduces the reference bit for bit (measured: RMSE 0, max
# abs 0). The room is for other compilers, CPUs and Embree versions: the quartic is solved
# in double, but its ray comes in float and the blob's sphere tracing stops within its
# tolerance (1e-4), so a hit may move by ulps or by up to that tolerance and flip a sample
# across a silhouette (worth up to 1/4 of the local contrast at 4 spp, about 0.5 here),
# hence the loose max abs, while the RMSE over the 6912 pixels stays far below 1e-3
# unless the image changes. Measured controls (below): the torus's minor radius 0.30 ->
# 0.29 gives RMSE 1.35e-2 and max abs 0.31 (13x and 2.1x outside); the blobs' threshold
# 0.5 -> 0.47 gives RMSE 1.54e-2 and max abs 0.37 (15x and 2.5x outside).
RMSE_TOL = 1e-3
MAX_ABS_TOL = 0.15


def scene_dict():
    return json.loads(SCENE.read_text())


def object_named(d, name):
    return next(o for o in d["objects"] if o.get("name") == name)


def render_settings(scene):
    return render(lancer.load(scene, base_dir=str(REPO / "scenes"), overrides=SETTINGS), spp=SPP)


def reference():
    return load_reference(REFERENCE_NPY, (72, 96, 3))


def test_matches_reference_image():
    ref = reference()
    img = render_settings(SCENE)
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"torus reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}, bit-exact {np.array_equal(np.asarray(img), ref)}")
    assert e_rmse < RMSE_TOL
    assert e_max < MAX_ABS_TOL
    assert {"name": "algebraic", "types": ["torus"]} in img.report["plugins"]
    assert {"name": "implicit", "types": ["implicit"]} in img.report["plugins"]


@pytest.mark.parametrize("name,key,value", [("ring", "minor_radius", 0.29), ("blobs", "threshold", 0.47)])
def test_tolerance_catches_a_small_change(name, key, value):
    """Controls: a slightly thinner tube, or slightly fatter blobs, fall outside the tolerance."""
    ref = reference()
    d = scene_dict()
    object_named(d, name)[key] = value
    img = render_settings(d)
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"{name}.{key} = {value} vs reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse > RMSE_TOL
    assert e_max > MAX_ABS_TOL


def test_the_hole_is_open_and_the_tube_is_where_it_should_be():
    """Orthographic, down the torus's axis from 5 units: the centre pixel sees through the
    hole to the background; the pixels a major radius above and below the centre (15
    pixels of R / 15 each) meet the front of the tube at depth 5 - r exactly (to float)."""
    d = scene_dict()
    ring = object_named(d, "ring")
    R, r = ring["major_radius"], ring["minor_radius"]
    a = math.radians(35)  # the ring's rotation about +y takes its axis z to (sin a, 0, cos a)
    axis = np.array([math.sin(a), 0.0, math.cos(a)])
    centre = np.array([-1.1, 1.2, 0.0])
    eye = centre + 5 * axis
    pixel = R / 15
    d["camera"] = {"type": "orthographic", "position": eye.tolist(), "look_at": centre.tolist(), "up": [0, 1, 0],
                   "height": 41 * pixel}
    d["film"].update({"width": 41, "height": 41, "spp": 1, "jitter": False})
    img = render(lancer.load(d, overrides=[]), spp=1)
    alpha, depth = img.aovs["alpha"], img.aovs["depth"]
    assert alpha[20, 20] == 0.0
    for j in (5, 35):
        assert depth[j, 20] == pytest.approx(5 - r, abs=2e-5)
    assert alpha[20, 20 + 3] == 0.0 and alpha[20 - 3, 20] == 0.0  # well inside the hole (R - r = 9 px)


def test_reference_exr_is_present():
    assert REFERENCE_EXR.exists() and REFERENCE_EXR.stat().st_size > 0


def regenerate():
    regenerate_reference("scenes/torus.json", REFERENCE_EXR, REFERENCE_NPY, SPP, SETTINGS, (72, 96, 3))


if __name__ == "__main__":
    main(regenerate)

"""scenes/csg.json, a drilled, rounded block from a CSG tree, against a stored reference:
((box n sphere) - (three capped quadric cylinders, a union of unions)) - a corner sphere,
placed by the root's transform. It needs the csg and quadrics plugins.

The reference: tests/reference/csg_96x72.exr is the CLI's render of scenes/csg.json at
96 x 72 and the scene's 4 spp (kept for people to look at); csg_96x72.npy holds its
R, G, B as a float32 72 x 96 x 3 array, which is what the test reads. Regenerate both,
after a change that is meant to alter the image, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \
        tests/python/test_scene_csg.py --regenerate
"""
import json

import numpy as np
import pytest

import lancer
from render_helpers import REPO, render
from reference_images import load_reference, main, max_abs, regenerate_reference, rmse

SCENE = REPO / "scenes" / "csg.json"
REFERENCE_EXR = REPO / "tests" / "reference" / "csg_96x72.exr"
REFERENCE_NPY = REPO / "tests" / "reference" / "csg_96x72.npy"
SETTINGS = ["film.width=96", "film.height=72"]
SPP = 4

# Tolerance. The same build reproduces the reference bit for bit (measured: RMSE 0, max
# abs 0). The room is for other compilers, CPUs and Embree versions, where rounding moves
# a hit by ulps and may flip a sample across a silhouette or a drill's rim; at 4 spp one
# flipped sample is worth up to 1/4 of the local contrast (at most about 0.5 here), hence
# the loose max abs, while the RMSE over the 6912 pixels stays far below 1e-3 unless the
# image changes. Measured control (test_tolerance_catches_a_thinner_drill): the drills'
# radius 0.32 -> 0.30 gives RMSE 6.6e-3 and max abs 0.26, 6.6x and 1.7x outside.
RMSE_TOL = 1e-3
MAX_ABS_TOL = 0.15


def scene_dict():
    return json.loads(SCENE.read_text())


def with_drill(radius):
    """The scene with the three cylindrical drills' radius changed."""
    d = scene_dict()
    drills = d["objects"][1]["left"]["right"]
    for cyl in (drills["left"]["left"], drills["left"]["right"], drills["right"]):
        cyl["a"] = cyl["b"] = radius
        cyl["bounds"] = {"min": [-radius, -radius, -1.5], "max": [radius, radius, 1.5]}
    return d


def render_settings(scene):
    return render(lancer.load(scene, base_dir=str(REPO / "scenes"), overrides=SETTINGS), spp=SPP)


def reference():
    return load_reference(REFERENCE_NPY, (72, 96, 3))


def test_matches_reference_image():
    ref = reference()
    img = render_settings(SCENE)
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"csg reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}, bit-exact {np.array_equal(np.asarray(img), ref)}")
    assert e_rmse < RMSE_TOL
    assert e_max < MAX_ABS_TOL
    assert {"name": "csg", "types": ["csg"]} in img.report["plugins"]


def test_tolerance_catches_a_thinner_drill():
    """Control: drills of radius 0.30 instead of 0.32 must fall outside the tolerance."""
    ref = reference()
    img = render_settings(with_drill(0.30))
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"drill 0.30 vs reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse > RMSE_TOL
    assert e_max > MAX_ABS_TOL


def test_the_drills_go_through():
    """Looking straight down the vertical drill (orthographic, at the block's axis), the
    floor shows through the hole: the centre pixel is the floor (depth = distance to
    y = 0), the pixels beside the hole are the block's top (about 2 units nearer)."""
    d = scene_dict()
    d["objects"][1]["transform"] = [{"translate": [0, 1, 0]}]  # unrotated, on the floor
    d["camera"] = {"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1],
                   "height": 3.0}
    d["film"].update({"width": 31, "height": 31, "spp": 1, "jitter": False})
    img = render(lancer.load(d, overrides=[]), spp=1)
    depth = img.aovs["depth"]
    assert depth[15, 15] == pytest.approx(5.0, abs=1e-4)  # the floor, through the drill
    assert depth[15, 7] == pytest.approx(3.0, abs=1e-4)   # the top face beside it (x = -0.77)
    assert img.aovs["alpha"].min() == 1.0


def test_reference_exr_is_present():
    assert REFERENCE_EXR.exists() and REFERENCE_EXR.stat().st_size > 0


def regenerate():
    regenerate_reference("scenes/csg.json", REFERENCE_EXR, REFERENCE_NPY, SPP, SETTINGS, (72, 96, 3))


if __name__ == "__main__":
    main(regenerate)

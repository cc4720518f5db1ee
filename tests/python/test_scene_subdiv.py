"""scenes/subdiv.json: two Catmull-Clark shapes from the same 26-vertex control cage
(plugin "subdiv"): the left one tessellated adaptively on the limit surface (Bfr) with an
infinitely sharp crease loop around its top face, the right one smooth at uniform level 3
(Far), against a stored reference image.

The reference: tests/reference/subdiv_80x60.exr is the CLI's render of the scene at 80 x 60,
4 spp (kept for people to look at); subdiv_80x60.npy holds its R, G, B as float32 60 x 80 x 3,
which the test reads. Regenerate both, after a change meant to alter the image, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \
        tests/python/test_scene_subdiv.py --regenerate

Tolerance. The same build reproduces the render bit for bit (measured: RMSE 0, max abs 0).
The tolerance is room for other compilers, CPUs and OpenSubdiv builds, where rounding moves the
tessellated points by ulps and now and then flips a sample across an edge (at 4 spp one sample
is worth a quarter of the local contrast, hence the looser max abs). Measured controls: one of
the eight crease edges made semi-sharp (sharpness 3 instead of infinite) gives RMSE 4.3e-3 and
max abs 0.18, 4.3x and 9x outside; the smooth twin at level 2 instead of 3 gives RMSE 7.3e-3;
the crease loop removed gives RMSE 7.5e-2.
"""


from render_helpers import REPO, render
from reference_images import load_reference, main, max_abs, regenerate_reference, rmse

SCENE = REPO / "scenes" / "subdiv.json"
REFERENCE_EXR = REPO / "tests" / "reference" / "subdiv_80x60.exr"
REFERENCE_NPY = REPO / "tests" / "reference" / "subdiv_80x60.npy"
SETTINGS = ["film.width=80", "film.height=60"]
SPP = 4
RMSE_TOL = 1e-3
MAX_ABS_TOL = 2e-2


def reference():
    return load_reference(REFERENCE_NPY, (60, 80, 3))


def render_scene(extra=()):
    return render(SCENE, spp=SPP, overrides=SETTINGS + list(extra))


def test_subdiv_matches_reference():
    ref = reference()
    img = render_scene()
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"subdiv reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse < RMSE_TOL
    assert e_max < MAX_ABS_TOL
    assert img.report["plugins"] == [{"name": "subdiv", "types": ["subdiv"]}]
    alpha = img.aovs["alpha"]
    assert alpha[45:, :].min() == 1.0  # the floor fills the bottom of the frame


def test_subdiv_tolerance_catches_a_semi_sharp_crease_edge():
    """Control: one crease edge of sharpness 3 instead of infinite must fall outside the tolerance."""
    ref = reference()
    img = render_scene(["objects[1].creases[0][2]=3"])
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"crease edge sharpness 3 vs reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse > RMSE_TOL
    assert e_max > MAX_ABS_TOL


def test_subdiv_reference_exr_is_present():
    assert REFERENCE_EXR.exists() and REFERENCE_EXR.stat().st_size > 0


def regenerate():
    regenerate_reference(SCENE.relative_to(REPO), REFERENCE_EXR, REFERENCE_NPY, SPP, SETTINGS, (60, 80, 3))


if __name__ == "__main__":
    main(regenerate)

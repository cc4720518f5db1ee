"""scenes/teapot.json: the Newell teapot as 32 bicubic Bezier patches (plugin "patches",
type bezier_patch) on a floor, against a stored reference image.

The reference: tests/reference/teapot_80x60.exr is the CLI's render of the scene at 80 x 60,
4 spp (kept for people to look at); teapot_80x60.npy holds its R, G, B as float32 60 x 80 x 3,
which the test reads. Regenerate both, after a change meant to alter the image, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \
        tests/python/test_scene_teapot.py --regenerate

Tolerance. The same build reproduces the render bit for bit (measured: RMSE 0, max abs 0).
The tolerance is room for other compilers and CPUs, where rounding moves Newton's converged
hits by ulps and now and then flips a sample across a silhouette or a shadow edge (at 4 spp one
sample is worth a quarter of the local contrast, hence the looser max abs). Measured controls:
the bounding spheres coarsened from max_sphere_radius 0.05 to 0.5 (Newton then starts too far
from some roots and loses them near the silhouettes) gives RMSE 6.2e-3 and max abs 0.32, 6x
and 16x outside; 0.2 gives RMSE 1.9e-3, max abs 0.16; 0.1 is within (RMSE 2.7e-6, max abs
3e-4: the same hits, ulps apart); 0.01 is bit-identical to 0.05 (the default is converged);
newton false gives RMSE 3.6e-2.
"""


from render_helpers import REPO, render
from reference_images import load_reference, main, max_abs, regenerate_reference, rmse

SCENE = REPO / "scenes" / "teapot.json"
REFERENCE_EXR = REPO / "tests" / "reference" / "teapot_80x60.exr"
REFERENCE_NPY = REPO / "tests" / "reference" / "teapot_80x60.npy"
SETTINGS = ["film.width=80", "film.height=60"]
SPP = 4
RMSE_TOL = 1e-3
MAX_ABS_TOL = 2e-2


def reference():
    return load_reference(REFERENCE_NPY, (60, 80, 3))


def render_scene(extra=()):
    return render(SCENE, spp=SPP, overrides=SETTINGS + list(extra))


def test_teapot_matches_reference():
    ref = reference()
    img = render_scene()
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"teapot reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse < RMSE_TOL
    assert e_max < MAX_ABS_TOL
    assert img.report["plugins"] == [{"name": "patches", "types": ["bezier_patch"]}]
    # the teapot covers a good part of the frame, and the floor the rest of the bottom
    alpha = img.aovs["alpha"]
    assert alpha[45:, :].min() == 1.0


def test_teapot_tolerance_catches_coarser_spheres():
    """Control: max_sphere_radius 0.5 instead of 0.05 must fall outside the tolerance."""
    ref = reference()
    img = render_scene(["objects[1].max_sphere_radius=0.5"])
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"max_sphere_radius 0.5 vs reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse > RMSE_TOL
    assert e_max > MAX_ABS_TOL


def test_teapot_reference_exr_is_present():
    assert REFERENCE_EXR.exists() and REFERENCE_EXR.stat().st_size > 0


def regenerate():
    regenerate_reference(SCENE.relative_to(REPO), REFERENCE_EXR, REFERENCE_NPY, SPP, SETTINGS, (60, 80, 3))


if __name__ == "__main__":
    main(regenerate)

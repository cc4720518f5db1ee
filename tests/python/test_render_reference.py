"""Determinism, a stored reference image, and the three shading modes.

The reference: tests/reference/whitted_96x72.exr is the CLI's render of
scenes/whitted.json at 96 x 72, 16 spp (kept for people to look at); whitted_96x72.npy
holds its R, G, B as a float32 72 x 96 x 3 array, which is what the test reads (numpy
only: the venv has no OpenImageIO bindings). Regenerate both, after a change that is
meant to alter the image, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \
        tests/python/test_render_reference.py --regenerate

which runs `lancer render scenes/whitted.json -o tests/reference/whitted_96x72.exr
--set film.width=96 --set film.height=72 --spp 16` and converts the EXR's R, G, B bit for
bit into the .npy with `oiiotool` (openimageio-tools; see read_exr_rgb).
"""
import math

import numpy as np

import lancer
from render_helpers import REPO, TopDownOrtho, effect, render
from reference_images import load_reference, main, max_abs, regenerate_reference, rmse

WHITTED = REPO / "scenes" / "whitted.json"
REFERENCE_EXR = REPO / "tests" / "reference" / "whitted_96x72.exr"
REFERENCE_NPY = REPO / "tests" / "reference" / "whitted_96x72.npy"
REFERENCE_SETTINGS = ["film.width=96", "film.height=72"]
REFERENCE_SPP = 16

# Tolerance against the reference. The same build reproduces it bit for bit (measured:
# RMSE 0, max abs 0); the tolerance is room for other compilers, CPUs and Embree
# versions, where float rounding (fused multiply-adds, vectorised math, a different BVH
# traversal order for ties) moves hit points by ulps and now and then flips a sample
# across an edge or into total internal reflection. At 16 spp one flipped sample is worth
# up to ~1/16 of the local contrast in its pixel, hence the looser max abs; RMSE over
# the 6912 pixels stays far below 1e-3 unless the image really changes. Measured
# control: the glass's ior 1.5 -> 1.45, barely visible, gives RMSE 2.2e-2 and max abs
# 0.47, 20x and 47x outside.
RMSE_TOL = 1e-3
MAX_ABS_TOL = 1e-2


# --- determinism -----------------------------------------------------------------------
DET = ["film.width=64", "film.height=48"]


def test_render_is_deterministic_across_threads_and_runs():
    scene = lancer.load(WHITTED, overrides=DET)
    a = render(scene, spp=2, threads=1)
    b = render(scene, spp=2, threads=2)
    c = render(scene, spp=2, threads=2)
    assert a.shape == (48, 64, 3)
    assert np.array_equal(np.asarray(a), np.asarray(b))
    assert np.array_equal(np.asarray(b), np.asarray(c))
    for aov in ("alpha", "albedo", "normal", "depth"):
        assert np.array_equal(a.aovs[aov], b.aovs[aov]), aov
    assert a.report["rays"] == b.report["rays"]
    # a freshly loaded scene gives the same image too
    d = render(lancer.load(WHITTED, overrides=DET), spp=2, threads=2)
    assert np.array_equal(np.asarray(a), np.asarray(d))


def test_seed_changes_the_image():
    a = render(WHITTED, spp=2, overrides=DET)
    b = render(WHITTED, spp=2, overrides=DET + ["film.seed=1"])
    diff = np.abs(np.asarray(a) - np.asarray(b))
    assert diff.max() > 1e-3
    assert np.count_nonzero(diff.max(axis=2) > 0) > 0.1 * diff.shape[0] * diff.shape[1]
    # only the sampling changes (2 spp is noisy, but the image's mean barely moves)
    ma, mb = float(np.mean(a)), float(np.mean(b))
    print(f"seed 0 vs 1: RMSE {rmse(a, b):.3g}, means {ma:.4f} / {mb:.4f}")
    assert abs(ma - mb) < 0.02 * ma


# --- reference image -------------------------------------------------------------------
def reference():
    return load_reference(REFERENCE_NPY, (72, 96, 3))


def render_reference_settings(extra=()):
    return render(WHITTED, spp=REFERENCE_SPP, overrides=REFERENCE_SETTINGS + list(extra))


def test_matches_reference_image():
    ref = reference()
    img = render_reference_settings()
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}, bit-exact {np.array_equal(np.asarray(img), ref)}")
    assert e_rmse < RMSE_TOL
    assert e_max < MAX_ABS_TOL


def test_reference_tolerance_catches_a_small_change():
    """Control: glass ior 1.45 instead of 1.5 must fall outside the tolerance."""
    ref = reference()
    img = render_reference_settings(["materials.glass.ior=1.45"])
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"ior 1.45 vs reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse > RMSE_TOL
    assert e_max > MAX_ABS_TOL


def test_reference_exr_is_present():
    # the EXR is for people; make sure it is committed beside the .npy
    assert REFERENCE_EXR.exists() and REFERENCE_EXR.stat().st_size > 0


# --- flat, gouraud, phong ----------------------------------------------------------------
def icosphere(subdivisions=1):
    """Unit icosphere: vertices (n x 3), triangles (m x 3), counter-clockwise from outside."""
    t = (1 + math.sqrt(5)) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [tuple(np.array(v) / np.linalg.norm(v)) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        cache, new_faces = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = (np.array(verts[a]) + np.array(verts[b])) / 2
                verts.append(tuple(m / np.linalg.norm(m)))
                cache[key] = len(verts) - 1
            return cache[key]

        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new_faces
    return np.array(verts, float), np.array(faces, int)


VERTS, FACES = icosphere(1)  # 80 facets
SCAM = TopDownOrtho(64, 64, 2.4)  # looking down -y at the unit sphere at the origin


def sphere_mesh_scene(shading, lights):
    return {
        "lancer": 1,
        "camera": SCAM.camera(),
        "film": SCAM.film(),
        "integrator": {"type": "whitted", "max_depth": 2},
        "lights": lights,
        "materials": {"shiny": {"type": "phong", "kd": 0.4, "ks": 0.5, "shininess": 40}},
        "objects": [{"type": "mesh", "name": "ico", "material": "shiny", "shading": shading,
                     "vertices": VERTS.ravel().tolist(), "indices": FACES.ravel().tolist(),
                     "normals": VERTS.ravel().tolist()}],
    }


def facet_map():
    """For every pixel, the facet its (straight down) centre ray meets first and the
    smallest barycentric coordinate there (how deep inside the facet), -1 for a miss."""
    facet = -np.ones((SCAM.height, SCAM.width), int)
    depth = np.zeros((SCAM.height, SCAM.width))
    a, b, c = VERTS[FACES[:, 0]], VERTS[FACES[:, 1]], VERTS[FACES[:, 2]]
    for j in range(SCAM.height):
        for i in range(SCAM.width):
            x, z = SCAM.world(i, j)
            o, d = np.array([x, 5.0, z]), np.array([0, -1.0, 0])
            e1, e2 = b - a, c - a
            p = np.cross(d, e2)
            det = np.einsum("ij,ij->i", e1, p)
            ok = np.abs(det) > 1e-12
            inv = np.where(ok, 1 / np.where(ok, det, 1), 0)
            s = o - a
            u = np.einsum("ij,ij->i", s, p) * inv
            q = np.cross(s, e1)
            v = (q @ d) * inv
            t = np.einsum("ij,ij->i", e2, q) * inv
            hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
            if hit.any():
                k = np.argmin(np.where(hit, t, np.inf))
                facet[j, i] = k
                depth[j, i] = min(u[k], v[k], 1 - u[k] - v[k])
    return facet, depth


FACETS, INSIDE = facet_map()


def test_flat_shading_is_constant_within_a_facet():
    # under a directional light and an orthographic camera the light direction, the view
    # direction and the facet normal are all constant over a facet: so is flat shading
    lights = [{"type": "directional", "direction": [-0.3, -1, -0.4], "intensity": 3}]
    flat = np.asarray(render(sphere_mesh_scene("flat", lights)))[..., 0]
    smooth = np.asarray(render(sphere_mesh_scene("phong", lights)))[..., 0]
    checked = 0
    for k in np.unique(FACETS[FACETS >= 0]):
        pix = np.argwhere((FACETS == k) & (INSIDE > 0.08))
        if len(pix) < 2:
            continue
        vals = flat[pix[:, 0], pix[:, 1]]
        assert vals.max() - vals.min() <= 1e-6 * max(vals.max(), 1e-3), (k, vals.min(), vals.max())
        checked += 1
    assert checked >= 20
    # control: interpolated normals vary within the same facets
    k = np.bincount(FACETS[(FACETS >= 0) & (INSIDE > 0.08)]).argmax()
    pix = np.argwhere((FACETS == k) & (INSIDE > 0.08))
    vals = smooth[pix[:, 0], pix[:, 1]]
    assert vals.max() - vals.min() > 1e-3


def test_gouraud_differs_from_phong_in_a_highlight():
    lights = [{"type": "point", "position": [0.5, 3, 0.3], "intensity": 12}]
    phong_img = render(sphere_mesh_scene("phong", lights))
    gouraud_img = render(sphere_mesh_scene("gouraud", lights))
    p, g = np.asarray(phong_img)[..., 0], np.asarray(gouraud_img)[..., 0]
    # the brightest phong pixel well inside a facet: the highlight
    interior = (FACETS >= 0) & (INSIDE > 0.1)
    j, i = np.unravel_index(np.argmax(np.where(interior, p, -1)), p.shape)
    print(f"highlight pixel ({i}, {j}): phong {p[j, i]:.4f} gouraud {g[j, i]:.4f}")
    assert abs(p[j, i] - g[j, i]) > 0.1 * p[j, i]
    # both modes agree where the lighting is smooth enough to be interpolated: far from
    # the highlight, on the same facets, they stay within a few percent on average
    far = interior & (p < 0.3 * p[j, i]) & (p > 0.02)
    assert np.median(np.abs(p[far] - g[far]) / p[far]) < 0.1
    e = effect(gouraud_img.report, "gouraud_vertex_lighting")
    assert e["runs"] is True and "ico" in e["why"]
    assert effect(phong_img.report, "gouraud_vertex_lighting")["runs"] is False
    # gouraud shadow-tests the vertices: up to three shadow rays per camera ray that hits
    # the mesh (none for a vertex facing away from the light), phong at most one
    hits = int(np.count_nonzero(gouraud_img.aovs["alpha"]))
    print(f"shadow rays: phong {phong_img.report['rays']['shadow']}, gouraud {gouraud_img.report['rays']['shadow']}, "
          f"mesh pixels {hits}")
    assert phong_img.report["rays"]["shadow"] <= hits < gouraud_img.report["rays"]["shadow"] <= 3 * hits


def test_gouraud_on_a_sphere_falls_back_to_phong():
    scene = {
        "lancer": 1,
        "camera": SCAM.camera(),
        "film": SCAM.film(),
        "lights": [{"type": "point", "position": [0.5, 3, 0.3], "intensity": 12}],
        "materials": {"shiny": {"type": "phong", "kd": 0.4, "ks": 0.5, "shininess": 40}},
        "objects": [{"type": "sphere", "name": "ball", "center": [0, 0, 0], "radius": 1, "material": "shiny",
                     "shading": "gouraud"}],
    }
    info = lancer.load(scene).info()
    notes = [n for n in info["notes"] if "ball" in n]
    assert notes and "falls back to phong" in notes[0], info["notes"]
    e = effect(info, "gouraud_vertex_lighting")
    assert e["runs"] is False and "fall back to phong" in e["why"]
    # and it renders exactly as phong shading does
    scene["objects"][0]["shading"] = "phong"
    a, b = render(lancer.load(scene)), render(scene)
    scene["objects"][0]["shading"] = "gouraud"
    c = render(scene)
    assert np.array_equal(np.asarray(a), np.asarray(c)) and np.array_equal(np.asarray(a), np.asarray(b))
    assert lancer.load(dict(scene, objects=[dict(scene["objects"][0], shading="phong")])).info()["notes"] == []


# --- regeneration ----------------------------------------------------------------------
def regenerate():
    regenerate_reference("scenes/whitted.json", REFERENCE_EXR, REFERENCE_NPY, REFERENCE_SPP,
                         ["film.width=96", "film.height=72"], (72, 96, 3))


if __name__ == "__main__":
    main(regenerate)

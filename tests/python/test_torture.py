"""The torture suite (issue 11): every scene in tests/torture/ renders, through the command
line in a process of its own (a crash is a failed test, not a dead pytest), with exit 0,
an image, no NaN/Inf sample and no invalid ray in its report. Where the geometry allows,
an analytic check too. docs/torture.md lists the scenes, what each found, and how to add
one.

Most scenes use an orthographic camera with a pixel of one world unit (or a power of two)
whose pixel centres sit on integer coordinates (no jitter, 1 spp): silhouettes and face
planes placed on integers then meet camera rays exactly, tangentially or in the plane.
The coverage of such a shape is known up to the pixels whose centre lies exactly on the
boundary, which may go either way: the checks allow exactly those."""
import json
import os
import pathlib
import re
import subprocess

import numpy as np
import pytest

import lancer

REPO = pathlib.Path(__file__).resolve().parents[2]
TORTURE = REPO / "tests" / "torture"
SCENES = sorted(p.stem for p in TORTURE.glob("*.json"))

# Scenes the loader refuses, rightly, with this one line (after "lancer: FILE: ").
REFUSED = {
    # An up along the view direction leaves the camera's roll undefined: any choice would
    # be an arbitrary rotation of the image. The loader names the key; a nearly parallel
    # up (up_nearly_parallel*.json) renders.
    "up_parallel": "camera.up: up is parallel to the view direction",
}

# The grazing scenes are rendered under whitted (their own) and under path too.
PATH_TOO = [s for s in SCENES if s.startswith("grazing_")]


@pytest.fixture(scope="module")
def env(build_dir):
    return dict(os.environ, LANCER_PLUGIN_PATH=str(build_dir / "tests" / "plugins"))


@pytest.fixture(scope="module")
def rendered(lancer_cli, env, tmp_path_factory):
    """rendered(name, *extra): renders tests/torture/NAME.json once per module and set of
    extra arguments (tests share the renders: the suite's time is mostly process starts);
    returns (image path, report) after the suite's invariants: exit 0, an image, no
    NaN/Inf, no invalid ray."""
    out_dir = tmp_path_factory.mktemp("torture")
    done = {}

    def get(name, *extra):
        key = (name,) + extra
        if key not in done:
            image = out_dir / f"{name}_{len(done)}.exr"
            r = subprocess.run([str(lancer_cli), "render", str(TORTURE / f"{name}.json"), "-o", str(image),
                                "--threads", "2", *extra], env=env, capture_output=True, text=True, timeout=120)
            assert r.returncode == 0, (r.returncode, r.stderr)
            assert image.is_file()
            done[key] = (image, json.loads(image.with_suffix(".report.json").read_text()))
        image, report = done[key]
        assert report["nonfinite_samples"] == 0, report["rays"]
        assert report["rays"]["invalid_rejected"] == 0, report["rays"]
        return image, report

    return get


def alpha(image):
    return np.asarray(lancer.read_image(str(image), ["A"]))[..., 0]


def lattice(n):
    """Offsets (x, y), in pixels, from the scene's centre of the pixel centres of an n x n
    orthographic film made as tests/torture's scenes make it (the camera half a pixel up
    and right of that centre): column i at x = i + 1 - n/2, row j (from the top) at
    y = n/2 - j."""
    j, i = np.mgrid[0:n, 0:n].astype(float)
    return i + 1 - n / 2, n / 2 - j


def check_disc(a, x, y, r, window):
    """Coverage of a disc of radius r (pixels) at the origin: every centre strictly inside
    is hit, none outside it within `window` is, and the centres on the circle (tangent
    rays) may go either way."""
    d2 = x * x + y * y
    inside, on = d2 < r * r, d2 == r * r
    ring = (d2 > r * r) & (d2 <= window * window)
    assert on.sum() > 0  # the scene does aim tangent rays
    assert a[inside].min() == 1, np.argwhere(inside & (a == 0))
    assert a[ring].max() == 0, np.argwhere(ring & (a > 0))


@pytest.mark.parametrize("name", [s for s in SCENES if s not in REFUSED])
def test_torture_scene_renders_finite(rendered, name):
    image, report = rendered(name)
    a = alpha(image)
    rgb = np.asarray(lancer.read_image(str(image), ["R", "G", "B"]))
    assert np.isfinite(rgb).all()
    check = ANALYTIC.get(name)
    if check:
        check(a, report, image)


@pytest.mark.parametrize("name", PATH_TOO)
def test_grazing_scenes_under_path(rendered, name):
    rendered(name, "--set", "integrator.type=path", "--spp", "2")


FAR_GRAZING = [s for s in SCENES if s.startswith(("far_1e5_grazing_", "far_1e7_grazing_"))]


@pytest.mark.parametrize("name", FAR_GRAZING)
def test_far_grazing_scenes_match_near_ones(rendered, name):
    """A grazing scene moved 1e5 from the origin (ulp 0.0078), or scaled by 32 and moved
    1e7 (ulp 1), covers what it covers at the origin, but for pixels on a silhouette or
    in a face plane in the scene at the origin (whose 3x3 neighbourhood there holds both
    hits and misses): those rays are decided by rounding either way."""
    near_name = name[len("far_1e5_"):]  # as long as "far_1e7_"
    far_image, _ = rendered(name)
    near_image, _ = rendered(near_name)
    far, near = alpha(far_image), alpha(near_image)
    padded = np.pad(near, 1, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, (3, 3))
    boundary = (windows.min(axis=(2, 3)) == 0) & (windows.max(axis=(2, 3)) == 1)
    differ = far != near
    assert not (differ & ~boundary).any(), np.argwhere(differ & ~boundary)
    assert differ.sum() <= 0.06 * near.sum()


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_refused_scene_gives_one_line(lancer_cli, env, out_dir, name):
    scene = TORTURE / f"{name}.json"
    image = out_dir / f"{name}.exr"
    r = subprocess.run([str(lancer_cli), "render", str(scene), "-o", str(image)], env=env, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 1
    assert r.stderr == f"lancer: {scene}: {REFUSED[name]}\n"
    assert not image.exists()
    with pytest.raises(lancer.LancerError, match=re.escape(REFUSED[name])):
        lancer.load(str(scene))


# --- analytic checks -----------------------------------------------------------------------

def grazing_sphere(a, report, image):
    # Radius 5 pixels: x^2 + y^2 = 25 has 12 integer solutions, each a ray tangent to the
    # sphere. 69 centres lie strictly inside.
    x, y = lattice(32)
    check_disc(a, x, y, 5, 7)
    assert 69 <= a.sum() <= 81


def grazing_curves(a, report, image):
    # The round linear tube of radius 2 from (-10, 8) to (10, 8) (a cylinder with sphere
    # caps, Embree's round linear curve): centres nearer than 2 to the segment are hit, none
    # farther within 3; 44 centres lie at exactly 2 (tangent rays). Rows above y = 5 only
    # (the other curves lie below).
    x, y = lattice(32)
    dx = np.maximum(abs(x) - 10, 0)
    d2 = dx * dx + (y - 8) ** 2
    upper = y > 5
    assert (upper & (d2 == 4)).sum() == 44
    assert a[upper & (d2 < 4)].min() == 1
    assert a[upper & (d2 > 4) & (d2 <= 9)].max() == 0


def far(a, report, image):
    # Radius 10 pixels, 1e5 or 1e7 units from the origin: 305 centres strictly inside,
    # 12 on the circle; the other objects lie beyond 10.5 pixels.
    x, y = lattice(32)
    check_disc(a, x, y, 10, 10.5)


def csg_empty(a, report, image):
    # A - A, A minus A as a mesh and two boxes meeting in one face: nothing at all.
    assert a.max() == 0


def csg_faces(a, report, image):
    # Each of the four is the box [-6, 6]^2 seen from the front, its side faces in the
    # planes of pixel centres: centres inside are hit, none outside.
    x, y = lattice(32)
    inside = (abs(x) < 6) & (abs(y) < 6)
    outside = (abs(x) > 6) | (abs(y) > 6)
    assert a[inside].min() == 1
    assert a[outside].max() == 0


def camera_inside_sphere(a, report, image):
    # Every ray from inside sees the inside of the sphere, at camera depth 2 cos(theta)
    # (the centre pixel looks straight at it), with the normal facing the camera.
    assert a.min() == 1
    depth = np.asarray(lancer.read_image(str(image), ["Z"]))[..., 0]
    assert abs(depth[16, 16] - 2) < 1e-3 and depth.min() > 0 and depth.max() <= 2 + 1e-4
    normal_z = np.asarray(lancer.read_image(str(image), ["N.Z"]))[..., 0]
    assert normal_z[16, 16] > 0.999
    rgb = np.asarray(lancer.read_image(str(image), ["R", "G", "B"]))
    assert rgb.min() > 0  # lit from inside


def covered(a, report, image):
    assert a.min() == 1


def deep_mirror(a, report, image):
    # Weight 1 all the way: most camera rays run all 10,000 segments (those that meet the
    # lamp stop there).
    assert report["rays"]["reflection"] > 0.5 * 9999 * report["rays"]["camera"]


def empty_grid(a, report, image):
    # The camera sits in a vdb medium with no voxel at all: every ray's transmittance is
    # exactly 1, so the sky rows are the background itself, and no density was looked up
    # (nothing to count but the medium's effect, which still runs).
    rgb = np.asarray(lancer.read_image(str(image), ["R", "G", "B"]))
    assert np.abs(rgb[:4] - np.array([0.2, 0.3, 0.4], dtype=np.float32)).max() < 1e-6
    assert any(e["name"] == "media" and e["runs"] for e in report["effects"])


ANALYTIC = {
    "volume_empty_grid": empty_grid,
    "grazing_sphere": grazing_sphere,
    "grazing_curves": grazing_curves,
    "far_1e5": far,
    "far_1e7": far,
    "csg_coincident_empty": csg_empty,
    "csg_coincident_faces": csg_faces,
    "camera_inside_sphere": camera_inside_sphere,
    "camera_inside_objects": covered,
    "depth_10000_whitted_mirror": deep_mirror,
}


def test_analytic_checks_name_existing_scenes():
    assert set(ANALYTIC) <= set(SCENES)
    assert set(REFUSED) <= set(SCENES)


# --- the control: the counter counts ---------------------------------------------------------

@pytest.mark.parametrize("radiance, aov, per_hit", [("nan", "finite", 1), ("-inf", "finite", 1),
                                                     ("finite", "nan", 1),
                                                     ("nan", "nan", 2), ("finite", "finite", 0)])
def test_nonfinite_counter_counts(lancer_cli, env, out_dir, radiance, aov, per_hit):
    """grazing_sphere under the test-only integrator test_nonfinite
    (tests/plugin/test_nonfinite.cpp), which returns NaN or Inf on every hit: the report
    counts one non-finite sample per hit and bad part (radiance; the AOVs), and the film
    holds zeros there. The torture suite's zero is therefore a real zero."""
    scene = json.loads((TORTURE / "grazing_sphere.json").read_text())
    scene["integrator"] = {"type": "test_nonfinite", "radiance": radiance, "aov": aov}
    path = out_dir / "control.json"
    path.write_text(json.dumps(scene))
    image = out_dir / "control.exr"
    r = subprocess.run([str(lancer_cli), "render", str(path), "-o", str(image), "--threads", "2"], env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    report = json.loads(image.with_suffix(".report.json").read_text())
    hits = int(alpha(image).sum())
    assert 69 <= hits <= 81
    assert report["nonfinite_samples"] == per_hit * hits
    rgb = np.asarray(lancer.read_image(str(image), ["R", "G", "B"]))
    assert np.isfinite(rgb).all()
    if radiance != "finite":
        assert rgb[..., 1].max() == 0  # the bad sample was zeroed, not kept
    else:
        assert rgb[..., 1].max() == 1

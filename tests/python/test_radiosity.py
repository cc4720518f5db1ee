"""Radiosity (plugin radiosity): the two scenes against stored references, the diffuse Cornell
box against the path tracer, the bake's reuse across cameras, the pass turned down when no
integrator shows it, and the light map written as EXR.

The references: tests/reference/radiosity_*.exr are the CLI's renders; the .npy files hold
their R, G, B. Regenerate them, after a change meant to alter the images, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \\
        tests/python/test_radiosity.py --regenerate

The bake is deterministic (every form factor's samples are seeded by its pair of elements,
and the solvers sum in a fixed order), so the same build reproduces each image bit for bit;
the tolerances are room for other compilers and CPUs.
"""
import json
import os
import subprocess

import numpy as np
import pytest

import lancer
from reference_images import SceneCases, main
from render_helpers import REPO, render

# name: (scene, settings, spp, rmse tolerance, control settings)
CASES = {
    "cornell": ("cornell_radiosity.json", ["film.width=64", "film.height=64"], 2, 2e-3,
                # the white walls' reflectance 0.725 -> 0.7 (red channel): RMSE 5.4e-3
                ["materials.white.reflectance=[0.7, 0.71, 0.68]"]),
    "room": ("room_radiosity.json", ["film.width=80", "film.height=60"], 2, 2e-3,
             # the plaster's reflectance 0.78 -> 0.75: RMSE 8.1e-3
             ["materials.plaster.reflectance=[0.75, 0.76, 0.72]"]),
}
SCENES = SceneCases("radiosity", CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_radiosity_scene_matches_reference(name):
    img = SCENES.check_reference(name)
    assert img.report["nonfinite_samples"] == 0
    [p] = img.report["passes"]
    assert p["type"] == "radiosity" and p["result"]["converged"]


@pytest.mark.parametrize("name", sorted(CASES))
def test_radiosity_scene_tolerance_catches_a_small_change(name):
    SCENES.check_control(name)


def lit_surface_means(img, reference):
    """Each channel's mean over the pixels that do not see the light: both renderers show
    its emission exactly, and its pixels (51-65% of the whole image's mean) would dilute
    the comparison; its anti-aliased edge, with its neighbours, is left out too."""
    ref = np.asarray(reference, np.float64)[..., :3]
    light = ref.max(-1) > 1.0
    near = light.copy()
    near[1:] |= light[:-1]
    near[:-1] |= light[1:]
    near[:, 1:] |= light[:, :-1]
    near[:, :-1] |= light[:, 1:]
    keep = ~near
    return np.asarray(img, np.float64)[..., :3][keep].mean(axis=0)


def test_diffuse_cornell_box_matches_the_path_tracer():
    """The radiosity bake of scenes/cornell_radiosity.json against `path` on the same
    (diffuse) box, converged (max_depth 100, 1024 spp): the means of the lit surfaces (the
    light's pixels left out) agree within 1% per channel (measured at 64 x 64: about -0.8%;
    benchmarks/radiosity has the same at 128 x 128). The radiosity render takes 64 spp too,
    so that the edges' anti-aliasing is not part of the error. Control: walls of reflectance
    0.70 instead of 0.725 in the bake are 2-4% off."""
    size = ["film.width=64", "film.height=64", "film.aovs=[]"]
    path = render(REPO / "scenes" / "cornell.json", spp=1024, overrides=size + ["integrator.max_depth=100"])
    reference = lit_surface_means(path, path)
    baked = lit_surface_means(render(REPO / "scenes" / "cornell_radiosity.json", spp=64, overrides=size), path)
    print("path", reference, "radiosity", baked, "relative", baked / reference - 1)
    assert np.all(np.abs(baked / reference - 1) < 0.01)
    darker = lit_surface_means(render(REPO / "scenes" / "cornell_radiosity.json", spp=64,
                                      overrides=size + ["materials.white.reflectance=[0.7, 0.685, 0.655]"]), path)
    assert np.any(np.abs(darker / reference - 1) > 0.01)


@pytest.fixture
def env(tmp_path):
    return dict(os.environ, LANCER_CACHE_DIR=str(tmp_path / "cache"))


def render_cli(lancer_cli, env, tmp_path, name, *settings, scene="room_radiosity.json"):
    out = tmp_path / (name + ".exr")
    args = [str(lancer_cli), "render", str(REPO / "scenes" / scene), "-o", str(out), "--set", "film.width=32",
            "--set", "film.height=24", "--set", "film.spp=1"]
    for s in settings:
        args += ["--set", s]
    proc = subprocess.run(args, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads((tmp_path / (name + ".report.json")).read_text()), out


def test_a_walkthrough_reuses_one_bake(lancer_cli, env, tmp_path):
    """Three camera positions through the room: the first bakes, the others read the bake
    back (same key, same figures). Control: a changed wall colour bakes again."""
    first, _ = render_cli(lancer_cli, env, tmp_path, "a")
    [p] = first["passes"]
    assert p["reused"] is False and p["result"]["elements"] > 1000
    keys = {p["key"]}
    for i, (position, look_at) in enumerate([([1.0, 1.6, 4.5], [3.0, 0.8, 2.0]), ([3.0, 2.4, 0.3], [3.0, 0.5, 3.0])]):
        again, _ = render_cli(lancer_cli, env, tmp_path, f"walk{i}", f"camera.position={position}",
                              f"camera.look_at={look_at}")
        [q] = again["passes"]
        assert q["reused"] is True, q
        assert q["result"] == p["result"]  # the figures of the bake, read back with it
        assert q["seconds"] < p["seconds"] / 5
        keys.add(q["key"])
    assert len(keys) == 1
    changed, _ = render_cli(lancer_cli, env, tmp_path, "c", "materials.plaster.reflectance=0.5")
    assert changed["passes"][0]["reused"] is False and changed["passes"][0]["key"] not in keys


def test_pass_does_not_run_when_no_integrator_shows_it(lancer_cli, env, tmp_path):
    report, _ = render_cli(lancer_cli, env, tmp_path, "w", "integrator.type=whitted")
    assert report["passes"] == []
    entry = next(e for e in report["effects"] if e["name"] == "pass passes[0]")
    assert entry["runs"] is False
    assert entry["why"] == "the integrator does not show a radiosity bake (the 'radiosity' integrator does)"


def test_light_map_is_written_as_exr(lancer_cli, env, tmp_path):
    lm = tmp_path / "cornell_lightmap.exr"
    report, _ = render_cli(lancer_cli, env, tmp_path, "l", f"passes[0].lightmap.file=\"{lm}\"",
                           "passes[0].lightmap.width=256", scene="cornell_radiosity.json")
    size = report["passes"][0]["result"]["lightmap"]
    atlas = np.asarray(lancer.read_image(str(lm), ["R", "G", "B"]))
    assert atlas.shape == (size["height"], size["width"], 3) and size["width"] == 256
    assert np.all(np.isfinite(atlas)) and atlas.mean() > 0
    # The gutters are filled (push-pull): no texel of the atlas is left at exactly zero but
    # those of the light's own chart (it reflects nothing: its bake is 0).
    assert np.mean(np.all(atlas == 0, axis=-1)) < 0.02


def test_a_scene_with_nothing_to_bake_fails_with_one_line(lancer_cli, env, tmp_path):
    scene = {"lancer": 1, "film": {"width": 8, "height": 8, "spp": 1},
             "camera": {"type": "perspective", "position": [0, 1, 4], "look_at": [0, 0, 0]},
             "integrator": {"type": "radiosity"}, "passes": [{"type": "radiosity"}],
             "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 20}],
             "objects": [{"type": "quad", "corner": [-1, 0, -1], "edge_u": [0, 0, 2], "edge_v": [2, 0, 0],
                          "material": "null"}]}
    path = tmp_path / "nothing.json"
    path.write_text(json.dumps(scene))
    out = tmp_path / "n.exr"
    proc = subprocess.run([str(lancer_cli), "render", str(path), "-o", str(out)], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 1
    assert proc.stderr.strip() == (f"lancer: {path}: pass 'passes[0]' (radiosity): no surface to bake (no triangle "
                                   "mesh with a diffuse or emitting material)")
    assert not out.exists()


def regenerate():
    SCENES.regenerate()


if __name__ == "__main__":
    main(regenerate)

"""The hair plugin through the command line and the report: strand-file errors in one
line, the note that kajiya_kay is not energy-conserving, and what the analysis runs for
a scene with strands. (The readers, the groom, the curves and the shading are checked
in tests/cpp/test_hair.cpp.)"""
import json
import shutil
import subprocess

from render_helpers import build_dir

SCENE = {
    "lancer": 1,
    "film": {"width": 16, "height": 16, "spp": 1},
    "camera": {"type": "perspective", "position": [0, 0, 3], "look_at": [0, 0, 0], "fov": 40},
    "materials": {"fur": {"type": "kajiya_kay"}},
    "lights": [{"type": "point", "position": [2, 3, 4], "intensity": 20}],
}


def write_scene(folder, hair):
    scene = dict(SCENE, objects=[dict({"type": "hair", "material": "fur", "radius": 0.02}, **hair)])
    path = folder / "scene.json"
    path.write_text(json.dumps(scene))
    return path


def lancer(*args, cwd):
    return subprocess.run([str(build_dir() / "bin" / "lancer"), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=60)


def test_corrupt_hair_files_are_one_line_errors(tmp_path):
    broken = build_dir() / "test-data" / "hair" / "broken"
    expected = {
        "truncated.hair": "truncated: its header announces 486 bytes of arrays, the file has 72 after the header",
        "zero_strands.hair": "has no strands",
        "negative_thickness.hair": "the thickness of point 7 is -0.020000 (it must be finite and >= 0)",
        "segments_mismatch.hair": "its strands' segments add up to 16 points, its header says 15",
    }
    for name, problem in expected.items():
        shutil.copy(broken / name, tmp_path / name)
        write_scene(tmp_path, {"file": name})
        run = lancer("render", "scene.json", "-o", "out.exr", cwd=tmp_path)
        assert run.returncode == 1, name
        assert run.stderr == f"lancer: scene.json: objects[0].file: {name}: {problem}\n"
        assert not (tmp_path / "out.exr").exists()
        # The control: the same scene with a good file renders.
    good = build_dir() / "test-data" / "hair" / "three_strands.hair"
    shutil.copy(good, tmp_path / "good.hair")
    write_scene(tmp_path, {"file": "good.hair"})
    run = lancer("render", "scene.json", "-o", "out.exr", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "out.exr").exists()


def test_report_of_a_hair_scene(tmp_path):
    write_scene(tmp_path, {"groom": {"surface": {"type": "quad", "corner": [-1, -1, 0], "edge_u": [2, 0, 0],
                                                 "edge_v": [0, 2, 0]}, "count": 50, "length": 0.5}})
    run = lancer("render", "scene.json", "-o", "out.exr", "--report", "report.json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert "materials.fur: kajiya_kay is not energy-conserving (under path it can return more light than it " \
           "receives; use 'hair' for a physically based fibre)" in report["notes"]
    effects = {e["name"]: e for e in report["effects"]}
    assert effects["textures"]["runs"]
    assert effects["textures"]["why"] == "'fur' reads the strands' tangents (dp/du)"
    assert {"name": "hair", "types": ["hair", "kajiya_kay"]} in report["plugins"]
    assert report["nonfinite_samples"] == 0


def test_deep_shadows_darken_hair_as_traced_shadows_do():
    """scenes/hair.json (small, fewer strands) with deep shadows against ray-traced shadows:
    the mean brightness agrees within 3% with the scene's depth bias of 0.01 (two strand
    diameters). The control: without it the planar error bound, which at grazing light
    grows to several texels, swallows the strands in front of each receiver and the hair
    comes out more than 6% too bright."""
    import numpy as np
    from render_helpers import REPO, render
    small = ["film.width=96", "film.height=96", "objects[1].groom.count=8000", "objects[1].groom.segments=8"]
    scene = json.loads((REPO / "scenes" / "hair.json").read_text())

    def mean(edit):
        s = json.loads(json.dumps(scene))
        for light in s["lights"][1:]:
            edit(light)
        return float(np.asarray(render(s, spp=4, overrides=small, base_dir=REPO / "scenes")).mean())

    def traced(light):
        light["shadow_method"] = "ray"
        del light["shadow_map"]

    def unbiased(light):
        del light["shadow_map"]["bias"]

    ray, deep, planar = mean(traced), mean(lambda light: None), mean(unbiased)
    print(f"mean: ray {ray:.4f}, deep shadows {deep:.4f}, without the bias {planar:.4f}")
    assert abs(deep / ray - 1) < 0.03
    assert planar / ray - 1 > 0.06

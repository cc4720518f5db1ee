"""Reference-image tests, shared by the scene tests.

Each reference is the CLI's render of a scene at a small size, kept as an EXR for people to
look at and as a .npy of its R, G, B (float32 H x W x 3) that the tests read. Regenerate one,
after a change meant to alter the image, by running its test file with --regenerate:

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python tests/python/test_scene_X.py --regenerate
"""
import subprocess
import sys
import tempfile
import pathlib

import numpy as np
import pytest

import lancer
from render_helpers import REPO, build_dir, render


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def max_abs(a, b):
    return float(np.max(np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64))))


def load_reference(npy, shape):
    """The stored R, G, B; a missing file fails the test and says how to make it."""
    if not npy.exists():
        pytest.fail(f"{npy} is missing: regenerate it (see its test file's docstring)")
    ref = np.load(npy)
    assert ref.shape == shape and ref.dtype == np.float32
    return ref


def read_exr_rgb(path):
    """R, G, B of an image file as float32 H x W x 3, read through lancer (OIIO)."""
    return np.ascontiguousarray(lancer.read_image(path, ["R", "G", "B"]), dtype=np.float32)


def regenerate_reference(scene, exr, npy, spp, settings, shape):
    """Renders scene (a path relative to the repository) with the CLI into exr, and its
    R, G, B into npy. The run's report (timings, paths) is not kept."""
    exr.parent.mkdir(parents=True, exist_ok=True)
    cli = build_dir() / "bin" / "lancer"
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([str(cli), "render", str(scene), "-o", str(exr), "--spp", str(spp), "--report",
                        str(pathlib.Path(tmp) / "report.json")] + [a for s in settings for a in ("--set", s)],
                       check=True, cwd=REPO)
    image = read_exr_rgb(exr)
    assert image.shape == shape
    np.save(npy, image)
    print(f"wrote {exr} and {npy}")


class SceneCases:
    """Scenes of scenes/ rendered small against stored references, as the scene test files
    use them. `cases` maps a name to (scene file, settings, spp, RMSE tolerance, control
    settings); the references are tests/reference/PREFIX_NAME_WxH.{exr,npy}."""

    def __init__(self, prefix, cases):
        self.prefix, self.cases = prefix, cases

    def paths(self, name):
        """(scene path, reference EXR, reference .npy, image shape) of a case."""
        scene, settings, _, _, _ = self.cases[name]
        w = next(s for s in settings if s.startswith("film.width=")).split("=")[1]
        h = next(s for s in settings if s.startswith("film.height=")).split("=")[1]
        stem = REPO / "tests" / "reference" / f"{self.prefix}_{name}_{w}x{h}"
        return REPO / "scenes" / scene, stem.with_suffix(".exr"), stem.with_suffix(".npy"), (int(h), int(w), 3)

    def render(self, name, extra=()):
        _, settings, spp, _, _ = self.cases[name]
        return render(self.paths(name)[0], spp=spp, overrides=settings + list(extra))

    def check_reference(self, name):
        """Renders the case and asserts it within its tolerance of the reference; returns the
        image for the caller's own checks."""
        _, _, npy, shape = self.paths(name)
        ref = load_reference(npy, shape)
        img = self.render(name)
        e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
        print(f"{name} reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
        assert e_rmse < self.cases[name][3]
        return img

    def check_control(self, name):
        """The control: the case with its control settings falls outside the tolerance."""
        _, _, npy, shape = self.paths(name)
        ref = load_reference(npy, shape)
        control = self.cases[name][4]
        e_rmse = rmse(self.render(name, control), ref)
        print(f"{name} control {control}: RMSE {e_rmse:.3g}")
        assert e_rmse > self.cases[name][3]

    def regenerate(self, names=None):
        for name in names or self.cases:
            path, exr, npy, shape = self.paths(name)
            _, settings, spp, _, _ = self.cases[name]
            regenerate_reference(path.relative_to(REPO), exr, npy, spp, settings, shape)


def main(regenerate):
    """The __main__ of a reference test file: --regenerate runs `regenerate`."""
    if sys.argv[1:] == ["--regenerate"]:
        regenerate()
    else:
        sys.exit(f"usage: {sys.argv[0]} --regenerate")

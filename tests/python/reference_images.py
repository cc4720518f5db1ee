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
from render_helpers import REPO, build_dir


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


def main(regenerate):
    """The __main__ of a reference test file: --regenerate runs `regenerate`."""
    if sys.argv[1:] == ["--regenerate"]:
        regenerate()
    else:
        sys.exit(f"usage: {sys.argv[0]} --regenerate")

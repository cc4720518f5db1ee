"""lancer: a plugin-based ray tracing engine on Embree, driven from Python.

    import lancer
    scene = lancer.load("scenes/whitted.json")        # or a dict
    image = scene.render(spp=4, progress=print)      # float32 H x W x 3, linear Rec.709
    image.aovs["albedo"], image.aovs["depth"]        # AOVs by name
    image.report["rays"]["refraction"]               # the render report
    lancer.write_image(image, "out.png")             # through OIIO (and OCIO for previews)
"""
import json
import math
import os

import numpy as np

from . import _lancer
from ._lancer import LancerError

__version__ = _lancer.__version__
__all__ = ["load", "Scene", "Image", "write_image", "read_image", "bench_accuracy", "LancerError"]


class Image(np.ndarray):
    """A rendered image: a float32 H x W x 3 array with `aovs` and `report` attached."""

    def __new__(cls, rgb, aovs, report):
        obj = np.asarray(rgb).view(cls)
        obj.aovs = aovs
        obj.report = report
        return obj

    def __array_finalize__(self, obj):
        self.aovs = getattr(obj, "aovs", {})
        self.report = getattr(obj, "report", {})

    def __getitem__(self, key):
        if isinstance(key, str):
            return self.aovs[key]
        return super().__getitem__(key)


class Scene:
    """A loaded, built scene. render() may be called several times."""

    def __init__(self, native):
        self._native = native

    @property
    def width(self):
        return self._native.width

    @property
    def height(self):
        return self._native.height

    def info(self):
        """The scene analysis (effects and why, plugins, load phases) as a dict."""
        return json.loads(self._native.info())

    def render(self, spp=None, threads=None, progress=None):
        """Renders and returns an Image. The GIL is released while rendering;
        KeyboardInterrupt stops the render cleanly. progress(fraction) is called
        from this thread about every 50 ms."""
        out = self._native.render(spp=spp or 0, threads=threads or 0, progress=progress)
        aovs = {k: np.asarray(v) for k, v in out.items() if k not in ("rgb", "report")}
        return Image(np.asarray(out["rgb"]), aovs, json.loads(out["report"]))

    def write(self, path, preview=""):
        """Writes the last render (EXR with AOVs, or a PNG/JPEG preview) and its report."""
        self._native.write(os.fspath(path), os.fspath(preview) if preview else "")


# A dict may hold float('nan') and float('inf'), which JSON cannot. Each is replaced by
# a marker, a one-element list of a string that fits no scene key, before the dict goes
# to the core as JSON text, so that the core's own checks report it with the key's JSON
# path and what the key expects ("expected a positive number, got ["?NaN"]"); the marker
# is then written back as NaN, Infinity or -Infinity.
_MARKERS = {"NaN": "?NaN", "Infinity": "?Inf", "-Infinity": "?-Inf"}


def _replace_nonfinite(value, path, found):
    """A copy of value with each non-finite float replaced by its marker; the JSON path
    ("objects[0].radius") and the name of each are appended to found."""
    if isinstance(value, float) and not math.isfinite(value):
        token = "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
        found.append((path or "(root)", token))
        return [_MARKERS[token]]
    if isinstance(value, dict):
        return {k: _replace_nonfinite(v, f"{path}.{k}" if path else str(k), found) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_replace_nonfinite(v, f"{path}[{i}]", found) for i, v in enumerate(value)]
    return value


def _load_dict(scene, name, base, overrides):
    found = []
    text = json.dumps(_replace_nonfinite(scene, "", found), allow_nan=False)
    if not found:
        return _lancer.load_json(text, name, base, overrides)
    try:
        _lancer.load_json(text, name, base, overrides)
    except LancerError as e:
        message = str(e)
        for token, marker in _MARKERS.items():
            for form in (f'["{marker}"]', f'"{marker}"', f"'{marker}'"):
                message = message.replace(form, token)
        raise LancerError(message) from None
    # A key that takes any JSON accepted the marker: the value is still an error.
    path, token = found[0]
    raise LancerError(f"{name}: {path}: expected a finite number, got {token}")


def load(scene, base_dir=None, overrides=()):
    """Loads a scene from a JSON file path or from a dict (paths inside a dict are
    relative to base_dir, default the working directory). overrides: "film.width=64"..."""
    overrides = list(overrides)
    if isinstance(scene, dict):
        base = os.fspath(base_dir) if base_dir is not None else os.getcwd()
        return Scene(_load_dict(scene, "<dict>", base, overrides))
    return Scene(_lancer.load_file(os.fspath(scene), overrides))


def bench_accuracy(scene, out_dir="out/accuracy", integrators=("whitted", "path"), spp=(1, 4, 16, 64),
                   max_depth=(2, 3, 5, 8), min_contribution=(0.0, 0.01, 0.1), reference_spp=1024,
                   reference_max_depth=16, scale=1.0, threads=0, overrides=(), log=None):
    """Accuracy against time (the function behind `lancer bench accuracy SCENE`): renders
    the scene file at every combination of integrators x spp x max_depth x
    min_contribution, measures the relative RMSE of each against a converged path-traced
    reference (cached in out_dir/cache/), and writes out_dir/accuracy.csv, accuracy.md and
    accuracy.png (log-log error against time, Pareto front marked). Returns a dict with
    "rows" (one dict per setting, sorted by time, "pareto" True on the front) and the paths.
    log(line) receives progress lines."""
    return _lancer.bench_accuracy(os.fspath(scene), list(integrators), [int(s) for s in spp],
                                  [int(d) for d in max_depth], [float(m) for m in min_contribution],
                                  int(reference_spp), int(reference_max_depth), float(scale), int(threads),
                                  os.fspath(out_dir), list(overrides), log)


def read_image(path, channels=None):
    """Reads an image through OIIO as float32 H x W x C. channels: a list of channel
    names to return (e.g. ["R", "G", "B"]), default all; the names are in
    read_image.last_channels after each call."""
    data, names = _lancer.read_image(os.fspath(path))
    read_image.last_channels = list(names)
    if channels is None:
        return np.asarray(data)
    index = [names.index(c) for c in channels]
    return np.asarray(data)[..., index]


def write_image(array, path):
    """Writes an H x W x 3 float array: .exr/.hdr linear, .png/.jpg through the sRGB display."""
    _lancer.write_image(np.ascontiguousarray(np.asarray(array)[..., :3], dtype=np.float32), os.fspath(path))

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


MAX_THREADS = _lancer.max_threads


def _integer(name, value, lo, hi, expected):
    """value as an int in [lo, hi] (Python or numpy integers; not bools, not floats)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise LancerError(f"render: {name}: expected {expected}, got {value!r}")
    return int(value)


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

    @property
    def input_files(self):
        """Every file the scene read (meshes, textures, grids...), as absolute paths."""
        return list(self._native.input_files)

    def info(self):
        """The scene analysis (effects and why, plugins, load phases) as a dict."""
        return json.loads(self._native.info())

    def render(self, spp=None, threads=None, progress=None):
        """Renders and returns an Image. spp: samples per pixel (None: the film's spp);
        threads: worker threads, 1 to lancer.MAX_THREADS (None or 0: every core). The GIL
        is released while rendering; KeyboardInterrupt stops the render cleanly.
        progress(fraction) is called from this thread about every 50 ms."""
        spp = 0 if spp is None else _integer("spp", spp, 1, 2 ** 31 - 1, "a positive integer")
        threads = 0 if threads is None else _integer("threads", threads, 0, MAX_THREADS,
                                                     f"0 (every core) to {MAX_THREADS}")
        out = self._native.render(spp=spp, threads=threads, progress=progress)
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

# Deeper nesting than any scene needs; the dict is walked with an explicit stack, so the
# bound is the message's, not Python's recursion limit (10,000 levels raised RecursionError).
MAX_DEPTH = 512


def _child_path(path, key):
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else key


def _scalar_json(value, path, found, fail):
    """The JSON text of a scalar, or None when value is a container. numpy scalars are
    numbers; non-finite floats become markers (their path appended to found)."""
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (int, np.integer)):
        value = int(value)
        if -(2 ** 63) <= value < 2 ** 64:
            return str(value)
        try:  # beyond 64 bits: the core reads it as a double, as it would from a file
            value = float(value)
        except OverflowError:
            fail(path, "expected a finite number, got an integer too large for a double")
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if math.isfinite(value):
            return repr(value)
        token = "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
        found.append((path or "(root)", token))
        return json.dumps([_MARKERS[token]])
    if isinstance(value, (dict, list, tuple, np.ndarray)):
        return None
    fail(path, f"expected a JSON value (a dict, list, string, number, bool or None), got {type(value).__name__}")


def _dict_to_json(scene, name):
    """(JSON text of scene, [(path, token)] of its non-finite floats), walked without
    recursion. Every value that JSON cannot hold is a LancerError naming its path:
    non-string keys, sets, bytes and other objects, a circular reference, nesting beyond
    MAX_DEPTH, an integer beyond a double. numpy arrays are lists."""
    def fail(path, message):
        raise LancerError(f"{name}: {path or '(root)'}: {message}")

    out, found = [], []
    on_path = set()  # ids of the containers from the root to here: a circular reference
    stack = []       # (container id, iterator of (key, value), closing bracket, path)

    def open_container(value, path):
        """Writes value's opening bracket and pushes it; False when it was a scalar."""
        if isinstance(value, np.ndarray):
            value = value.tolist()  # nested lists of Python scalars (ndim <= 64)
            if not isinstance(value, list):  # a 0-d array is a scalar
                out.append(_scalar_json(value, path, found, fail))
                return False
        if len(stack) >= MAX_DEPTH:
            fail(path, f"nested deeper than {MAX_DEPTH} levels")
        if id(value) in on_path:
            fail(path, "circular reference: the value contains itself")
        on_path.add(id(value))
        if isinstance(value, dict):
            out.append("{")
            stack.append((id(value), iter(value.items()), "}", path))
        else:
            out.append("[")
            stack.append((id(value), enumerate(value), "]", path))
        return True

    open_container(scene, "")
    first = True
    while stack:
        ident, items, closing, path = stack[-1]
        entry = next(items, None)
        if entry is None:
            stack.pop()
            on_path.discard(ident)
            out.append(closing)
            first = False
            continue
        key, value = entry
        if not first:
            out.append(",")
        first = False
        if closing == "}":
            if not isinstance(key, str):
                fail(path, f"expected string keys, got {key!r} ({type(key).__name__})")
            out.append(json.dumps(key) + ":")
        child = _child_path(path, key)
        text = _scalar_json(value, child, found, fail)
        if text is not None:
            out.append(text)
        else:
            first = open_container(value, child)
    return "".join(out), found


def _load_dict(scene, name, base, overrides, max_memory):
    text, found = _dict_to_json(scene, name)
    if not found:
        return _lancer.load_json(text, name, base, overrides, max_memory)
    try:
        _lancer.load_json(text, name, base, overrides, max_memory)
    except LancerError as e:
        message = str(e)
        for token, marker in _MARKERS.items():
            for form in (f'["{marker}"]', f'"{marker}"', f"'{marker}'"):
                message = message.replace(form, token)
        raise LancerError(message) from None
    # A key that takes any JSON accepted the marker: the value is still an error.
    path, token = found[0]
    raise LancerError(f"{name}: {path}: expected a finite number, got {token}")


def _memory_limit(max_memory):
    """Bytes for the core (0: its default, 80% of MemTotal) from None, an int of bytes or a
    string such as "8G", through the core's one parser of sizes."""
    if max_memory is None:
        return 0
    if isinstance(max_memory, (bool, np.bool_)) or not isinstance(max_memory, (int, np.integer, str)):
        raise LancerError(f"load: max_memory: expected a memory size such as 512M, 8G or 1T, or a number of "
                          f"bytes, got {max_memory!r}")
    try:
        return _lancer.parse_memory_size(str(int(max_memory)) if not isinstance(max_memory, str) else max_memory)
    except LancerError as e:
        raise LancerError(f"load: max_memory: {e}") from None


def load(scene, base_dir=None, overrides=(), max_memory=None):
    """Loads a scene from a JSON file path or from a dict (paths inside a dict are
    relative to base_dir, default the working directory). overrides: "film.width=64"...
    max_memory: what the scene may take ("8G", or bytes; default 80% of MemTotal): a scene
    whose film, meshes or subdivisions would need more raises LancerError before allocating."""
    overrides = list(overrides)
    limit = _memory_limit(max_memory)
    if isinstance(scene, dict):
        base = os.fspath(base_dir) if base_dir is not None else os.getcwd()
        return Scene(_load_dict(scene, "<dict>", base, overrides, limit))
    return Scene(_lancer.load_file(os.fspath(scene), overrides, limit))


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

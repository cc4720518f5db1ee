"""The core's four layers point one way (docs/architecture.md, "Layers"): a file may
include its own layer and the layers below it, never one above. Plugins include the
core and their own files, never another plugin's."""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Bottom to top. Every folder of core/ (and its loose files) belongs to exactly one.
LAYERS = {
    "base": {"math", "sampling", "params", "plugin", "image", "effects", "color", "error.h", "error.cpp", "paths.h", "paths.cpp"},
    "world": {"geometry", "camera", "lights", "materials", "textures", "media", "passes", "scene"},
    "rendering": {"analysis", "integrators", "film", "render"},
    "front": {"loader", "cli", "bench"},
}
ORDER = ["base", "world", "rendering", "front"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"(core|plugins)/([^"/]+)(/[^"]*)?"', re.M)


def layer_of(part):
    for name, parts in LAYERS.items():
        if part in parts:
            return name
    raise AssertionError(f"core/{part} belongs to no layer: add it to LAYERS and docs/architecture.md")


def upward_includes(path, text):
    """(file, included) pairs where a core file includes a layer above its own."""
    own = layer_of(path.relative_to(ROOT / "core").parts[0])
    bad = []
    for kind, part, _ in INCLUDE.findall(text):
        if kind == "plugins":
            bad.append((path, f"plugins/{part}"))
        elif ORDER.index(layer_of(part)) > ORDER.index(own):
            bad.append((path, f"core/{part} ({layer_of(part)} above {own})"))
    return bad


def sources(folder):
    return [p for p in (ROOT / folder).rglob("*") if p.suffix in (".h", ".cpp")]


def test_every_core_folder_has_a_layer():
    for entry in (ROOT / "core").iterdir():
        if entry.suffix in (".txt",) or entry.name == "CMakeLists.txt":
            continue
        layer_of(entry.name)


def test_no_core_include_points_up():
    bad = []
    for path in sources("core"):
        bad += upward_includes(path, path.read_text())
    assert not bad, "\n".join(f"{p.relative_to(ROOT)} includes {what}" for p, what in bad)


def test_the_check_sees_an_upward_include():
    """Control: a base-layer file including the loader is caught."""
    fake = ROOT / "core" / "params" / "fake.h"
    assert upward_includes(fake, '#include "core/loader/scene_loader.h"\n')
    assert upward_includes(fake, '#include "core/scene/scene.h"\n')
    assert not upward_includes(fake, '#include "core/math/vec.h"\n')


def test_no_plugin_includes_another_plugins_header():
    bad = []
    for path in sources("plugins"):
        own = path.relative_to(ROOT / "plugins").parts[0]
        for kind, part, _ in INCLUDE.findall(path.read_text()):
            if kind == "plugins" and part != own:
                bad.append(f"{path.relative_to(ROOT)} includes plugins/{part}")
    assert not bad, "\n".join(bad)

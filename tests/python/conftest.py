"""Shared fixtures of the Python tests.

The build under test is LANCER_BUILD_DIR (ctest sets it; default <repo>/build). Its
python/ folder goes to the front of sys.path here, before any test module imports
lancer, so that `import lancer` finds that build and not another one."""
import os
import pathlib
import sys

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD_DIR = pathlib.Path(os.environ.get("LANCER_BUILD_DIR", REPO_ROOT / "build")).resolve()

_python_dir = str(BUILD_DIR / "python")
if _python_dir in sys.path:
    sys.path.remove(_python_dir)
sys.path.insert(0, _python_dir)


@pytest.fixture(scope="session")
def repo_root():
    return REPO_ROOT


@pytest.fixture(scope="session")
def build_dir():
    return BUILD_DIR


@pytest.fixture(scope="session")
def lancer_cli():
    """The path of the lancer executable of the build under test."""
    cli = BUILD_DIR / "bin" / "lancer"
    if not cli.is_file():
        pytest.fail(f"{cli} does not exist: build first or set LANCER_BUILD_DIR")
    return cli


@pytest.fixture
def out_dir(tmp_path):
    """An empty folder for a test's output files (pytest's tmp_path, made explicit)."""
    d = tmp_path / "out"
    d.mkdir()
    return d

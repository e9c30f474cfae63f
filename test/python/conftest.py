"""Shared pytest fixtures: where the repository and the build are.

The Python modules come from src/ (first on sys.path); the compiled binding lifelong_nav._core from the build's
devel python space, which sourcing devel/setup.bash puts on PYTHONPATH. When the suite runs without that, the build
directory's devel space is added here, for this process and for the tools the tests start.
"""
import glob
import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("LN_BUILD_DIR", os.path.join(ROOT, "build"))
sys.path.insert(0, os.path.join(ROOT, "src"))
for devel_python in glob.glob(os.path.join(BUILD, "devel", "lib", "python3*", "*-packages")):
    if devel_python not in sys.path:
        sys.path.append(devel_python)
        os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (os.environ.get("PYTHONPATH"), devel_python) if p)


@pytest.fixture(scope="session")
def repo_root():
    return ROOT


@pytest.fixture(scope="session")
def build_dir():
    return BUILD


@pytest.fixture(scope="session")
def tool(build_dir):
    """Path of a built C++ tool in the devel space; skips nothing: a missing tool is a failure."""
    def path(name):
        p = os.path.join(build_dir, "devel", "lib", "lifelong_nav", name)
        assert os.access(p, os.X_OK), "%s is not built (run make build)" % p
        return p
    return path

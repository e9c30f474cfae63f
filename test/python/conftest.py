"""Shared pytest fixtures: where the repository and the build are, in any workspace layout.

LN_BUILD_DIR is the package's build folder (the Makefile's build/, or a catkin workspace's build/lifelong_nav) and
LN_DEVEL_DIR its devel space (default LN_BUILD_DIR/devel); catkin_make run_tests sets both. The tools are looked up
there, then in every prefix of CMAKE_PREFIX_PATH (a sourced devel or install space).

The Python modules come from src/ (first on sys.path); the compiled binding lifelong_nav._core from the devel python
space, which sourcing devel/setup.bash puts on PYTHONPATH. When the suite runs without that, the devel space is added
here, for this process and for the tools the tests start.
"""
import glob
import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("LN_BUILD_DIR", os.path.join(ROOT, "build"))
DEVEL = os.environ.get("LN_DEVEL_DIR", os.path.join(BUILD, "devel"))
sys.path.insert(0, os.path.join(ROOT, "src"))
for devel_python in glob.glob(os.path.join(DEVEL, "lib", "python3*", "*-packages")):
    if devel_python not in sys.path:
        sys.path.append(devel_python)
        os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (os.environ.get("PYTHONPATH"), devel_python) if p)


@pytest.fixture(scope="session")
def repo_root():
    return ROOT


@pytest.fixture(scope="session")
def build_dir():
    return BUILD


def tool_path(name):
    """A built C++ tool: in the devel space, else in a prefix of CMAKE_PREFIX_PATH; None when there is none."""
    prefixes = [DEVEL] + [p for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p]
    for prefix in prefixes:
        p = os.path.join(prefix, "lib", "lifelong_nav", name)
        if os.access(p, os.X_OK):
            return p
    return None


@pytest.fixture(scope="session")
def tool():
    """Path of a built C++ tool; skips nothing: a missing tool is a failure."""
    def path(name):
        p = tool_path(name)
        assert p, "%s is not built: not in %s nor in CMAKE_PREFIX_PATH (run make build)" % (name, DEVEL)
        return p
    return path

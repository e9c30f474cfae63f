"""Shared pytest fixtures: where the repository and the build are."""
import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "src"))


@pytest.fixture(scope="session")
def repo_root():
    return ROOT


@pytest.fixture(scope="session")
def build_dir():
    return os.environ.get("LN_BUILD_DIR", os.path.join(ROOT, "build"))


@pytest.fixture(scope="session")
def tool(build_dir):
    """Path of a built C++ tool in the devel space; skips nothing: a missing tool is a failure."""
    def path(name):
        p = os.path.join(build_dir, "devel", "lib", "lifelong_nav", name)
        assert os.access(p, os.X_OK), "%s is not built (run make build)" % p
        return p
    return path

"""Where the sweep tools are and what build they are (docs/sweeps.md): the build id behind every run key, the
argv of a run, and the option names a tool's --help lists.

Also used on the workers: project_libraries, build_id, tool_candidates and tool_command are called by
lifelong_nav.sweeps.worker and shipped by value with it, so they use the standard library only.
"""

import hashlib
import os
import re
import subprocess

from lifelong_nav.sweeps import SweepError

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", ".."))
LIBRARY_PATTERN = re.compile(rb"liblifelong_nav_[A-Za-z0-9_]+\.so(?:\.[0-9]+)*")


def project_libraries(binary):
    """The project's shared libraries a binary loads: every liblifelong_nav_*.so named in its dynamic string table,
    transitively, found beside it in the devel space (<devel>/lib/lifelong_nav/<tool> -> <devel>/lib/)."""
    libdir = os.path.dirname(os.path.dirname(os.path.abspath(binary)))
    seen, todo = {}, [binary]
    while todo:
        with open(todo.pop(), "rb") as f:
            data = f.read()
        for name in sorted(set(LIBRARY_PATTERN.findall(data))):
            name = name.decode()
            path = os.path.join(libdir, name)
            if name not in seen and os.path.exists(path):
                seen[name] = path
                todo.append(path)
    return [seen[n] for n in sorted(seen)]


def build_id(binary):
    """SHA-256 of the tool binary's bytes and of the project libraries it loads (name and bytes of each)."""
    h = hashlib.sha256()
    with open(binary, "rb") as f:
        h.update(f.read())
    for lib in project_libraries(binary):
        h.update(b"\0" + os.path.basename(lib).encode() + b"\0")
        with open(lib, "rb") as f:
            h.update(f.read())
    return h.hexdigest()


def tool_candidates(name, build_dir=None):
    """Where a tool may be: BUILD/devel/lib/lifelong_nav, $LN_BUILD_DIR, the devel spaces of $CMAKE_PREFIX_PATH."""
    dirs = []
    for b in (build_dir, os.environ.get("LN_BUILD_DIR")):
        if b:
            dirs += [os.path.join(b, "devel", "lib", "lifelong_nav"), os.path.join(b, "lib", "lifelong_nav")]
    for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        if p:
            dirs.append(os.path.join(p, "lib", "lifelong_nav"))
    if not build_dir:
        dirs.append(os.path.join(ROOT, "build", "devel", "lib", "lifelong_nav"))
    out = []
    for d in dirs:
        p = os.path.abspath(os.path.join(d, name))
        if p not in out:
            out.append(p)
    return out


def find_tool(name, build_dir=None):
    for p in tool_candidates(name, build_dir):
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    raise SweepError("cannot find the '%s' tool (looked in %s); build first: make build"
                     % (name, ", ".join(os.path.dirname(p) for p in tool_candidates(name, build_dir))))


def tool_command(tool, options, inputs, outputs, quiet=True):
    """argv of one run. options: [(name, value)], value a string, True (a flag) or {"input": role}; inputs
    {role: path}; outputs {role: path} (out, log, curve); quiet adds --quiet (tools that have it). The same on the
    workers and in the benchmark."""
    cmd = [tool]
    for name, value in options:
        if value is True:
            cmd.append("--" + name)
        elif isinstance(value, dict):
            cmd += ["--" + name, inputs[value["input"]]]
        else:
            cmd += ["--" + name, value]
    for role in sorted(outputs):
        cmd += ["--" + role, outputs[role]]
    return cmd + (["--quiet"] if quiet else [])


class ToolInfo(object):
    """A tool's path, build id and option names (from its --help: `[--name]` without a value is a flag)."""

    def __init__(self, name, build_dir=None):
        self.name = name
        self.path = find_tool(name, build_dir)
        self.build_id = build_id(self.path)
        p = subprocess.run([self.path, "--help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           universal_newlines=True)
        text = p.stdout
        self.options = set(re.findall(r"--([a-z0-9]+(?:-[a-z0-9]+)*)", text))
        self.flags = set(re.findall(r"\[--([a-z0-9]+(?:-[a-z0-9]+)*)\]", text))
        if not self.options:
            raise SweepError("%s --help lists no options" % self.path)

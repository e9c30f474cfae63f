"""Experiment runner: sweeps of the C++ tools (train, transfer, evaluate) on dask.distributed (docs/sweeps.md).

A run is one tool invocation. Its key is a SHA-256 of the tool's build id (the bytes of the tool binary and of
the project's shared libraries it loads), its options and the contents of its input files, so a changed input or
a new build reruns it and nothing stale is reused. Runs execute on Dask workers that share no file system with
the caller: the worker writes the inputs into a private temporary directory, runs the tool there and returns its
stdout JSON, stderr and the bytes of every output file; the caller writes them atomically into the run cache.

The worker side (`execute_run` and what it calls) uses the standard library only and is shipped to the workers
by value, so a `dask-worker` needs the build (the tools) but not this package.
"""

import contextlib
import csv
import hashlib
import io
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import uuid

from lifelong_nav import files

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", ".."))
MAPS = os.path.join(ROOT, "maps")

TOOLS = ("train", "transfer", "evaluate")
MAP_OPTIONS = ("map", "source-map")           # a name under maps/ or a path
MODEL_OPTIONS = ("source-model", "model")     # a path, or {from: STAGE}: the model of a run of that stage
OUTPUTS = {"train": ("out", "log", "curve"), "transfer": ("out", "log", "curve"), "evaluate": ()}
OUTPUT_FILES = {"out": "out.model", "log": "log.csv", "curve": "curve.csv"}
RUNNER_OPTIONS = ("out", "log", "curve", "quiet", "help")   # the runner sets these; a sweep may not
METRICS = ("test_success_rate", "optimal_path_rate", "episodes", "env_steps", "wall_s")
RUN_COLUMNS = ("stage", "run", "status", "error", "key", "cached", "worker", "run_s", "cpu_s", "model_file",
               "log_file", "curve_file")
SEED_KEY = "seed"                             # the replicate key of summary.csv
KEY_VERSION = 1                               # bump when the runner changes what a key means
TOP_KEYS = ("tool", "grid", "fixed", "name", "cache")
LIBRARY_PATTERN = re.compile(rb"liblifelong_nav_[A-Za-z0-9_]+\.so(?:\.[0-9]+)*")


class SweepError(Exception):
    """A bad sweep file or command line; the message names the file and the item at fault (exit 2)."""


# ---------------------------------------------------------------------------------------------------------------
# Tools and build ids (also used on the workers: standard library only)
# ---------------------------------------------------------------------------------------------------------------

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


# ---------------------------------------------------------------------------------------------------------------
# Worker side: runs on a Dask worker (or in this process); standard library only
# ---------------------------------------------------------------------------------------------------------------

def _substitute(value, pairs):
    """value with every `old` replaced by `new`, for (old, new) in pairs, in order (recursively in lists and dicts)."""
    if isinstance(value, str):
        for old, new in pairs:
            value = value.replace(old, new)
        return value
    if isinstance(value, list):
        return [_substitute(v, pairs) for v in value]
    if isinstance(value, dict):
        return {k: _substitute(v, pairs) for k, v in value.items()}
    return value


def _neutral(value, replacements):
    """value with every temporary path replaced by its placeholder: replacements are (path, placeholder) pairs."""
    return _substitute(value, replacements)


def _announce(topic, key):
    """Tell the caller this run has started (a Dask event); nothing when not on a Dask worker."""
    try:
        from distributed import get_worker
        w = get_worker()
    except (ImportError, ValueError):
        return None
    try:
        w.log_event(topic, {"key": key, "worker": w.address})
    except Exception:  # the progress display is not worth failing a run for
        pass
    return w.address


def _locate_tool(payload):
    """(path, None) of a tool with the caller's build id on this machine, or (None, message)."""
    tried = []
    for p in [payload["tool_path"]] + tool_candidates(payload["tool"]):
        if p in tried or not os.path.isfile(p):
            continue
        tried.append(p)
        if build_id(p) == payload["build_id"]:
            return p, None
    host = socket.gethostname()
    if tried:
        return None, ("%s on %s is another build than the caller's (build id %s...): build the same source on "
                      "every worker (docs/sweeps.md)" % (" / ".join(tried), host, payload["build_id"][:12]))
    return None, "no '%s' tool on %s (looked for %s); build on every worker" % (
        payload["tool"], host, payload["tool_path"])


def execute_run(payload):
    """Run one tool invocation in a private temporary directory and return everything it produced.

    payload: tool, tool_path, build_id (the caller's), options [(name, value)], inputs {role: {"name", "data"}},
    outputs [role], nice, topic, key. Returns {status: ok|failed, returncode, json (paths replaced by <input:role>
    / <output:role>), stderr (the same), files {role: bytes}, worker, host, run_s, error}.
    """
    t0 = time.time()
    worker = _announce(payload.get("topic"), payload.get("key"))
    out = {"status": "failed", "returncode": None, "json": None, "stderr": "", "files": {}, "worker": worker,
           "host": socket.gethostname(), "run_s": 0.0, "error": None}
    tool, message = _locate_tool(payload)
    if tool is None:
        out["error"] = message
        return out
    tmp = tempfile.mkdtemp(prefix="lifelong_nav_run_")
    try:
        inputs, outputs, replacements = {}, {}, []
        for role, f in payload["inputs"].items():
            d = os.path.join(tmp, "in", role)
            os.makedirs(d)
            inputs[role] = os.path.join(d, f["name"])
            with open(inputs[role], "wb") as fh:
                fh.write(f["data"])
            replacements.append((inputs[role], "<input:%s>" % role))
        os.makedirs(os.path.join(tmp, "out"))
        for role in payload["outputs"]:
            outputs[role] = os.path.join(tmp, "out", OUTPUT_FILES[role])
            replacements.append((outputs[role], "<output:%s>" % role))
        replacements.append((tmp, "<tmp>"))
        cmd = tool_command(tool, payload["options"], inputs, outputs, payload.get("quiet", True))
        prefix = []
        if os.path.exists("/usr/bin/setpriv"):  # the tool dies with this worker thread (a killed worker)
            prefix = ["/usr/bin/setpriv", "--pdeathsig", "KILL", "--"]
        if payload.get("nice"):
            prefix += ["nice", "-n", str(int(payload["nice"]))]
        t_run = time.time()
        # stdout and stderr go to files, so the tool can be reaped with wait4: its own CPU time, even when other
        # threads of this worker run other tools.
        with open(os.path.join(tmp, "stdout"), "wb") as so, open(os.path.join(tmp, "stderr"), "wb") as se:
            p = subprocess.Popen(prefix + cmd, stdout=so, stderr=se, cwd=tmp)
            try:
                _, status, usage = os.wait4(p.pid, 0)
            except BaseException:
                p.kill()
                p.wait()
                raise
            p.returncode = os.waitstatus_to_exitcode(status)
        out["run_s"] = time.time() - t_run
        out["cpu_s"] = usage.ru_utime + usage.ru_stime
        out["returncode"] = p.returncode
        with open(os.path.join(tmp, "stderr"), "rb") as fh:
            out["stderr"] = _neutral(fh.read().decode("utf-8", "replace"), replacements)
        with open(os.path.join(tmp, "stdout"), "rb") as fh:
            stdout = fh.read().decode("utf-8", "replace").strip().splitlines()
        if p.returncode != 0:
            lines = [line for line in out["stderr"].splitlines() if line.strip()]
            out["error"] = "exit %d: %s" % (p.returncode, lines[-1] if lines else "(no stderr)")
            return out
        try:
            out["json"] = _neutral(json.loads(stdout[-1]), replacements)
        except (ValueError, IndexError):
            out["error"] = "exit 0 but the last stdout line is not a JSON object"
            return out
        for role, path in outputs.items():
            if os.path.exists(path):
                with open(path, "rb") as fh:
                    out["files"][role] = fh.read()
        out["status"] = "ok"
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        out["total_s"] = time.time() - t0


# ---------------------------------------------------------------------------------------------------------------
# Sweep files
# ---------------------------------------------------------------------------------------------------------------

class Run(object):
    """One run of a sweep: stage, name, grid labels, options and where its inputs come from."""

    def __init__(self, index, stage, labels, options, inputs, deps, name):
        self.index = index
        self.stage = stage          # Stage
        self.labels = labels        # {grid key: label}: the value, or a bundle's name
        self.options = options      # {option: "string" | True}; file options hold {"input": role}
        self.inputs = inputs        # {role: {"path": absolute path, "label": as written}}
        self.deps = deps            # {role: upstream Run}
        self.name = name
        self.depth = 1 + max([d.depth for d in deps.values()] or [0])

    def __repr__(self):
        return "Run(%s)" % self.name


class Stage(object):
    def __init__(self, name, tool, grid, fixed, template, reuse):
        self.name, self.tool, self.grid, self.fixed, self.template, self.reuse = (name, tool, grid, fixed, template,
                                                                                  reuse)
        self.runs = []


class Sweep(object):
    def __init__(self, path, stages, tools):
        self.path = path
        self.stages = stages        # [Stage], file order
        self.tools = tools          # {tool name: ToolInfo}
        self.runs = [r for s in stages for r in s.runs]

    @property
    def grid_keys(self):
        keys = []
        for s in self.stages:
            for k, _ in s.grid:
                if k not in keys:
                    keys.append(k)
        return keys

    def stage(self, name):
        for s in self.stages:
            if s.name == name:
                return s
        raise KeyError(name)


def _resolve_map(value, where, base):
    v = str(value)
    if os.path.isabs(v):
        if os.path.isfile(v):
            return v
        raise SweepError("%s: unknown map '%s' (no such file)" % (where, v))
    for cand in (os.path.join(MAPS, v + ".yaml"), os.path.join(MAPS, v)):
        if v and os.path.isfile(cand) and ".." not in v.split("/"):
            return os.path.abspath(cand)
    for cand in (os.path.join(base, v), v):
        if v and os.path.isfile(cand):
            return os.path.abspath(cand)
    raise SweepError("%s: unknown map '%s' (neither maps/%s.yaml nor a file relative to %s or to the current "
                     "directory)" % (where, v, v, base))


def _option_string(value, option, flag, where):
    if flag:
        if not isinstance(value, bool):
            raise SweepError("%s: option '%s' is a flag: give true or false, not %r" % (where, option, value))
        return value
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, (int, float, str)):
        return str(value)
    raise SweepError("%s: option '%s' needs a number or a string, not %r" % (where, option, value))


def _name_for(template, stage, labels, fixed, where):
    if template is None:
        parts = [stage.name] + ["%s-%s" % (k, os.path.splitext(os.path.basename(str(v)))[0]) for k, v in labels]
        name = "_".join(parts)
    else:
        values = {k: v for k, v in fixed.items() if isinstance(v, (str, int, float))}
        values.update(dict(labels))
        values["stage"] = stage.name
        try:
            name = template.format_map(values)
        except (KeyError, ValueError, IndexError) as e:
            raise SweepError("%s: name template '%s': %s" % (where, template, e))
    name = re.sub(r"[^A-Za-z0-9_.+@:=-]", "_", name)
    if not name or name.startswith("."):
        raise SweepError("%s: run name '%s' is not a usable file name" % (where, name))
    return name


def _parse_stage(name, doc, where, tools_wanted):
    if not isinstance(doc, dict):
        raise SweepError("%s: a stage is a mapping with tool, grid and fixed" % where)
    unknown = [k for k in doc if k not in TOP_KEYS]
    if unknown:
        raise SweepError("%s: unknown key '%s' (allowed: %s)" % (where, unknown[0], ", ".join(TOP_KEYS)))
    tool = doc.get("tool")
    if tool not in TOOLS:
        raise SweepError("%s: tool must be one of %s, not %r" % (where, ", ".join(TOOLS), tool))
    grid = doc.get("grid")
    fixed = doc.get("fixed") or {}
    if not isinstance(fixed, dict):
        raise SweepError("%s: fixed must be a mapping of options" % where)
    froms = [k for k, v in fixed.items() if isinstance(v, dict) and "from" in v]
    if grid is None and len(froms) == 1:
        items = None  # one run per run of the upstream stage, with its grid labels
    elif not isinstance(grid, dict) or not grid:
        raise SweepError("%s: empty grid (give at least one option with a list of values)" % where)
    else:
        items = []
    for k, values in (grid or {}).items():
        if not isinstance(values, list) or not values:
            raise SweepError("%s: empty grid: grid key '%s' needs a non-empty list of values" % (where, k))
        bundles = [isinstance(v, dict) for v in values]
        if any(bundles) and not all(bundles):
            raise SweepError("%s: grid key '%s' mixes mappings and plain values" % (where, k))
        for v in values:
            if v is None:
                raise SweepError("%s: grid key '%s' has an empty value" % (where, k))
            if isinstance(v, dict) and not isinstance(v.get("name"), (str, int, float)):
                raise SweepError("%s: grid key '%s': every mapping needs a name (%r)" % (where, k, v))
        names = [str(v["name"]) if isinstance(v, dict) else str(v) for v in values]
        dup = [n for n in names if names.count(n) > 1]
        if dup:
            raise SweepError("%s: grid key '%s' lists '%s' twice" % (where, k, dup[0]))
        items.append((str(k), values))
    template = doc.get("name")
    if template is not None and not isinstance(template, str):
        raise SweepError("%s: name must be a string template such as \"{map}_s{seed}\"" % where)
    reuse = doc.get("cache", True)
    if not isinstance(reuse, bool):
        raise SweepError("%s: cache must be true or false" % where)
    tools_wanted.add(tool)
    return Stage(name, tool, items, {str(k): v for k, v in fixed.items()}, template, reuse)


def _cross(items):
    combos = [[]]
    for key, values in items:
        combos = [c + [(key, v)] for c in combos for v in values]
    return combos


def load_sweep(path, build_dir=None, tools=None):
    """Parse and check a sweep file; every run's options and inputs resolved. Raises SweepError."""
    import yaml
    path = os.path.abspath(path)
    try:
        with open(path) as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise SweepError("%s: cannot read the sweep file: %s" % (path, str(e).replace("\n", " ")))
    if not isinstance(doc, dict):
        raise SweepError("%s: a sweep file is a mapping (tool, grid, fixed) or a mapping of stages" % path)
    wanted = set()
    if "stages" in doc:
        if set(doc) - {"stages"}:
            raise SweepError("%s: with stages, every other key goes inside a stage (found '%s')"
                             % (path, sorted(set(doc) - {"stages"})[0]))
        if not isinstance(doc["stages"], dict) or not doc["stages"]:
            raise SweepError("%s: stages must be a non-empty mapping of stage names to stages" % path)
        stages = [_parse_stage(str(n), d, "%s: stage '%s'" % (path, n), wanted) for n, d in doc["stages"].items()]
    else:
        stages = [_parse_stage(str(doc.get("tool")), doc, path, wanted)]
    tools = dict(tools or {})
    for t in sorted(wanted):
        if t not in tools:
            tools[t] = ToolInfo(t, build_dir)
    by_name = {s.name: s for s in stages}
    done, runs, base = set(), [], os.path.dirname(path)

    def expand(stage, chain):
        if stage.name in done:
            return
        if stage.name in chain:
            raise SweepError("%s: stage '%s' depends on itself through %s" % (path, stage.name, " -> ".join(chain)))
        info = tools[stage.tool]
        where0 = "%s: stage '%s'" % (path, stage.name) if len(stages) > 1 else path
        inherited = None
        if stage.grid is None:
            opt = [k for k, v in stage.fixed.items() if isinstance(v, dict) and "from" in v][0]
            if opt not in MODEL_OPTIONS:
                raise SweepError("%s: fixed: %s: only %s can come {from: STAGE}"
                                 % (where0, opt, " or ".join(MODEL_OPTIONS)))
            up = _upstream(stage.fixed[opt], [], by_name, stage, "%s: fixed: %s" % (where0, opt), expand,
                           chain + [stage.name], every=True)
            inherited = [(opt, u) for u in up]
            stage.grid = [(k, []) for k, _ in up[0].stage.grid] if up else []
            combos = [list(u.labels.items()) for u in up]
        else:
            combos = _cross(stage.grid)
        for n_combo, combo in enumerate(combos):
            where = where0
            opts, sources, labels = {}, {}, []
            if inherited:
                labels = list(combo)
                combo = []
            for key, value in combo:
                if isinstance(value, dict):
                    labels.append((key, str(value["name"])))
                    for k, v in value.items():
                        if k != "name":
                            _set_option(opts, sources, str(k), v, "grid '%s' (%s)" % (key, value["name"]), where)
                else:
                    labels.append((key, value))
                    _set_option(opts, sources, key, value, "grid", where)
            for k, v in stage.fixed.items():
                _set_option(opts, sources, k, v, "fixed", where)
            options, inputs, deps = {}, {}, {}
            for opt in sorted(opts):
                value, origin = opts[opt], sources[opt]
                if opt in RUNNER_OPTIONS:
                    raise SweepError("%s: %s: option '%s' is set by the runner" % (where, origin, opt))
                if opt not in info.options:
                    raise SweepError("%s: %s: unknown option '%s' for %s (see %s --help)"
                                     % (where, origin, opt, stage.tool, stage.tool))
                if inherited and opt == inherited[n_combo][0]:
                    deps[opt] = inherited[n_combo][1]
                    options[opt] = {"input": opt}
                elif opt in MAP_OPTIONS:
                    inputs[opt] = {"path": _resolve_map(value, "%s: %s: %s" % (where, origin, opt), base),
                                   "label": str(value)}
                    options[opt] = {"input": opt}
                elif opt in MODEL_OPTIONS:
                    if isinstance(value, dict):
                        deps[opt] = _upstream(value, labels, by_name, stage, "%s: %s: %s" % (where, origin, opt),
                                              expand, chain + [stage.name])
                    else:
                        p = str(value) if os.path.isabs(str(value)) else os.path.join(base, str(value))
                        if not os.path.isfile(p) and os.path.isfile(str(value)):
                            p = str(value)  # relative to the current directory
                        if not os.path.isfile(p):
                            raise SweepError("%s: %s: %s '%s': no such file" % (where, origin, opt, value))
                        inputs[opt] = {"path": os.path.abspath(p), "label": str(value)}
                    options[opt] = {"input": opt}
                else:
                    if isinstance(value, (dict, list)):
                        raise SweepError("%s: %s: option '%s' needs a plain value, not %r"
                                         % (where, origin, opt, value))
                    s = _option_string(value, opt, opt in info.flags, "%s: %s" % (where, origin))
                    if s is not False:
                        options[opt] = s
            name = _name_for(stage.template, stage, labels, stage.fixed, where)
            stage.runs.append(Run(len(runs), stage, dict(labels), options, inputs, deps, name))
            runs.append(stage.runs[-1])
        done.add(stage.name)

    for s in stages:
        expand(s, [])
    sweep = Sweep(path, stages, tools)
    names = {}
    for r in sweep.runs:
        if r.name in names:
            raise SweepError("%s: runs %s and %s of stage '%s' are both named '%s'; give the stage a name template "
                             "that uses every grid key" % (path, _describe(names[r.name]), _describe(r),
                                                           r.stage.name, r.name))
        names[r.name] = r
    for i, r in enumerate(sweep.runs):
        r.index = i
    _validate_maps(sweep)
    return sweep


def _describe(run):
    return "{%s}" % ", ".join("%s: %s" % kv for kv in run.labels.items())


def _set_option(opts, sources, key, value, origin, where):
    if key in opts:
        raise SweepError("%s: option '%s' is set by both %s and %s" % (where, key, sources[key], origin))
    opts[key] = value
    sources[key] = origin


def _upstream(value, labels, by_name, stage, where, expand, chain, every=False):
    if set(value) != {"from"} or str(value["from"]) not in by_name:
        raise SweepError("%s: %r: give {from: STAGE} with one of the stages %s" % (where, value, sorted(by_name)))
    up = by_name[str(value["from"])]
    if OUTPUTS[up.tool] == () or "out" not in OUTPUTS[up.tool]:
        raise SweepError("%s: stage '%s' (%s) writes no model" % (where, up.name, up.tool))
    expand(up, chain)
    if every:
        return list(up.runs)
    mine = dict(labels)
    shared = [k for k, _ in up.grid if k in mine]
    match = [r for r in up.runs if all(str(r.labels[k]) == str(mine[k]) for k in shared)]
    if len(match) != 1:
        raise SweepError("%s: %d runs of stage '%s' match %s (the grid keys both stages have: %s); exactly one must"
                         % (where, len(match), up.name, {k: mine[k] for k in shared}, shared or "none"))
    return match[0]


def _validate_maps(sweep):
    """Every distinct map goes through the validate_map tool (beside the sweep's tools); its message names the
    fault."""
    tool = os.path.join(os.path.dirname(next(iter(sweep.tools.values())).path), "validate_map")
    if not os.access(tool, os.X_OK):
        return
    seen = set()
    for r in sweep.runs:
        for role, f in r.inputs.items():
            if role in MAP_OPTIONS and f["path"] not in seen:
                seen.add(f["path"])
                p = subprocess.run([tool, f["path"]], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   universal_newlines=True)
                if p.returncode != 0:
                    msg = (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]
                    raise SweepError("%s: stage '%s': map '%s' is not a valid map: %s" % (sweep.path, r.stage.name,
                                                                                          f["label"], msg))


def select(sweep, only):
    """The runs that pass every filter (KEY=V1,V2; KEY may be 'stage'), plus the upstream runs they need."""
    filters = []
    for item in only or ():
        if "=" not in item:
            raise SweepError("--only %s: give KEY=VALUE[,VALUE...]" % item)
        k, v = item.split("=", 1)
        values = set(v.split(","))
        keys = set(sweep.grid_keys) | {"stage"}
        if k not in keys:
            raise SweepError("--only %s: '%s' is not a grid key of %s (%s)" % (item, k, sweep.path, sorted(keys)))
        filters.append((k, values))
    keep = []
    for r in sweep.runs:
        ok = True
        for k, values in filters:
            if k == "stage":
                ok = ok and r.stage.name in values
            elif k in r.labels:
                ok = ok and str(r.labels[k]) in values
        if ok:
            keep.append(r)
    chosen, todo = set(), list(keep)
    while todo:
        r = todo.pop()
        if r.index not in chosen:
            chosen.add(r.index)
            todo += list(r.deps.values())
    return [r for r in sweep.runs if r.index in chosen]


# ---------------------------------------------------------------------------------------------------------------
# Keys and the run cache
# ---------------------------------------------------------------------------------------------------------------

def _sha256(data):
    return hashlib.sha256(data).hexdigest()


def run_key(tool, build, options, input_digests):
    """The run's key: its tool and build, its non-file options and the contents (SHA-256) of its input files."""
    doc = {"v": KEY_VERSION, "tool": tool, "build": build,
           "options": [[k, v] for k, v in sorted(options.items()) if not isinstance(v, dict)],
           "inputs": dict(sorted(input_digests.items()))}
    return _sha256(json.dumps(doc, sort_keys=True, separators=(",", ":")).encode())


def write_atomic(path, data):
    """Write bytes (or text) to path atomically (lifelong_nav.files.write_atomic), making its folder first."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    files.write_atomic([(path, data)])


def _link_atomic(src, dst):
    """dst becomes a hard link to src (a copy across file systems), atomically."""
    d = os.path.dirname(dst)
    tmp = os.path.join(d, ".tmp_%s_%s" % (uuid.uuid4().hex[:8], os.path.basename(dst)))
    try:
        os.link(src, tmp)
    except OSError:
        shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


class RunCache(object):
    """CACHE/<key[:2]>/<key>/: record.json (written last, atomically) and the output files out.model, log.csv,
    curve.csv, stderr.txt (each atomically). A run is cached when its record.json says status ok."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        os.makedirs(self.path, exist_ok=True)

    def dir(self, key):
        return os.path.join(self.path, key[:2], key)

    def lookup(self, key):
        p = os.path.join(self.dir(key), "record.json")
        try:
            with open(p) as f:
                rec = json.load(f)
        except (OSError, ValueError):
            return None
        if rec.get("status") != "ok" or rec.get("key") != key:
            return None
        for role in rec.get("files", ()):
            if not os.path.exists(os.path.join(self.dir(key), OUTPUT_FILES[role])):
                return None
        return rec

    def store(self, key, record, files):
        d = self.dir(key)
        for role, data in files.items():
            write_atomic(os.path.join(d, OUTPUT_FILES[role]), data)
        write_atomic(os.path.join(d, "stderr.txt"), record.get("stderr") or "")
        rec = dict(record, files=sorted(files), key=key)
        write_atomic(os.path.join(d, "record.json"), json.dumps(rec, indent=1, sort_keys=True))
        return rec

    def file(self, key, role):
        return os.path.join(self.dir(key), OUTPUT_FILES[role])


def _render(value, paths):
    """Placeholders (<input:role>, <output:role>) replaced by this sweep's paths ({placeholder: path})."""
    return _substitute(value, list(paths.items()))


# ---------------------------------------------------------------------------------------------------------------
# Running a sweep
# ---------------------------------------------------------------------------------------------------------------

class Progress(object):
    """One line on stderr: runs done, running, failed, waiting and the time left; redrawn about once a second."""

    def __init__(self, total, stream=sys.stderr, enabled=True):
        self.total, self.stream, self.enabled = total, stream, enabled
        self.done = self.cached = self.failed = 0
        self.started = {}                # key -> time of its latest start (Dask events)
        self.finished_keys = set()
        self.fresh_done = 0
        self.t0 = time.time()
        self.tty = enabled and hasattr(stream, "isatty") and stream.isatty()
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.last_line = 0.0
        self.thread = None

    def start(self):
        if self.enabled:
            self.thread = threading.Thread(target=self._loop, daemon=True)
            self.thread.start()

    def event(self, event):
        msg = event[1] if isinstance(event, tuple) else event
        with self.lock:
            if msg.get("key") not in self.finished_keys:
                self.started[msg.get("key")] = time.time()

    def finish(self, key, ok, cached, count=1):
        with self.lock:
            self.done += count
            if not ok:
                self.failed += count
            if cached:
                self.cached += count
            elif key is not None:
                self.fresh_done += 1
                self.finished_keys.add(key)
                self.started.pop(key, None)

    def line(self):
        with self.lock:
            running = len(self.started)
            left = self.total - self.done
            el = time.time() - self.t0
            eta = "--"
            if self.fresh_done and left:
                eta = _duration(el / self.fresh_done * max(0, left - 0.5 * running))
            elif not left:
                eta = "0s"
            width = 24
            fill = int(width * self.done / max(1, self.total))
            return ("sweep [%s%s] %d/%d done (%d cached), %d running, %d failed, %d waiting, %s left, %s elapsed"
                    % ("#" * fill, "-" * (width - fill), self.done, self.total, self.cached, running, self.failed,
                       max(0, left - running), eta, _duration(el)))

    def _loop(self):
        while not self.stop.wait(1.0):
            self.draw()

    def draw(self, final=False):
        if not self.enabled:
            return
        now = time.time()
        if self.tty:
            self.stream.write("\r\033[K" + self.line() + ("\n" if final else ""))
        elif final or now - self.last_line >= 30:
            self.stream.write(self.line() + "\n")
            self.last_line = now
        self.stream.flush()

    def close(self):
        self.stop.set()
        if self.thread:
            self.thread.join()
        self.draw(final=True)


def _duration(s):
    s = int(round(s))
    if s >= 3600:
        return "%dh%02dm" % (s // 3600, s % 3600 // 60)
    if s >= 60:
        return "%dm%02ds" % (s // 60, s % 60)
    return "%ds" % s


@contextlib.contextmanager
def dask_client(scheduler=None, workers=None):
    """A Client on the named scheduler, or on a LocalCluster (loopback) with `workers` single-threaded worker
    processes (default: one per core). Everything this starts is closed on the way out."""
    import logging

    import dask
    import distributed
    if scheduler:
        client = distributed.Client(scheduler, timeout="30s")
        try:
            if workers:
                client.wait_for_workers(workers)
            yield client
        finally:
            client.close()
        return
    n = workers or len(os.sched_getaffinity(0))
    scratch = tempfile.mkdtemp(prefix="lifelong_nav_dask_")  # the workers' own files, gone with the cluster
    # Dask's default queueing (worker-saturation 1.1): a single-threaded worker holds the run it executes and the
    # next one, so it never waits for the scheduler between runs; a worker that dies gives both back, and work
    # stealing gives a queued run to a worker that is idle. A run's task only waits for its tool, so the workers'
    # statistical profiler (a stack sample every 10 ms) has nothing to learn, and runs last from milliseconds to
    # minutes, so the event-loop, system and memory monitors need not look 2-50 times a second. Two workers
    # waiting for their tools then take 1.8 % of a core instead of 6.1 % (idle: 6 % instead of 10 %), which the
    # tools get back.
    quiet = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
             "distributed.admin.system-monitor.interval": "5s", "distributed.worker.memory.monitor-interval": "5s"}
    try:
        with dask.config.set(quiet):
            cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                               scheduler_port=0, dashboard_address="127.0.0.1:0",
                                               worker_dashboard_address="127.0.0.1:0", local_directory=scratch,
                                               silence_logs=logging.ERROR)
            try:
                client = distributed.Client(cluster)
                try:
                    yield client
                finally:
                    client.close()
            finally:
                cluster.close()
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


class _Outcome(object):
    """What the caller knows about a finished run."""

    def __init__(self, run, record, cached):
        self.run, self.record, self.cached = run, record, cached


def run_sweep(sweep, out_dir, runs=None, cache_dir=None, scheduler=None, workers=None, rerun=False, nice=0,
              progress=True, client=None, stream=sys.stderr):
    """Run `runs` (default: every run of the sweep) and write DIR/results.csv, summary.csv, results.json, the plots
    and DIR/runs/<run>.{json,model,csv,_eval.csv,err}. Returns the summary dict printed by the CLI."""
    import cloudpickle
    t_start = time.time()
    runs = list(runs if runs is not None else sweep.runs)
    out_dir = os.path.abspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    cache = RunCache(cache_dir or os.path.join(out_dir, "cache"))
    runs_dir = os.path.join(out_dir, "runs")
    shutil.rmtree(runs_dir, ignore_errors=True)
    os.makedirs(runs_dir)
    cloudpickle.register_pickle_by_value(sys.modules[__name__])

    dependents = {r.index: [] for r in runs}
    for r in runs:
        for d in r.deps.values():
            dependents[d.index].append(r)
    outcomes = {}
    file_cache = {}
    prog = Progress(len(runs), stream, progress)
    topic = "lifelong_nav-sweep-%s" % uuid.uuid4().hex
    timing = {"tool_s": 0.0, "tool_cpu_s": 0.0, "fresh": 0, "startup_s": 0.0}

    def read(path):
        if path not in file_cache:
            with open(path, "rb") as f:
                file_cache[path] = f.read()
        return file_cache[path]

    def prepare(run):
        """(key, payload) of a run whose upstream runs are done."""
        info = sweep.tools[run.stage.tool]
        inputs, digests = {}, {}
        for role, f in run.inputs.items():
            data = read(f["path"])
            inputs[role] = {"name": os.path.basename(f["path"]), "data": data}
            digests[role] = _sha256(data)
        for role, up in run.deps.items():
            data = read(cache.file(outcomes[up.index].record["key"], "out"))
            inputs[role] = {"name": up.name + ".model", "data": data}
            digests[role] = _sha256(data)
        key = run_key(info.name, info.build_id, run.options, digests)
        payload = {"tool": info.name, "tool_path": info.path, "build_id": info.build_id, "key": key, "topic": topic,
                   "options": [(k, v) for k, v in sorted(run.options.items())], "inputs": inputs,
                   "outputs": list(OUTPUTS[info.name]), "nice": nice, "quiet": "quiet" in info.options}
        return key, payload

    inflight = {}     # key -> [runs]

    def finish(run, record, cached):
        outcomes[run.index] = _Outcome(run, record, cached)
        _export_run(run, record, cache, runs_dir)
        ok = record.get("status") == "ok"
        prog.finish(record.get("key") if not cached else None, ok, cached)
        for j in dependents[run.index]:
            if all(d.index in outcomes for d in j.deps.values()):
                bad = [d for d in j.deps.values() if outcomes[d.index].record.get("status") != "ok"]
                if bad:
                    finish(j, {"status": "failed", "error": "upstream run %s failed" % bad[0].name, "key": None,
                               "stderr": ""}, False)
                else:
                    start(j)

    def start(run):
        key, payload = prepare(run)
        rec = None if (rerun or not run.stage.reuse) else cache.lookup(key)
        if rec is not None:
            finish(run, rec, True)
        elif key in inflight:
            inflight[key].append(run)
        else:
            inflight[key] = [run]
            fut = submit(payload, "lifelong_nav-run-" + key, run.depth)
            pending[0] += 1
            fut.add_done_callback(done.put)

    def complete(fut):
        key = fut.key[len("lifelong_nav-run-"):]
        try:
            res = fut.result()
        except Exception as e:  # a worker lost too often (KilledWorker), or a bug on the worker side
            res = {"status": "failed", "error": "%s: %s" % (type(e).__name__, e), "stderr": "", "files": {},
                   "json": None}
        fut.release()
        files = res.pop("files", {}) or {}
        base = {"key": key, "tool": None, "status": res.get("status"), "error": res.get("error"),
                "json": res.get("json"), "stderr": res.get("stderr", ""), "returncode": res.get("returncode"),
                "worker": res.get("worker"), "host": res.get("host"), "run_s": res.get("run_s"),
                "cpu_s": res.get("cpu_s"),
                "finished": time.time()}
        if res.get("status") == "ok":
            timing["tool_s"] += res.get("run_s") or 0.0
            timing["tool_cpu_s"] += res.get("cpu_s") or 0.0
            timing["fresh"] += 1
        group = inflight.pop(key)
        first = group[0]
        info = sweep.tools[first.stage.tool]
        base.update({"tool": info.name, "build_id": info.build_id,
                     "options": {k: v for k, v in sorted(first.options.items()) if not isinstance(v, dict)}})
        rec = cache.store(key, base, files)
        for run in group:
            finish(run, rec, False)

    conn = {"client": client}
    stack = contextlib.ExitStack()

    def submit(payload, key, priority):
        """The cluster starts with the first run that is not cached."""
        if conn["client"] is None:
            t0 = time.time()
            conn["client"] = stack.enter_context(dask_client(scheduler, workers))
            timing["startup_s"] = time.time() - t0
        if progress and not conn.get("subscribed"):
            conn["client"].subscribe_topic(topic, prog.event)
            conn["subscribed"] = True
        return conn["client"].submit(execute_run, payload, key=key, pure=False, priority=priority)

    import queue
    done, pending = queue.Queue(), [0]   # finished futures (put by Dask's callback thread), futures in flight
    with stack:
        prog.start()
        t_loop = time.time()
        try:
            for r in runs:
                if not r.deps and r.index not in outcomes:
                    start(r)
            while pending[0]:
                fut = done.get()
                pending[0] -= 1
                complete(fut)
        finally:
            prog.close()
            if conn.get("subscribed"):
                with contextlib.suppress(Exception):
                    conn["client"].unsubscribe_topic(topic)
        t_loop = time.time() - t_loop
    results = [outcomes[r.index] for r in runs if r.index in outcomes]
    paths = write_outputs(sweep, results, out_dir)
    failed = sum(1 for o in results if o.record.get("status") != "ok")
    return {"runs": len(results), "failed": failed, "cached": sum(1 for o in results if o.cached),
            "results": paths["results"], "summary": paths["summary"], "plots": paths["plots"],
            "wall_s": round(time.time() - t_start, 3), "loop_s": round(t_loop, 3),
            "startup_s": round(timing["startup_s"], 3),
            "tool_s": round(timing["tool_s"], 3), "tool_cpu_s": round(timing["tool_cpu_s"], 3),
            "fresh_runs": timing["fresh"]}


def _export_run(run, record, cache, runs_dir):
    """DIR/runs/<run>.json (the tool's JSON line), .model, .csv (episodes), _eval.csv (evaluations), .err."""
    files = _run_files(run, record, cache, runs_dir)
    if record.get("key"):
        for role, dst in files.items():
            _link_atomic(cache.file(record["key"], role), dst)
    paths = _paths(run, runs_dir, files)
    write_atomic(os.path.join(runs_dir, run.name + ".err"), _render(record.get("stderr") or "", paths))
    if record.get("status") == "ok":
        js = _render(record.get("json") or {}, paths)
        write_atomic(os.path.join(runs_dir, run.name + ".json"), json.dumps(js) + "\n")


def _run_files(run, record, cache, runs_dir):
    ext = {"out": ".model", "log": ".csv", "curve": "_eval.csv"}
    return {role: os.path.join(runs_dir, run.name + ext[role]) for role in record.get("files") or ()}


def _paths(run, runs_dir, files):
    """Placeholder -> path in this sweep: its input files, upstream models and outputs as in DIR/runs."""
    p = {"<input:%s>" % role: f["path"] for role, f in run.inputs.items()}
    for role, up in run.deps.items():
        p["<input:%s>" % role] = os.path.join(runs_dir, up.name + ".model")
    for role, dst in files.items():
        p["<output:%s>" % role] = dst
    p["<tmp>"] = "."
    return p


# ---------------------------------------------------------------------------------------------------------------
# Results, summary, plots
# ---------------------------------------------------------------------------------------------------------------

def _flatten(js, prefix=""):
    out = {}
    for k, v in js.items():
        if isinstance(v, dict):
            out.update(_flatten(v, prefix + k + "."))
        elif not isinstance(v, list):
            out[prefix + k] = v
    return out


def _records(sweep, outcomes, out_dir):
    runs_dir = os.path.join(out_dir, "runs")
    recs = []
    for o in outcomes:
        run, rec = o.run, o.record
        files = {role: os.path.join(runs_dir, run.name + ext) for role, ext in
                 (("out", ".model"), ("log", ".csv"), ("curve", "_eval.csv")) if role in (rec.get("files") or ())}
        js = _render(rec.get("json") or {}, _paths(run, runs_dir, files)) if rec.get("status") == "ok" else None
        err = rec.get("error")
        recs.append({"stage": run.stage.name, "tool": run.stage.tool, "run": run.name, "grid": dict(run.labels),
                     "options": {k: (v if not isinstance(v, dict) else
                                     (run.inputs[k]["label"] if k in run.inputs else {"from": run.deps[k].name}))
                                 for k, v in sorted(run.options.items())},
                     "status": rec.get("status"), "error": err, "key": rec.get("key"), "cached": o.cached,
                     "worker": rec.get("worker"), "run_s": rec.get("run_s"), "cpu_s": rec.get("cpu_s"),
                     "files": files,
                     "stderr_file": os.path.join(runs_dir, run.name + ".err"),
                     "json": ({k: v for k, v in js.items() if k != "failures"} if js else None)})
    return recs


def write_outputs(sweep, outcomes, out_dir):
    """results.csv, results.json, summary.csv and the plots of the finished runs."""
    recs = _records(sweep, outcomes, out_dir)
    grid = [k for k in sweep.grid_keys if any(k in r["grid"] for r in recs)]
    extra = []
    for r in recs:
        for k in _flatten(r["json"] or {}):
            if k not in METRICS and k not in extra:
                extra.append(k)
    taken = set(grid) | set(RUN_COLUMNS)
    json_cols = [(k, "json." + k if k in taken else k) for k in list(METRICS) + extra]
    header = grid + [c for _, c in json_cols] + list(RUN_COLUMNS)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in recs:
        flat = _flatten(r["json"] or {})
        row = [r["grid"].get(k, "") for k in grid]
        row += [_cell(flat.get(k)) for k, _ in json_cols]
        row += [r["stage"], r["run"], r["status"], (r["error"] or "").replace("\n", " "), r["key"] or "",
                int(bool(r["cached"])), r["worker"] or "", "" if r["run_s"] is None else "%.3f" % r["run_s"],
                "" if r["cpu_s"] is None else "%.3f" % r["cpu_s"], r["files"].get("out", ""),
                r["files"].get("log", ""), r["files"].get("curve", "")]
        w.writerow(row)
    results = os.path.join(out_dir, "results.csv")
    write_atomic(results, buf.getvalue())
    stages = [{"name": st.name, "tool": st.tool, "grid": [[k, v] for k, v in (st.grid or [])], "fixed": st.fixed}
              for st in sweep.stages]
    write_atomic(os.path.join(out_dir, "results.json"), json.dumps(
        {"sweep": sweep.path, "stages": stages, "runs": recs}, indent=1))  # file order kept
    summary = os.path.join(out_dir, "summary.csv")
    groups = summarise(recs)
    write_atomic(summary, _summary_csv(groups, grid))
    plots = []
    try:
        plots = write_plots(groups, recs, out_dir)
    except ImportError:  # no matplotlib: tables only
        pass
    return {"results": results, "summary": summary, "plots": plots}


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return int(v)
    return v


def summarise(recs):
    """Configurations (stage + every grid key but the seed) -> their records, in sweep order."""
    groups = []
    index = {}
    for r in recs:
        conf = tuple((k, v) for k, v in r["grid"].items() if k != SEED_KEY)
        g = index.get((r["stage"], conf))
        if g is None:
            g = {"stage": r["stage"], "config": dict(conf), "runs": []}
            index[(r["stage"], conf)] = g
            groups.append(g)
        g["runs"].append(r)
    return groups


def _mean_ci(values):
    from lifelong_nav.transfer_metrics import mean_ci
    return mean_ci(values)


def _summary_csv(groups, grid):
    keys = [k for k in grid if k != SEED_KEY]
    header = ["stage"] + keys + ["runs", "failed"]
    for m in METRICS:
        header += [m + "_mean", m + "_lo", m + "_hi"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for g in groups:
        ok = [r for r in g["runs"] if r["status"] == "ok"]
        row = [g["stage"]] + [g["config"].get(k, "") for k in keys] + [len(ok), len(g["runs"]) - len(ok)]
        for m in METRICS:
            s = _mean_ci([r["json"].get(m) for r in ok if isinstance(r["json"].get(m), (int, float))])
            row += ["" if s["mean"] is None else "%.6g" % s[x] for x in ("mean", "lo", "hi")]
        w.writerow(row)
    return buf.getvalue()


def _label(config):
    return ", ".join("%s=%s" % (k, os.path.splitext(os.path.basename(str(v)))[0]) for k, v in config.items()) or "all"


def write_plots(groups, recs, out_dir):
    """Per stage: mean test success (95 % interval over seeds) per configuration, and the mean evaluation curve
    of each configuration when its runs wrote one."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from lifelong_nav.transfer_metrics import save_figure
    paths = []
    stages = []
    for g in groups:
        if g["stage"] not in stages:
            stages.append(g["stage"])
    for st in stages:
        gs = [g for g in groups if g["stage"] == st]
        labels, means, errs = [], [], []
        for g in gs:
            s = _mean_ci([r["json"]["test_success_rate"] for r in g["runs"] if r["status"] == "ok"])
            if s["mean"] is None:
                continue
            labels.append(_label(g["config"]))
            means.append(100 * s["mean"])
            errs.append(100 * s["half_width"])
        if not labels:
            continue
        fig, ax = plt.subplots(figsize=(max(6, 0.45 * len(labels) + 2), 4.5))
        ax.bar(range(len(labels)), means, yerr=errs, capsize=3, color="tab:blue", alpha=0.8)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
        ax.set_ylabel("test success rate % (mean, 95 % interval over seeds)")
        ax.set_ylim(0, 105)
        ax.set_title("%s: test success per configuration" % st)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        p = os.path.join(out_dir, "%s_test_success.png" % st)
        save_figure(fig, p)
        plt.close(fig)
        paths.append(p)
        curves = []
        for g in gs:
            xs_all = []
            for r in g["runs"]:
                c = r["files"].get("curve")
                if r["status"] == "ok" and c and os.path.exists(c):
                    with open(c) as f:
                        rows = list(csv.DictReader(f))
                    if rows and "test_success_rate" in rows[0]:
                        xs_all.append(([int(x["episode"]) for x in rows],
                                       [float(x["test_success_rate"]) for x in rows]))
            if xs_all:
                curves.append((_label(g["config"]), xs_all))
        if curves:
            fig, ax = plt.subplots(figsize=(8, 4.5))
            for label, xs_all in curves[:20]:
                n = min(len(x[0]) for x in xs_all)
                xs = xs_all[0][0][:n]
                ys = [100 * sum(x[1][i] for x in xs_all) / len(xs_all) for i in range(n)]
                ax.plot(xs, ys, lw=1.2, label="%s (%d)" % (label, len(xs_all)))
            ax.set_xlabel("episode")
            ax.set_ylabel("test success rate % (mean over seeds)")
            ax.set_title("%s: evaluation during training" % st)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=6)
            fig.tight_layout()
            p = os.path.join(out_dir, "%s_curves.png" % st)
            save_figure(fig, p)
            plt.close(fig)
            paths.append(p)
    return paths


def load_results(out_dir, with_stages=False):
    """The records of a finished sweep (DIR/results.json): stage, run, grid, options, status, error, json (the
    tool's JSON without `failures`), files {out, log, curve} (DIR/runs/...), key, cached, worker, run_s. With
    with_stages, also the sweep file's stages as written (name, tool, grid [[key, values]], fixed)."""
    with open(os.path.join(out_dir, "results.json")) as f:
        doc = json.load(f)
    return (doc["runs"], doc["stages"]) if with_stages else doc["runs"]


# ---------------------------------------------------------------------------------------------------------------
# Command line: rosrun lifelong_nav sweep SWEEP.yaml --out DIR [--scheduler tcp://HOST:8786] [--workers N]
# ---------------------------------------------------------------------------------------------------------------

def main(argv=None):
    import argparse

    class Parser(argparse.ArgumentParser):
        def error(self, message):
            sys.stderr.write("sweep: %s\n" % message)
            sys.exit(2)

    ap = Parser(prog="sweep", description="Run a sweep of train/transfer/evaluate runs on dask.distributed "
                "(docs/sweeps.md). The last stdout line is a JSON object with runs, failed and results.")
    ap.add_argument("sweep", help="sweep file (YAML)")
    ap.add_argument("--out", required=True, help="output directory: results.csv, summary.csv, plots, runs/")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://HOST:8786); default: a local "
                    "cluster")
    ap.add_argument("--workers", type=int, help="local cluster: worker processes (default: one per core); with "
                    "--scheduler: wait until this many workers are connected")
    ap.add_argument("--cache", help="run cache directory (default DIR/cache); share it between sweeps to reuse runs")
    ap.add_argument("--build-dir", help="build tree with devel/lib/lifelong_nav/<tool> (default: $LN_BUILD_DIR, "
                    "the sourced devel space, or <repo>/build)")
    ap.add_argument("--only", action="append", metavar="KEY=V1,V2",
                    help="run only the runs whose grid KEY (or 'stage') has one of these values, plus the upstream "
                    "runs they need (repeatable)")
    ap.add_argument("--rerun", action="store_true", help="ignore cached results (the new ones replace them)")
    ap.add_argument("--nice", type=int, default=0, help="run the tools under nice -n N (default 0)")
    ap.add_argument("--dry-run", action="store_true", help="check the sweep file and list the runs; run nothing")
    ap.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    a = ap.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        ap.error("--workers must be at least 1")
    try:
        sweep = load_sweep(a.sweep, a.build_dir)
        runs = select(sweep, a.only)
    except SweepError as e:
        sys.stderr.write("sweep: %s\n" % e)
        return 2
    if a.dry_run:
        for r in runs:
            sys.stdout.write("%s\t%s\t%s\n" % (r.stage.name, r.name, json.dumps(r.labels)))
        print(json.dumps({"runs": len(runs), "failed": 0, "results": None}))
        return 0
    try:
        summary = run_sweep(sweep, a.out, runs, cache_dir=a.cache, scheduler=a.scheduler, workers=a.workers,
                            rerun=a.rerun, nice=a.nice, progress=not a.no_progress)
    except KeyboardInterrupt:
        sys.stderr.write("\nsweep: interrupted; finished runs are in the cache, run the same command to resume\n")
        return 130
    if summary["failed"]:
        sys.stderr.write("sweep: %d of %d runs failed (column error of %s; stderr in %s)\n"
                         % (summary["failed"], summary["runs"], summary["results"], os.path.join(a.out, "runs")))
    print(json.dumps(summary))
    return 1 if summary["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())

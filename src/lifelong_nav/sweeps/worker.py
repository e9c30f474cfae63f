"""The worker side of a sweep (docs/sweeps.md, "Where runs execute"): execute_run runs one tool invocation on a
Dask worker (or in this process) in a private temporary directory and returns everything it produced.

Standard library only. run_sweep (lifelong_nav.sweeps.runner) registers this module and lifelong_nav.sweeps.tools
(whose functions it calls) with cloudpickle.register_pickle_by_value, so the workers get the code with each task
and a `dask-worker` needs the build (the tools) but not this package. Call nothing here but the standard library
and those two modules: anything else would be pickled by reference and fail to load on such a worker
(test/python/test_sweep_cluster.py runs workers without this package).
"""

import json
import os
import shutil
import socket
import subprocess
import tempfile
import time

from lifelong_nav.sweeps.tools import build_id, tool_candidates, tool_command

OUTPUT_FILES = {"out": "out.model", "log": "log.csv", "curve": "curve.csv"}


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

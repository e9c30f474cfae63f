"""Running a sweep (docs/sweeps.md, "Where runs execute"): the Dask client (a loopback LocalCluster by default),
the progress line, and run_sweep, which takes runs from the cache or submits them to the workers as their
upstream runs finish, stores their results and writes the outputs.
"""

import contextlib
import os
import shutil
import sys
import tempfile
import threading
import time
import uuid

from lifelong_nav.sweeps import tools, worker
from lifelong_nav.sweeps.cache import RunCache, _sha256, run_key
from lifelong_nav.sweeps.outputs import _export_run, write_outputs
from lifelong_nav.sweeps.spec import OUTPUTS
from lifelong_nav.sweeps.worker import execute_run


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
    # The worker side goes to the workers by value, with each task: a dask-worker needs the tools, not this
    # package (worker.py). Only these two modules: everything their functions use is standard library.
    for module in (tools, worker):
        cloudpickle.register_pickle_by_value(module)
    state = _SweepRun(sweep, runs, cache, runs_dir, scheduler, workers, rerun, nice, progress, client, stream)
    t_loop = state.execute()
    results = [state.outcomes[r.index] for r in runs if r.index in state.outcomes]
    paths = write_outputs(sweep, results, out_dir)
    failed = sum(1 for o in results if o.record.get("status") != "ok")
    timing = state.timing
    return {"runs": len(results), "failed": failed, "cached": sum(1 for o in results if o.cached),
            "results": paths["results"], "summary": paths["summary"], "plots": paths["plots"],
            "wall_s": round(time.time() - t_start, 3), "loop_s": round(t_loop, 3),
            "startup_s": round(timing["startup_s"], 3),
            "tool_s": round(timing["tool_s"], 3), "tool_cpu_s": round(timing["tool_cpu_s"], 3),
            "fresh_runs": timing["fresh"]}


class _SweepRun(object):
    """One run_sweep call: takes each run from the cache or submits it to the workers once its upstream runs are
    done, stores what the workers send back and exports every finished run to the runs folder."""

    def __init__(self, sweep, runs, cache, runs_dir, scheduler, workers, rerun, nice, progress, client, stream):
        self.sweep, self.runs, self.cache, self.runs_dir = sweep, runs, cache, runs_dir
        self.scheduler, self.workers, self.rerun, self.nice, self.progress = scheduler, workers, rerun, nice, progress
        self.dependents = {r.index: [] for r in runs}
        for r in runs:
            for d in r.deps.values():
                self.dependents[d.index].append(r)
        self.outcomes = {}
        self.file_cache = {}
        self.prog = Progress(len(runs), stream, progress)
        self.topic = "lifelong_nav-sweep-%s" % uuid.uuid4().hex
        self.timing = {"tool_s": 0.0, "tool_cpu_s": 0.0, "fresh": 0, "startup_s": 0.0}
        self.inflight = {}     # key -> [runs]
        self.client, self.subscribed = client, False
        self.stack = contextlib.ExitStack()
        import queue
        self.done, self.pending = queue.Queue(), 0   # finished futures (put by Dask's callback thread), in flight

    def execute(self):
        """Start the runs that need no upstream run and complete runs as the workers finish them, until none is in
        flight; returns the wall seconds of that loop."""
        with self.stack:
            self.prog.start()
            t_loop = time.time()
            try:
                for r in self.runs:
                    if not r.deps and r.index not in self.outcomes:
                        self.start(r)
                while self.pending:
                    fut = self.done.get()
                    self.pending -= 1
                    self.complete(fut)
            finally:
                self.prog.close()
                if self.subscribed:
                    with contextlib.suppress(Exception):
                        self.client.unsubscribe_topic(self.topic)
            t_loop = time.time() - t_loop
        return t_loop

    def read(self, path):
        if path not in self.file_cache:
            with open(path, "rb") as f:
                self.file_cache[path] = f.read()
        return self.file_cache[path]

    def prepare(self, run):
        """(key, payload) of a run whose upstream runs are done."""
        info = self.sweep.tools[run.stage.tool]
        inputs, digests = {}, {}
        for role, f in run.inputs.items():
            data = self.read(f["path"])
            inputs[role] = {"name": os.path.basename(f["path"]), "data": data}
            digests[role] = _sha256(data)
        for role, up in run.deps.items():
            data = self.read(self.cache.file(self.outcomes[up.index].record["key"], "out"))
            inputs[role] = {"name": up.name + ".model", "data": data}
            digests[role] = _sha256(data)
        key = run_key(info.name, info.build_id, run.options, digests)
        payload = {"tool": info.name, "tool_path": info.path, "build_id": info.build_id, "key": key,
                   "topic": self.topic, "options": [(k, v) for k, v in sorted(run.options.items())],
                   "inputs": inputs, "outputs": list(OUTPUTS[info.name]), "nice": self.nice,
                   "quiet": "quiet" in info.options}
        return key, payload

    def finish(self, run, record, cached):
        """Record a finished run, then start (or fail) each dependent run whose upstream runs are all done."""
        self.outcomes[run.index] = _Outcome(run, record, cached)
        _export_run(run, record, self.cache, self.runs_dir)
        ok = record.get("status") == "ok"
        self.prog.finish(record.get("key") if not cached else None, ok, cached)
        for j in self.dependents[run.index]:
            if all(d.index in self.outcomes for d in j.deps.values()):
                bad = [d for d in j.deps.values() if self.outcomes[d.index].record.get("status") != "ok"]
                if bad:
                    self.finish(j, {"status": "failed", "error": "upstream run %s failed" % bad[0].name, "key": None,
                                    "stderr": ""}, False)
                else:
                    self.start(j)

    def start(self, run):
        """A run from the cache, joined to an identical run in flight, or submitted."""
        key, payload = self.prepare(run)
        rec = None if (self.rerun or not run.stage.reuse) else self.cache.lookup(key)
        if rec is not None:
            self.finish(run, rec, True)
        elif key in self.inflight:
            self.inflight[key].append(run)
        else:
            self.inflight[key] = [run]
            fut = self.submit(payload, "lifelong_nav-run-" + key, run.depth)
            self.pending += 1
            fut.add_done_callback(self.done.put)

    def complete(self, fut):
        """Store what a finished future brought back and finish every run waiting for it."""
        key = fut.key[len("lifelong_nav-run-"):]
        base, files = self._record_of(fut, key)
        group = self.inflight.pop(key)
        first = group[0]
        info = self.sweep.tools[first.stage.tool]
        base.update({"tool": info.name, "build_id": info.build_id,
                     "options": {k: v for k, v in sorted(first.options.items()) if not isinstance(v, dict)}})
        rec = self.cache.store(key, base, files)
        for run in group:
            self.finish(run, rec, False)

    def _record_of(self, fut, key):
        """(record, output files) of a finished future; its tool time goes to the timing of fresh runs."""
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
            self.timing["tool_s"] += res.get("run_s") or 0.0
            self.timing["tool_cpu_s"] += res.get("cpu_s") or 0.0
            self.timing["fresh"] += 1
        return base, files

    def submit(self, payload, key, priority):
        """The cluster starts with the first run that is not cached."""
        if self.client is None:
            t0 = time.time()
            self.client = self.stack.enter_context(dask_client(self.scheduler, self.workers))
            self.timing["startup_s"] = time.time() - t0
        if self.progress and not self.subscribed:
            self.client.subscribe_topic(self.topic, self.prog.event)
            self.subscribed = True
        return self.client.submit(execute_run, payload, key=key, pure=False, priority=priority)

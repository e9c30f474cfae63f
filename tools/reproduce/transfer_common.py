"""Shared machinery of the transfer reproduction scripts: find the tools, run `train` / `transfer` for many
seeds in parallel (cached by command line, so an interrupted reproduction resumes), summarise with
lifelong_nav.transfer_metrics and write Markdown tables.

Raw runs (models, per-episode CSVs, JSON) go to a work directory outside the repository
(default build/reproduce/transfer); only summaries and figures go to docs/results/transfer/.
"""

import concurrent.futures
import hashlib
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from lifelong_nav import transfer_metrics as tm  # noqa: E402

MAPS = os.path.join(ROOT, "maps")
RESULTS = os.path.join(ROOT, "docs", "results", "transfer")


def find_tool(name, build_dir):
    for d in (os.path.join(build_dir, "devel", "lib", "lifelong_nav"), build_dir, os.path.join(build_dir, "bin")):
        p = os.path.join(d, name)
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    raise SystemExit("cannot find the '%s' tool under %s (build first: make build)" % (name, build_dir))


def write_atomic(path, text):
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp_", dir=d)
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


class Runner(object):
    """Runs the C++ tools with caching; every result is the tool's JSON (without the bulky failure list)."""

    def __init__(self, build_dir, work_dir, jobs=2, verbose=True):
        self.train_bin = find_tool("train", build_dir)
        self.transfer_bin = find_tool("transfer", build_dir)
        self.work = os.path.abspath(work_dir)
        self.jobs = max(1, jobs)
        self.verbose = verbose
        os.makedirs(self.work, exist_ok=True)

    def _run(self, cmd, outdir, stem):
        key = hashlib.sha1(" ".join(cmd[1:]).encode()).hexdigest()[:12]
        os.makedirs(outdir, exist_ok=True)
        jpath = os.path.join(outdir, stem + ".json")
        if os.path.exists(jpath):
            with open(jpath) as f:
                cached = json.load(f)
            if cached.get("_key") == key:
                return cached
        p = subprocess.run(["nice", "-n", "10"] + cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           universal_newlines=True)
        if p.returncode != 0:
            raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd), p.returncode, p.stderr.strip()[-2000:]))
        out = json.loads(p.stdout.strip().splitlines()[-1])
        out.pop("failures", None)
        out["_key"] = key
        out["_cmd"] = " ".join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c for c in cmd)
        write_atomic(jpath, json.dumps(out))
        if self.verbose:
            sys.stderr.write("  %s  test %.3f  %s\n" % (stem, out.get("test_success_rate", -1), os.path.relpath(jpath, self.work)))
        return out

    def train(self, map_path, seed, profile="paper", episodes=None, tag=None):
        name = os.path.splitext(os.path.basename(map_path))[0]
        outdir = os.path.join(self.work, "models")
        stem = "%s_%s_s%d" % (tag or name, profile, seed)
        model = os.path.join(outdir, stem + ".model")
        cmd = [self.train_bin, "--map", map_path, "--profile", profile, "--seed", str(seed), "--quiet", "--out", model]
        if episodes:
            cmd += ["--episodes", str(episodes)]
        out = self._run(cmd, outdir, stem)
        out["model"] = model
        return out

    def transfer(self, group, source_map, source_model, map_path, variant, seed, episodes=None, extra=(),
                 eval_every=100):
        outdir = os.path.join(self.work, group)
        stem = "%s_s%d" % (variant, seed)
        model = os.path.join(outdir, stem + ".model")
        log = os.path.join(outdir, stem + "_train.csv")
        curve = os.path.join(outdir, stem + "_eval.csv")
        cmd = [self.transfer_bin, "--source-map", source_map, "--source-model", source_model, "--map", map_path,
               "--variant", variant, "--seed", str(seed), "--eval-every", str(eval_every), "--quiet",
               "--out", model, "--log", log, "--curve", curve] + list(extra)
        if episodes:
            cmd += ["--episodes", str(episodes)]
        out = self._run(cmd, outdir, stem)
        out.update({"model": model, "log": log, "curve_file": curve})
        return out

    def parallel(self, fn, items):
        """fn(*item) for every item, `jobs` at a time; results in item order."""
        with concurrent.futures.ThreadPoolExecutor(self.jobs) as ex:
            return list(ex.map(lambda it: fn(*it), items))


# ---------------------------------------------------------------------------------------------------------
# Summaries
# ---------------------------------------------------------------------------------------------------------

def load_runs(results):
    """Per-run success sequences and evaluation curves from transfer JSON results."""
    runs = []
    for r in results:
        tr = tm.read_training_csv(r["log"])
        ev = tm.read_evaluation_csv(r["curve_file"])
        runs.append({"success": tr["success"], "eval_episode": ev["episode"], "eval_test": ev["test_success_rate"],
                     "json": r})
    return runs


def test_success_at(run, episode):
    """Testing success at an evaluation episode; after an early stop, the last value carries on."""
    best = None
    for e, v in zip(run["eval_episode"], run["eval_test"]):
        if e <= episode:
            best = v
    return best


def moving_success_at(run, episode, window=100):
    s = run["success"][:episode]
    if len(s) < episode or not s:
        return None
    w = s[-window:]
    return sum(w) / float(len(w))


def fmt_ci(stat, pct=False, digits=None):
    """'mean [lo, hi]' (percent when pct), with '(k/n never)' when some runs never reached it."""
    if stat["mean"] is None:
        return "never (%d/%d)" % (stat["n_missing"], stat["n_missing"])
    if pct:
        s = "%.1f %% [%.1f, %.1f]" % (100 * stat["mean"], 100 * stat["lo"], 100 * stat["hi"])
    else:
        d = 0 if digits is None else digits
        s = "%.*f [%.*f, %.*f]" % (d, stat["mean"], d, stat["lo"], d, stat["hi"])
    if stat["n_missing"]:
        s += " (%d/%d never)" % (stat["n_missing"], stat["n"] + stat["n_missing"])
    return s


def censored(values, budget):
    """Replace None (never reached) by the run's budget: a lower bound on the true value."""
    return [budget if v is None else v for v in values]


def metric_summary(runs, threshold=tm.DEFAULT_THRESHOLD, window=tm.DEFAULT_WINDOW):
    js = [tm.jumpstart(r["success"], window) for r in runs]
    tt = [tm.time_to_threshold(r["success"], threshold, window) for r in runs]
    tc = [tm.time_to_converge(r["eval_episode"], r["eval_test"]) for r in runs]
    return {"jumpstart": js, "time_to_threshold": tt, "time_to_converge": tc}


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------------------------------
# One map change: a source model per seed, then every configuration for every seed
# ---------------------------------------------------------------------------------------------------------

def run_change(runner, group, source_map, target_map, seeds, configs, source_profile="paper", source_models=None):
    """configs: list of (label, variant, extra_args, episodes). Returns (sources, {label: [result per seed]}).

    `source_models` (one per seed) replaces training a source model on `source_map` per seed.
    """
    if source_models is None:
        sources = runner.parallel(lambda s: runner.train(source_map, s, source_profile), [(s,) for s in seeds])
    else:
        sources = [{"model": m} for m in source_models]
    out = {}
    for label, variant, extra, episodes in configs:
        items = [(i, s) for i, s in enumerate(seeds)]
        out[label] = runner.parallel(
            lambda i, s: runner.transfer("%s/%s" % (group, label), source_map, sources[i]["model"], target_map,
                                         variant, s, episodes, extra), items)
    return sources, out


def summarise(results, budget, threshold=tm.DEFAULT_THRESHOLD):
    """Metrics of one configuration over seeds: mean_ci dicts plus the raw per-seed values."""
    runs = load_runs(results)
    m = metric_summary(runs, threshold)
    s = {
        "n": len(runs),
        "jumpstart": tm.mean_ci(m["jumpstart"]),
        "time_to_threshold": tm.mean_ci(m["time_to_threshold"]),
        "time_to_converge": tm.mean_ci(m["time_to_converge"]),
        "time_to_converge_censored": tm.mean_ci(censored(m["time_to_converge"], budget)),
        "final_test_success": tm.mean_ci([r["json"]["test_success_rate"] for r in runs]),
        "per_seed": m,
    }
    return runs, s


def paired_ratio(num, den):
    """Mean and 95 % interval of per-seed ratios num[i] / den[i] over seeds where both exist and den > 0."""
    rs = [a / float(b) for a, b in zip(num, den) if a is not None and b is not None and b > 0]
    return tm.mean_ci(rs)

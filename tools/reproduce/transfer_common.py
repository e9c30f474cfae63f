"""Shared machinery of the transfer reports: read the runs of a transfer sweep (tools/reproduce/transfer_*.yaml,
run by the sweep runner, docs/sweeps.md), summarise them with lifelong_nav.transfer_metrics and write Markdown
tables.

Raw runs (models, per-episode CSVs, JSON) stay in the sweep's output directory (default
build/reproduce/transfer_*); only summaries and figures go to docs/results/transfer/.
"""

import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from lifelong_nav import transfer_metrics as tm  # noqa: E402
from lifelong_nav.sweeps.outputs import load_results, write_atomic  # noqa: E402,F401

MAPS = os.path.join(ROOT, "maps")
RESULTS = os.path.join(ROOT, "docs", "results", "transfer")


class Sweep(object):
    """The finished runs of a transfer sweep, by stage: every result is the tool's JSON plus `model`, `log`,
    `curve_file` (the run's files), `grid` (its grid labels) and `run` (its name)."""

    def __init__(self, results_dir):
        records, self.stages = load_results(results_dir, with_stages=True)
        bad = [r for r in records if r["status"] != "ok"]
        if bad:
            raise SystemExit("%s: %d runs failed (first: %s: %s); run the sweep again to retry them"
                             % (results_dir, len(bad), bad[0]["run"], bad[0]["error"]))
        self.runs = {}
        for r in records:
            d = dict(r["json"])
            d.update({"model": r["files"].get("out"), "log": r["files"].get("log"),
                      "curve_file": r["files"].get("curve"), "grid": r["grid"], "run": r["run"]})
            self.runs.setdefault(r["stage"], []).append(d)

    def stage(self, name):
        for s in self.stages:
            if s["name"] == name:
                return s
        raise SystemExit("the sweep has no stage '%s'" % name)

    def fixed(self, stage):
        return self.stage(stage)["fixed"]

    def configs(self, stage, key):
        """[(label, variant, extra options as command-line words)] of a stage's grid key, in sweep-file order."""
        values = dict((k, v) for k, v in self.stage(stage)["grid"])[key]
        out = []
        for b in values:
            extra = []
            for k, v in b.items():
                if k in ("name", "variant"):
                    continue
                extra += ["--" + k] if v is True else ["--" + k, str(v)]
            out.append((b["name"], b["variant"], extra))
        return out

    def bundle(self, stage, key, label):
        """The options of one value (a mapping with that name) of a stage's grid key."""
        for b in dict((k, v) for k, v in self.stage(stage)["grid"])[key]:
            if b["name"] == label:
                return b
        raise SystemExit("stage '%s' has no %s '%s'" % (stage, key, label))

    def seeds(self, stage):
        return sorted({r["grid"]["seed"] for r in self.runs.get(stage, [])})

    def select(self, stage, **labels):
        """The results of a stage whose grid labels are these, in seed order."""
        rs = [r for r in self.runs.get(stage, []) if all(r["grid"].get(k) == v for k, v in labels.items())]
        return sorted(rs, key=lambda r: r["grid"]["seed"])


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

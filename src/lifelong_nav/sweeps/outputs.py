"""What a sweep writes into DIR (docs/sweeps.md, "What DIR gets"): runs/ (hard links into the cache, the tool's
JSON with this sweep's paths), results.csv, results.json, summary.csv and the plots; load_results reads them back.
Every file goes through write_atomic.
"""

import csv
import io
import json
import os
import shutil
import uuid

from lifelong_nav import files
from lifelong_nav.sweeps.worker import _substitute

METRICS = ("test_success_rate", "optimal_path_rate", "episodes", "env_steps", "wall_s")
RUN_COLUMNS = ("stage", "run", "status", "error", "key", "cached", "worker", "run_s", "cpu_s", "model_file",
               "log_file", "curve_file")
SEED_KEY = "seed"                             # the replicate key of summary.csv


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


def _render(value, paths):
    """Placeholders (<input:role>, <output:role>) replaced by this sweep's paths ({placeholder: path})."""
    return _substitute(value, list(paths.items()))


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

"""β-decay transfer learning metrics for the published tables (docs/transfer.md), ROS-free.

What is here:

* β₀ of a map change (paper eq. 7) and the Taylor & Stone metrics jumpstart, time-to-threshold and time-to-converge
  (``None`` when never reached): the core's own functions (``lifelong_nav._core``: StateMatching, jumpstart,
  timeToThreshold, timeToConverge, MovingSuccess), the ones the ``transfer`` tool's JSON reports, with the same
  tolerances and defaults.
* Reading a run's CSV files, mean and 95 % t-interval over seeds (report aggregation, Python's own).
* Plots (matplotlib, Agg backend): training success curves TL vs non-TL with bands (paper Fig. 16)
  and testing success vs episodes (paper Table 6).

CSV formats (written by the C++ trainer, see docs/transfer.md)::

    training:   episode,epsilon,beta,reward,success,steps,choice_experience,choice_explore,choice_exploit
    evaluation: episode,test_success_rate,optimal_path_rate

``episode`` is 1-based in the training CSV (the row of the k-th episode has episode == k); in the
evaluation CSV it is the number of training episodes done before that evaluation (0 = untrained).
Extra columns are ignored; only ``episode`` and ``success`` (training) or ``episode`` and
``test_success_rate`` (evaluation) are required.

Run as a tool: ``python3 -m lifelong_nav.transfer_metrics beta0 SOURCE.yaml TARGET.yaml`` or
``... metrics TRAIN.csv [--eval EVAL.csv] [--threshold T]``; each prints one JSON object.
"""

import csv
import io
import json
import math
import os
import sys

from lifelong_nav import _core
from lifelong_nav.files import read_input, write_atomic
from lifelong_nav.topomap import TopoMap, load_map

DEFAULT_THRESHOLD = _core.DEFAULT_THRESHOLD  # the paper's training success threshold (house, after 1800 episodes)
DEFAULT_WINDOW = _core.DEFAULT_WINDOW  # episodes in the jumpstart and in the moving training success
DEFAULT_POSITION_TOLERANCE = _core.DEFAULT_POSITION_TOLERANCE  # m, two nodes closer than this are "the same place"


class TransferMetricsError(ValueError):
    """A CSV file that cannot be read; the message names the file and what is wrong."""


# ---------------------------------------------------------------------------------------------
# Maps and β₀ (the core's StateMatching)
# ---------------------------------------------------------------------------------------------

def _as_map(m):
    """A map given as a path or a loaded :class:`lifelong_nav.topomap.TopoMap`."""
    return m if isinstance(m, TopoMap) else load_map(m)


def _matching(source, target, by_position, tolerance):
    return _core.StateMatching(source.core, target.core, by_position=by_position, position_tolerance=tolerance)


def match_states(source, target, by_position=False, tolerance=DEFAULT_POSITION_TOLERANCE):
    """Map each target state name that has a counterpart in the source to that source state name.

    By name first (``U`` ↔ ``U``). With `by_position`, a target node whose name is not in the source is
    matched to the nearest unmatched source node within `tolerance` metres (a renamed place).
    """
    source, target = _as_map(source), _as_map(target)
    m = _matching(source, target, by_position, tolerance)
    out = {}
    for t in range(target.num_states):
        s = m.source_state(t)
        if s >= 0:
            out[target.core.state_name(t)] = source.core.state_name(s)
    return out


def beta0(source, target, by_position=False, tolerance=DEFAULT_POSITION_TOLERANCE):
    """β₀ = |S_target ∩ S_source| / |S_target| (eq. 7), with U counted in both maps."""
    source, target = _as_map(source), _as_map(target)
    return _matching(source, target, by_position, tolerance).beta0


# ---------------------------------------------------------------------------------------------
# CSV runs
# ---------------------------------------------------------------------------------------------

def _read_csv(path, required):
    data = read_input(path, "CSV file", TransferMetricsError)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise TransferMetricsError("%s: not a UTF-8 text file" % path)
    try:
        reader = csv.DictReader(io.StringIO(text, newline=""))
        if reader.fieldnames is None:
            raise TransferMetricsError("%s: empty CSV" % path)
        missing = [c for c in required if c not in reader.fieldnames]
        if missing:
            raise TransferMetricsError("%s: missing column(s) %s" % (path, ", ".join(missing)))
        cols = {c: [] for c in reader.fieldnames}
        for lineno, row in enumerate(reader, start=2):
            for c in reader.fieldnames:
                v = row.get(c)
                if v is None or v == "":
                    if c in required:
                        raise TransferMetricsError("%s:%d: empty '%s'" % (path, lineno, c))
                    cols[c].append(None)
                    continue
                try:
                    cols[c].append(float(v))
                except ValueError:
                    if c in required:
                        raise TransferMetricsError("%s:%d: '%s' is not a number: %r" % (path, lineno, c, v))
                    cols[c].append(v)
    except csv.Error as e:
        raise TransferMetricsError("%s: not a CSV file (%s)" % (path, e))
    for lineno, e in enumerate(cols["episode"], start=2):
        if not (math.isfinite(e) and 0 <= e < 2 ** 31):
            raise TransferMetricsError("%s:%d: 'episode' is not an episode number: %r" % (path, lineno, e))
    cols["episode"] = [int(round(e)) for e in cols["episode"]]
    return cols


def read_training_csv(path):
    """Columns of a training CSV as lists (numbers as float, `episode` as int)."""
    return _read_csv(path, ("episode", "success"))


def read_evaluation_csv(path):
    """Columns of an evaluation CSV as lists (numbers as float, `episode` as int)."""
    return _read_csv(path, ("episode", "test_success_rate"))


def _flags(success):
    """0/1 episode outcomes as ints (the CSV reader gives floats); anything else is refused."""
    out = []
    for k, v in enumerate(success):
        if v not in (0, 1):
            raise TransferMetricsError("success of episode %d must be 0 or 1, got %r" % (k + 1, v))
        out.append(int(v))
    return out


def moving_success(success, window=DEFAULT_WINDOW):
    """Trailing moving mean of a 0/1 sequence; entry k averages episodes max(0, k-window+1)..k (MovingSuccess)."""
    return _core.moving_success(_flags(success), window)


def jumpstart(success, window=DEFAULT_WINDOW):
    """Mean training success over the first `window` episodes (fewer if the run is shorter); None if empty."""
    return _core.jumpstart(_flags(success), window)


def time_to_threshold(success, threshold=DEFAULT_THRESHOLD, window=DEFAULT_WINDOW):
    """First 1-based episode k >= `window` at which the `window`-episode moving training success reaches
    `threshold` (only full windows count, so one lucky first episode does not count as reaching 42.5 %); None when
    never reached."""
    return _core.time_to_threshold(_flags(success), threshold, window)


def time_to_converge(eval_episodes, test_success):
    """First evaluation episode at which testing success reaches 100 %; None if never. Evaluations whose rate is
    missing (None) are skipped."""
    pairs = [(int(e), float(r)) for e, r in zip(eval_episodes, test_success) if r is not None]
    return _core.time_to_converge([e for e, _ in pairs], [r for _, r in pairs])


def _episode(episodes, k):
    """The CSV's episode number of the k-th row (1-based), None for None."""
    return None if k is None else int(episodes[k - 1])


def run_metrics(training_csv, evaluation_csv=None, threshold=DEFAULT_THRESHOLD, window=DEFAULT_WINDOW):
    """The three transfer metrics of one run (dict; a metric is None when never reached or not available)."""
    tr = read_training_csv(training_csv)
    out = {
        "episodes": len(tr["success"]),
        "jumpstart": jumpstart(tr["success"], window),
        "time_to_threshold": _episode(tr["episode"], time_to_threshold(tr["success"], threshold, window)),
        "time_to_converge": None,
        "final_test_success_rate": None,
    }
    if evaluation_csv is not None:
        ev = read_evaluation_csv(evaluation_csv)
        out["time_to_converge"] = time_to_converge(ev["episode"], ev["test_success_rate"])
        if ev["test_success_rate"]:
            out["final_test_success_rate"] = ev["test_success_rate"][-1]
    return out


# ---------------------------------------------------------------------------------------------
# Statistics over seeds
# ---------------------------------------------------------------------------------------------

# Two-sided 95 % Student t quantiles t_{0.975, df}, df = 1..30.
_T975 = (12.706204736, 4.302652730, 3.182446305, 2.776445105, 2.570581836, 2.446911851, 2.364624252,
         2.306004135, 2.262157163, 2.228138852, 2.200985160, 2.178812830, 2.160368656, 2.144786688,
         2.131449546, 2.119905299, 2.109815578, 2.100922040, 2.093024054, 2.085963447, 2.079613845,
         2.073873068, 2.068657610, 2.063898562, 2.059538553, 2.055529439, 2.051830516, 2.048407142,
         2.045229642, 2.042272456)


def t_quantile_975(df):
    """t_{0.975} with `df` degrees of freedom (table to 30, Cornish-Fisher expansion beyond)."""
    if df < 1:
        raise ValueError("degrees of freedom must be >= 1, got %r" % df)
    if df <= len(_T975):
        return _T975[df - 1]
    z = 1.959963984540054
    g1 = (z ** 3 + z) / 4.0
    g2 = (5 * z ** 5 + 16 * z ** 3 + 3 * z) / 96.0
    g3 = (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / 384.0
    return z + g1 / df + g2 / df ** 2 + g3 / df ** 3


def mean_ci(values):
    """Mean and 95 % t-interval of the values that are not None.

    Returns a dict: mean, lo, hi, half_width, n (values used), n_missing (None values: runs that never
    reached the metric). With one value the interval is that value; with none, every number is None.
    """
    xs = [float(v) for v in values if v is not None]
    n, missing = len(xs), sum(1 for v in values if v is None)
    if n == 0:
        return {"mean": None, "lo": None, "hi": None, "half_width": None, "n": 0, "n_missing": missing}
    m = sum(xs) / n
    if n == 1:
        h = 0.0
    else:
        var = sum((x - m) ** 2 for x in xs) / (n - 1)
        h = t_quantile_975(n - 1) * math.sqrt(var / n)
    return {"mean": m, "lo": m - h, "hi": m + h, "half_width": h, "n": n, "n_missing": missing}


def aggregate_runs(runs, threshold=DEFAULT_THRESHOLD, window=DEFAULT_WINDOW):
    """Metrics over seeds: `runs` is a list of (training_csv, evaluation_csv or None).

    Returns {"runs": [per-run metrics], "jumpstart": mean_ci, "time_to_threshold": ..., "time_to_converge": ...}.
    """
    per = [run_metrics(t, e, threshold, window) for t, e in runs]
    out = {"runs": per}
    for key in ("jumpstart", "time_to_threshold", "time_to_converge", "final_test_success_rate"):
        out[key] = mean_ci([r[key] for r in per])
    return out


def ratio(numerator, denominator):
    """numerator / denominator, or None when either is missing or the denominator is 0."""
    if numerator is None or denominator is None or denominator == 0:
        return None
    return float(numerator) / float(denominator)


def curve_band(curves):
    """Point-wise mean and 95 % t-interval of equally indexed curves (truncated to the shortest).

    Returns (mean, lo, hi) lists.
    """
    if not curves:
        return [], [], []
    n = min(len(c) for c in curves)
    mean, lo, hi = [], [], []
    for k in range(n):
        s = mean_ci([c[k] for c in curves])
        mean.append(s["mean"])
        lo.append(s["lo"])
        hi.append(s["hi"])
    return mean, lo, hi


# ---------------------------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------------------------

def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path, dpi=110):
    """Write a matplotlib figure to `path` as PNG atomically (files.write_atomic), creating its folder; the figure
    stays open."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    write_atomic([(path, lambda f: fig.savefig(f, dpi=dpi, format="png"))])


def _finish(plt, fig, ax, title, path):
    """Title, grid and legend shared by the curve plots; save atomically and close."""
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def plot_training_success(groups, path, window=DEFAULT_WINDOW, threshold=DEFAULT_THRESHOLD,
                          title="Training success rate: transfer vs. non-transfer"):
    """Fig. 16 analogue: `groups` maps a label to a list of per-seed 0/1 success sequences.

    Draws the `window`-episode moving training success, mean over seeds with its 95 % band, and the
    threshold line. Writes a PNG atomically to `path`.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, runs in groups.items():
        curves = [moving_success(r, window) for r in runs]
        mean, lo, hi = curve_band(curves)
        x = list(range(1, len(mean) + 1))
        line, = ax.plot(x, mean, label="%s (n=%d)" % (label, len(runs)))
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
    if threshold is not None:
        ax.axhline(threshold, color="k", linestyle="--", linewidth=0.8, label="threshold %.3g" % threshold)
    ax.set_xlabel("training episode")
    ax.set_ylabel("training success (%d-episode moving mean)" % window)
    ax.set_ylim(-0.02, 1.02)
    _finish(plt, fig, ax, title, path)


def plot_testing_success(groups, path, title="Testing success rate vs. training episodes"):
    """Table 6 analogue: `groups` maps a label to a list of per-seed (episodes, test_success) pairs.

    Draws mean testing success with its 95 % band at the evaluation points. Writes a PNG to `path`.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, runs in groups.items():
        mean, lo, hi = curve_band([list(r[1]) for r in runs])
        x = list(runs[0][0])[:len(mean)]
        line, = ax.plot(x, mean, marker=".", label="%s (n=%d)" % (label, len(runs)))
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.axhline(1.0, color="k", linestyle=":", linewidth=0.8)
    ax.set_xlabel("training episodes")
    ax.set_ylabel("testing success rate")
    ax.set_ylim(-0.02, 1.05)
    _finish(plt, fig, ax, title, path)


# ---------------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------------

def main(argv=None):
    import argparse
    p = argparse.ArgumentParser(prog="transfer_metrics", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd")
    b = sub.add_parser("beta0", help="β₀ of a map change")
    b.add_argument("source")
    b.add_argument("target")
    b.add_argument("--by-position", action="store_true")
    b.add_argument("--tolerance", type=float, default=DEFAULT_POSITION_TOLERANCE, help="metres")
    m = sub.add_parser("metrics", help="jumpstart, time-to-threshold, time-to-converge of a run")
    m.add_argument("training_csv")
    m.add_argument("--eval", dest="evaluation_csv")
    m.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD)
    m.add_argument("--window", type=int, default=DEFAULT_WINDOW)
    args = p.parse_args(argv)
    try:
        if args.cmd == "beta0":
            src, tgt = load_map(args.source), load_map(args.target)
            m = _matching(src, tgt, args.by_position, args.tolerance)
            out = {"beta0": m.beta0, "matched": m.matched, "target_states": m.target_states,
                   "source_states": src.num_states}
        elif args.cmd == "metrics":
            out = run_metrics(args.training_csv, args.evaluation_csv, args.threshold, args.window)
        else:
            p.print_usage(sys.stderr)
            return 2
    except ValueError as e:  # TransferMetricsError, FileError and every core error (lifelong_nav._core)
        sys.stderr.write("transfer_metrics: %s\n" % e)
        return 2
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The sweep command line (docs/sweeps.md; scripts/sweep):
rosrun lifelong_nav sweep SWEEP.yaml --out DIR [--scheduler tcp://HOST:8786] [--workers N]
"""

import json
import os
import sys

from lifelong_nav.sweeps import SweepError
from lifelong_nav.sweeps.runner import run_sweep
from lifelong_nav.sweeps.spec import load_sweep, select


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

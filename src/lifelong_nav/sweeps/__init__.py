"""The experiment runner: sweeps of the C++ tools (train, transfer, evaluate) on dask.distributed (docs/sweeps.md).

A run is one tool invocation. Its key is a SHA-256 of the tool's build id (the bytes of the tool binary and of
the project's shared libraries it loads), its options and the contents of its input files, so a changed input or
a new build reruns it and nothing stale is reused. Runs execute on Dask workers that share no file system with
the caller: the worker writes the inputs into a private temporary directory, runs the tool there and returns its
stdout JSON, stderr and the bytes of every output file; the caller writes them atomically into the run cache.

One job a module:
  tools    where the tools are and their build ids (also run on the workers)
  worker   execute_run: one run on a Dask worker; with tools, standard library only and shipped by value, so a
           `dask-worker` needs the build (the tools) but not this package
  spec     sweep files: stages, grids and the runs they expand to (load_sweep, select)
  cache    run keys and the run cache
  runner   the cluster, the progress line and the scheduling of a sweep's runs (run_sweep)
  outputs  what DIR gets: results.csv/.json, summary.csv, plots, runs/ (write_outputs, load_results)
  cli      the `sweep` command (scripts/sweep)
"""


class SweepError(Exception):
    """A bad sweep file or command line; the message names the file and the item at fault (exit 2)."""

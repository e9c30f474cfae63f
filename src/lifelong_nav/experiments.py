"""Compatibility module for users' scripts: the experiment runner's public names, from lifelong_nav.sweeps.

The runner (docs/sweeps.md) lives in the package lifelong_nav.sweeps, one job a module: tools (where the tools
are, build ids), worker (execute_run, shipped to the Dask workers by value), spec (sweep files), cache (run keys,
the run cache), runner (run_sweep), outputs (results, summary, plots, load_results) and cli (the `sweep`
command). The project's own code imports from those modules; this one only re-exports them, so that
`from lifelong_nav import experiments` keeps working. Add nothing here.
"""

import sys

from lifelong_nav.sweeps import SweepError
from lifelong_nav.sweeps.cache import KEY_VERSION, RunCache, run_key
from lifelong_nav.sweeps.cli import main
from lifelong_nav.sweeps.outputs import (METRICS, RUN_COLUMNS, SEED_KEY, load_results, summarise, write_atomic,
                                         write_outputs, write_plots)
from lifelong_nav.sweeps.runner import Progress, dask_client, run_sweep
from lifelong_nav.sweeps.spec import (MAP_OPTIONS, MAPS, MODEL_OPTIONS, OUTPUTS, RUNNER_OPTIONS, TOOLS, TOP_KEYS, Run,
                                      Stage, Sweep, load_sweep, select)
from lifelong_nav.sweeps.tools import (LIBRARY_PATTERN, ROOT, ToolInfo, build_id, find_tool, project_libraries,
                                       tool_candidates, tool_command)
from lifelong_nav.sweeps.worker import OUTPUT_FILES, execute_run

__all__ = ["KEY_VERSION", "LIBRARY_PATTERN", "MAPS", "MAP_OPTIONS", "METRICS", "MODEL_OPTIONS", "OUTPUTS",
           "OUTPUT_FILES", "Progress", "ROOT", "RUNNER_OPTIONS", "RUN_COLUMNS", "Run", "RunCache", "SEED_KEY", "Stage",
           "Sweep", "SweepError", "TOOLS", "TOP_KEYS", "ToolInfo", "build_id", "dask_client", "execute_run",
           "find_tool", "load_results", "load_sweep", "main", "project_libraries", "run_key", "run_sweep", "select",
           "summarise", "tool_candidates", "tool_command", "write_atomic", "write_outputs", "write_plots"]

if __name__ == "__main__":
    sys.exit(main())

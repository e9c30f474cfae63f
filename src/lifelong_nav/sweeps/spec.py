"""Sweep files (docs/sweeps.md, "The sweep file"): stages, grids, bundles and {from: STAGE}, checked against the
tools' --help and expanded into runs with their options and inputs resolved (load_sweep); --only (select).
"""

import os
import re
import subprocess

from lifelong_nav.sweeps import SweepError
from lifelong_nav.sweeps.tools import ROOT, ToolInfo

MAPS = os.path.join(ROOT, "maps")

TOOLS = ("train", "transfer", "evaluate")
MAP_OPTIONS = ("map", "source-map")           # a name under maps/ or a path
MODEL_OPTIONS = ("source-model", "model")     # a path, or {from: STAGE}: the model of a run of that stage
OUTPUTS = {"train": ("out", "log", "curve"), "transfer": ("out", "log", "curve"), "evaluate": ()}
RUNNER_OPTIONS = ("out", "log", "curve", "quiet", "help")   # the runner sets these; a sweep may not
TOP_KEYS = ("tool", "grid", "fixed", "name", "cache")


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
    path = os.path.abspath(path)
    doc = _read_sweep_file(path)
    wanted = set()
    stages = _parse_stages(doc, path, wanted)
    tools = dict(tools or {})
    for t in sorted(wanted):
        if t not in tools:
            tools[t] = ToolInfo(t, build_dir)
    expander = _Expander(path, stages, tools)
    for s in stages:
        expander.expand(s, [])
    sweep = Sweep(path, stages, tools)
    _check_run_names(sweep)
    for i, r in enumerate(sweep.runs):
        r.index = i
    _validate_maps(sweep)
    return sweep


def _read_sweep_file(path):
    """The YAML document of a sweep file, a mapping."""
    import yaml
    try:
        with open(path) as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise SweepError("%s: cannot read the sweep file: %s" % (path, str(e).replace("\n", " ")))
    if not isinstance(doc, dict):
        raise SweepError("%s: a sweep file is a mapping (tool, grid, fixed) or a mapping of stages" % path)
    return doc


def _parse_stages(doc, path, wanted):
    """The stages of a sweep file, in file order: those under `stages`, or the file itself as its one stage."""
    if "stages" in doc:
        if set(doc) - {"stages"}:
            raise SweepError("%s: with stages, every other key goes inside a stage (found '%s')"
                             % (path, sorted(set(doc) - {"stages"})[0]))
        if not isinstance(doc["stages"], dict) or not doc["stages"]:
            raise SweepError("%s: stages must be a non-empty mapping of stage names to stages" % path)
        return [_parse_stage(str(n), d, "%s: stage '%s'" % (path, n), wanted) for n, d in doc["stages"].items()]
    return [_parse_stage(str(doc.get("tool")), doc, path, wanted)]


def _check_run_names(sweep):
    names = {}
    for r in sweep.runs:
        if r.name in names:
            raise SweepError("%s: runs %s and %s of stage '%s' are both named '%s'; give the stage a name template "
                             "that uses every grid key" % (sweep.path, _describe(names[r.name]), _describe(r),
                                                           r.stage.name, r.name))
        names[r.name] = r


class _Expander(object):
    """Expands the stages of one sweep file into runs, each stage after the stages it takes models from."""

    def __init__(self, path, stages, tools):
        self.path, self.stages, self.tools = path, stages, tools
        self.by_name = {s.name: s for s in stages}
        self.done, self.runs, self.base = set(), [], os.path.dirname(path)

    def expand(self, stage, chain):
        if stage.name in self.done:
            return
        if stage.name in chain:
            raise SweepError("%s: stage '%s' depends on itself through %s"
                             % (self.path, stage.name, " -> ".join(chain)))
        where0 = "%s: stage '%s'" % (self.path, stage.name) if len(self.stages) > 1 else self.path
        if stage.grid is None:
            inherited, combos = self._inherit(stage, chain, where0)
        else:
            inherited, combos = None, _cross(stage.grid)
        for n_combo, combo in enumerate(combos):
            self._add_run(stage, chain, where0, combo, inherited[n_combo] if inherited else None)
        self.done.add(stage.name)

    def _inherit(self, stage, chain, where0):
        """A stage without a grid: one run per run of the stage its one {from: STAGE} names, with that run's grid
        labels. Returns ([(option, upstream run)], [labels])."""
        opt = [k for k, v in stage.fixed.items() if isinstance(v, dict) and "from" in v][0]
        if opt not in MODEL_OPTIONS:
            raise SweepError("%s: fixed: %s: only %s can come {from: STAGE}"
                             % (where0, opt, " or ".join(MODEL_OPTIONS)))
        up = _upstream(stage.fixed[opt], [], self.by_name, stage, "%s: fixed: %s" % (where0, opt), self.expand,
                       chain + [stage.name], every=True)
        stage.grid = [(k, []) for k, _ in up[0].stage.grid] if up else []
        return [(opt, u) for u in up], [list(u.labels.items()) for u in up]

    def _add_run(self, stage, chain, where, combo, inherited):
        """The run of one grid combination (or, with `inherited`, of one upstream run's labels)."""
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
            self._resolve_option(stage, chain, where, opt, opts[opt], sources[opt], labels, inherited,
                                 options, inputs, deps)
        name = _name_for(stage.template, stage, labels, stage.fixed, where)
        stage.runs.append(Run(len(self.runs), stage, dict(labels), options, inputs, deps, name))
        self.runs.append(stage.runs[-1])

    def _resolve_option(self, stage, chain, where, opt, value, origin, labels, inherited, options, inputs, deps):
        """One option of a run into its options, and its inputs (a map or model file) or deps (an upstream run)."""
        info = self.tools[stage.tool]
        if opt in RUNNER_OPTIONS:
            raise SweepError("%s: %s: option '%s' is set by the runner" % (where, origin, opt))
        if opt not in info.options:
            raise SweepError("%s: %s: unknown option '%s' for %s (see %s --help)"
                             % (where, origin, opt, stage.tool, stage.tool))
        if inherited and opt == inherited[0]:
            deps[opt] = inherited[1]
            options[opt] = {"input": opt}
        elif opt in MAP_OPTIONS:
            inputs[opt] = {"path": _resolve_map(value, "%s: %s: %s" % (where, origin, opt), self.base),
                           "label": str(value)}
            options[opt] = {"input": opt}
        elif opt in MODEL_OPTIONS:
            if isinstance(value, dict):
                deps[opt] = _upstream(value, labels, self.by_name, stage, "%s: %s: %s" % (where, origin, opt),
                                      self.expand, chain + [stage.name])
            else:
                inputs[opt] = {"path": self._model_file(value, where, origin, opt), "label": str(value)}
            options[opt] = {"input": opt}
        else:
            if isinstance(value, (dict, list)):
                raise SweepError("%s: %s: option '%s' needs a plain value, not %r" % (where, origin, opt, value))
            s = _option_string(value, opt, opt in info.flags, "%s: %s" % (where, origin))
            if s is not False:
                options[opt] = s

    def _model_file(self, value, where, origin, opt):
        """The absolute path of a model given as a path: relative to the sweep file, else to the current
        directory."""
        p = str(value) if os.path.isabs(str(value)) else os.path.join(self.base, str(value))
        if not os.path.isfile(p) and os.path.isfile(str(value)):
            p = str(value)  # relative to the current directory
        if not os.path.isfile(p):
            raise SweepError("%s: %s: %s '%s': no such file" % (where, origin, opt, value))
        return os.path.abspath(p)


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

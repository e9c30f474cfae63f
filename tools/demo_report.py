#!/usr/bin/python3
"""demo_report --demo-dir DIR --maps MAPS_DIR --record DIR [--rtf R] [--seed S] [--elapsed SECONDS]

Write DIR/report.md and its figures from what tools/demo.sh left in DIR/runs (tool JSON results, training CSVs,
the stack_client results of the navigate goals with their /odom trajectories) and in the transfer manager's record
of the map change (--record: its episode and evaluation CSVs and summary.json): the floor plan before and after the
change with the driven trajectories over the planned routes, and the training curves of the house and of the
transfer. ROS-free.
Last stdout line: one JSON object naming the files. Exit 2 when an input is missing or malformed.
"""
import argparse
import csv
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "src"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from lifelong_nav.render import KIND_COLOURS, KIND_EDGE  # noqa: E402
from lifelong_nav.topomap import MapError, load_map  # noqa: E402
from lifelong_nav.transfer_metrics import moving_success, run_metrics  # noqa: E402
from lifelong_nav.world import Box, WorldError, load_world  # noqa: E402

DRIVE_COLOURS = {"D5": "#d93025", "D4": "#188038"}
WINDOW = 100  # episodes of the moving training success (docs/transfer.md)


class ReportError(Exception):
    pass


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise ReportError("cannot read %s: %s" % (path, e))


def read_csv(path):
    try:
        with open(path) as f:
            return list(csv.DictReader(f))
    except OSError as e:
        raise ReportError("cannot read %s: %s" % (path, e))


def pct(v):
    return "—" if v is None else "%.1f %%" % (100.0 * v)


def fmt(v, spec="%s"):
    return "—" if v is None else spec % v


# -- figures ---------------------------------------------------------------------------------------------------
def draw_floor(ax, topo, world, extra_obstacles=()):
    ax.add_collection(PolyCollection([b.corners() for b in world.walls], facecolors="#404040", edgecolors="#404040",
                                     linewidths=0.3, zorder=1))
    for b in list(world.obstacles) + list(extra_obstacles):
        ax.add_patch(Polygon(b.corners(), closed=True, fc="#f9ab00", ec="#7a4f00", lw=1.0, zorder=5, hatch="xx"))
        ax.text(b.x, b.y + b.sy / 2.0 + 0.12, b.name, color="#7a4f00", fontsize=8, ha="center", va="bottom",
                zorder=6, fontweight="bold")
    ax.add_collection(LineCollection(topo.edge_polylines(), colors="#8ab4f8",
                                     linewidths=0.8, alpha=0.7, zorder=2))
    for kind in ("waypoint", "destination", "home"):
        ns = [n for n in topo.nodes if n.kind == kind]
        ax.scatter([n.x for n in ns], [n.y for n in ns], s=36, c=KIND_COLOURS[kind], edgecolors=KIND_EDGE[kind],
                   linewidths=0.8, zorder=3)
    for n in topo.nodes:
        ax.text(n.x + 0.15, n.y + 0.15, n.name, fontsize=7, zorder=4, color="#202124",
                bbox=dict(boxstyle="round,pad=0.08", fc="white", ec="none", alpha=0.7))
    x0, y0, x1, y1 = world.bounds()
    ax.set_xlim(x0 - 0.4, x1 + 0.4)
    ax.set_ylim(y0 - 0.4, y1 + 0.4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (map frame)")
    ax.set_ylabel("y [m]")
    ax.grid(True, color="#e8eaed", lw=0.5, zorder=0)


def plot_drives(ax, drives):
    for d in drives:
        colour = DRIVE_COLOURS.get(d["goal"], "#9334e6")
        route = d["route"]["poses"]
        ax.plot([p[0] for p in route], [p[1] for p in route], ls="--", lw=1.0, color=colour, alpha=0.7, zorder=6)
        xs, ys = [p[0] for p in d["odom"]], [p[1] for p in d["odom"]]
        r = d["result"]
        ax.plot(xs, ys, lw=2.2, color=colour, alpha=0.9, zorder=7,
                label="Home→%s driven (/odom): %.3f m from goal, %d contacts" % (
                    d["goal"], r["final_distance_m"], r["contacts"]))
        ax.scatter([xs[-1]], [ys[-1]], marker="*", s=140, color=colour, edgecolors="black", linewidths=0.6, zorder=8)


def floor_figure(path, title, topo, world, drives, extra_obstacles=(), old_routes=()):
    x0, y0, x1, y1 = world.bounds()
    fig, ax = plt.subplots(figsize=(1.0 + (x1 - x0) * 0.62, 1.6 + (y1 - y0) * 0.62))
    draw_floor(ax, topo, world, extra_obstacles)
    for label, poses in old_routes:
        ax.plot([p[0] for p in poses], [p[1] for p in poses], ls=":", lw=2.0, color="#5f6368", zorder=6, label=label)
    plot_drives(ax, drives)
    ax.plot([], [], ls="--", lw=1.0, color="#5f6368", label="planned route (model's node path + via corners)")
    ax.legend(loc="lower left", fontsize=7.5, framealpha=0.92)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def training_figure(path, house_eps, house_curve, tr_eps, tr_curve, house_res, tr_res, scratch_curve):
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
    for ax, eps, curve, title in (
            (axes[0], house_eps, house_curve,
             "house: DQN from scratch (fast, seed %s) — %d episodes, %.2f s" % (
                 house_res.get("seed"), house_res["episodes"], house_res["wall_s"])),
            (axes[1], tr_eps, tr_curve,
             "house_obstacle: β-decay transfer from the house — %d episodes, %.2f s" % (
                 tr_res["episodes"], tr_res["wall_s"]))):
        e = [int(r["episode"]) for r in eps]
        ax.plot(e, moving_success([float(r["success"]) for r in eps], WINDOW), color="#1a73e8", lw=1.4,
                label="training success (%d-episode moving mean)" % WINDOW)
        ax.plot([int(r["episode"]) for r in curve], [float(r["test_success_rate"]) for r in curve], "o-",
                color="#d93025", ms=3, lw=1.4, label="test success (all pairs, greedy)")
        ax.plot([int(r["episode"]) for r in curve], [float(r["optimal_path_rate"]) for r in curve], "s--",
                color="#188038", ms=2.5, lw=1.0, label="optimal path rate")
        ax.plot(e, [float(r["epsilon"]) for r in eps], color="#9aa0a6", lw=1.0, label="ε")
        if eps and "beta" in eps[0]:
            ax.plot(e, [float(r["beta"]) for r in eps], color="#f9ab00", lw=1.2, label="β")
        ax.set_ylim(-0.03, 1.05)
        ax.set_xlabel("episode")
        ax.set_title(title, fontsize=9.5)
        ax.grid(True, color="#e8eaed", lw=0.5)
        ax.legend(fontsize=7.5, loc="lower right", framealpha=0.92)
    axes[1].plot([int(r["episode"]) for r in scratch_curve], [float(r["test_success_rate"]) for r in scratch_curve],
                 "^:", color="#9334e6", ms=3, lw=1.2, label="test success, from scratch (variant none)")
    axes[1].legend(fontsize=7.5, loc="lower right", framealpha=0.92)
    axes[0].set_ylabel("rate")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- the report ------------------------------------------------------------------------------------------------
def load_drive(runs, name, topo):
    """A navigate goal's stack_client result, its /odom trajectory, and whether its node path was the shortest."""
    result = read_json(os.path.join(runs, name + ".json"))
    odom = [(float(r["x"]), float(r["y"])) for r in read_csv(os.path.join(runs, name + ".odom.csv"))]
    if not odom:
        raise ReportError("%s.odom.csv holds no odometry" % name)
    path = result["node_path"]
    optimal = len(path) - 1 == topo.distance(path[0], path[-1]) if path else False
    route = {"node_path": path, "poses": result["poses"], "optimal": optimal}
    return {"name": name, "goal": result["goal"], "result": result, "route": route, "odom": odom}


def drive_rows(drives):
    rows = []
    for d in drives:
        r, route = d["result"], d["route"]
        rows.append("| Home→%s | %s | %s | %s | %.3f m | %d | %.1f m / %.1f m | %.1f s | %.1f s |" % (
            d["goal"], " ".join(route["node_path"]), "yes" if route["optimal"] else "no",
            "**ARRIVED**" if r["arrived"] else "**%s**" % r["outcome"].upper(), r["final_distance_m"] or 0.0,
            r["contacts"],
            r["path_length_m"], r["driven_length_m"], r["sim_time_s"], r["wall_time_s"]))
    return rows


def blocked_section(maps, runs, out, record):
    """Section 7: house_loop, a box across the hall X1-X4 while the robot drives there, found, relearned and driven
    around in the same goal; then the box is removed, the corridor reopened and the short side used again. Returns
    (markdown lines, figure path, whether every drive arrived cleanly)."""
    topo = load_map(os.path.join(maps, "house_loop.yaml"))
    world = load_world(topo.world)
    blocked = load_drive(runs, "loop_blocked_D3", topo)
    back = load_drive(runs, "loop_reopened_Home", topo)
    box = blocked["result"]["box"] or {}
    reopen = read_json(os.path.join(runs, "loop_reopen.json"))
    summary = read_json(os.path.join(record, "summary.json"))
    extra = [Box(box["x"], box["y"], box["size_x"], box["size_y"], 0.0, box["name"])] if box else []
    fig = os.path.join(out, "floor_blocked.png")
    floor_figure(fig, "house_loop: the hall X1–X4 blocked while driving Home→D3, relearned and driven around",
                 topo, world, [blocked], extra_obstacles=extra)
    r = blocked["result"]
    L = ["## 7. A corridor blocked while driving, with no call from outside (house_loop)", "",
         "`stack.launch map:=house_loop`, then one goal `stack_client navigate D3 --box %s %.2f %.2f %.2f %.2f "
         "--box-when-next X1`: the box goes across the hall X1–X4 (the short side of the loop) the moment the robot "
         "heads for X1. Nothing else is called: the follower stops before the box, the planner records X1–X4, drives "
         "back, sends the map without it to `transfer_manager/update_map` (change `%s`, record `%s`: %s transfer, "
         "β₀ %.3f, test success %s, %s), and the same goal goes on by the boot room "
         "(docs/lifelong.md)." % (
             box.get("name", "?"), box.get("x", 0), box.get("y", 0), box.get("size_x", 0), box.get("size_y", 0),
             summary.get("change"), os.path.relpath(record, out), summary.get("variant"), summary.get("beta0", 0),
             pct(summary.get("test_success_rate")), "swapped in" if summary.get("swapped") else "NOT swapped"), "",
         "| wall s | sim s | what happened (the goal's feedback) |", "|---|---|---|"]
    for e in r.get("timeline", []):
        L.append("| %.2f | %.2f | %s |" % (e["wall_s"], e["sim_s"], e["event"].replace("|", "/")))
    L += ["", "Result: **%s**, %s; %.3f m from D3, %d contacts; route %s." % (
        r["outcome"], r["message"], r["final_distance_m"] or 0.0, r["contacts"], " ".join(r["node_path"])), "",
          "![the blocked drive](floor_blocked.png)", "",
          "Then `stack_client remove-obstacle %s` and `stack_client reopen X1 X4` (%s). Back Home: %s, route %s, "
          "%.3f m from Home, %d contacts." % (
              box.get("name", "?"), reopen["message"], back["result"]["outcome"], " ".join(back["route"]["node_path"]),
              back["result"]["final_distance_m"] or 0.0, back["result"]["contacts"]), ""]
    crossed = lambda p, a, b: any({p[i], p[i + 1]} == {a, b} for i in range(len(p) - 1))  # noqa: E731
    ok = (r["success"] and back["result"]["success"] and not crossed(r["node_path"], "X1", "X4")
          and crossed(back["route"]["node_path"], "X1", "X4"))
    return L, fig, ok


DRIVE_HEADER = ["| route | node path | optimal | outcome | final distance | contacts | path / driven | sim time | "
                "wall time |", "|---|---|---|---|---|---|---|---|---|"]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="demo_report")
    ap.add_argument("--demo-dir", required=True)
    ap.add_argument("--maps", required=True)
    ap.add_argument("--rtf", default="?")
    ap.add_argument("--seed", default="0")
    ap.add_argument("--record", required=True, help="the transfer manager's folder of the change")
    ap.add_argument("--elapsed", default=None, help="wall seconds of the demo so far")
    ap.add_argument("--blocked-record", help="the history folder of the blocked-corridor change (section 7)")
    args = ap.parse_args(argv)
    out = args.demo_dir
    runs = os.path.join(out, "runs")
    try:
        d = load_inputs(args.maps, runs, args.record)
    except (ReportError, MapError, WorldError) as e:
        sys.stderr.write("demo_report: %s\n" % e)
        return 2
    figures = demo_figures(out, args.rtf, d)
    all_drives = d["before"] + d["after"]
    ok = all(r["result"]["success"] for r in all_drives)
    L = head_lines(args, d, ok)
    L += maps_section(d["maps"])
    L += training_section(args.seed, d["train"], d["ev_before"])
    L += before_section(args.rtf, d["before"])
    L += cuboid_section(d["cuboid"])
    L += transfer_section(args, out, d)
    L += after_section(d["after"])
    if args.blocked_record:
        lines, fig_blocked, blocked_ok = blocked_section(args.maps, runs, out, args.blocked_record)
        L.extend(lines)
        figures.append(fig_blocked)
        ok = ok and blocked_ok
    L += files_section(os.path.relpath(args.record, out))
    report = os.path.join(out, "report.md")
    with open(report + ".tmp", "w") as f:
        f.write("\n".join(L))
    os.replace(report + ".tmp", report)
    print(json.dumps({"report": report, "figures": figures, "success": ok}))
    return 0 if ok else 1


def load_inputs(maps_dir, runs, record):
    """Everything the report reads (a dict); raises ReportError, MapError or WorldError on the first input missing
    or malformed."""
    d = {"house": load_map(os.path.join(maps_dir, "house.yaml")),
         "obst": load_map(os.path.join(maps_dir, "house_obstacle.yaml"))}
    d["house_world"] = load_world(d["house"].world)
    d["obst_world"] = load_world(d["obst"].world)
    d["train"] = read_json(os.path.join(runs, "train_house.json"))
    d["ev_before"] = read_json(os.path.join(runs, "eval_house.json"))
    d["ev_after"] = read_json(os.path.join(runs, "eval_house_obstacle.json"))
    d["cuboid"] = read_json(os.path.join(runs, "add_cuboid.json"))
    d["update"] = read_json(os.path.join(runs, "update_map.json"))
    d["before"] = [load_drive(runs, "drive_before_D5", d["house"]), load_drive(runs, "drive_before_D4", d["house"])]
    d["after"] = [load_drive(runs, "drive_after_D5", d["obst"]), load_drive(runs, "drive_after_D4", d["obst"])]
    d["house_eps"] = read_csv(os.path.join(runs, "train_house.episodes.csv"))
    d["house_curve"] = read_csv(os.path.join(runs, "train_house.curve.csv"))
    d["tr_eps"] = read_csv(os.path.join(record, "episodes.csv"))
    d["tr_curve"] = read_csv(os.path.join(record, "evaluations.csv"))
    summary = read_json(os.path.join(record, "summary.json"))
    d["transfer"] = dict(summary, **run_metrics(os.path.join(record, "episodes.csv"),
                                                os.path.join(record, "evaluations.csv")))
    d["transfer"]["wall_s"] = float(d["tr_curve"][-1]["wall_s"]) if d["tr_curve"] else 0.0
    d["scratch"] = read_json(os.path.join(runs, "scratch.json"))
    d["scratch_curve"] = read_csv(os.path.join(runs, "scratch.curve.csv"))
    d["maps"] = {}
    for m in ("house", "house_obstacle", "hospital", "maze"):
        d["maps"][m] = (read_json(os.path.join(runs, "validate_%s.json" % m)),
                        read_json(os.path.join(runs, "oracle_%s.json" % m)))
    return d


def demo_figures(out, rtf, d):
    """The floor plans before and after the change and the training curves; returns their paths."""
    fig_before = os.path.join(out, "floor_before.png")
    fig_after = os.path.join(out, "floor_after.png")
    fig_train = os.path.join(out, "training.png")
    floor_figure(fig_before, "Before: house, routes of the house model, driven in tb3_sim_node (real-time factor %s)"
                 % rtf, d["house"], d["house_world"], d["before"])
    old = [("old route Home→%s (house model): through the cuboid" % r["goal"], r["route"]["poses"])
           for r in d["before"][:1]]
    floor_figure(fig_after, "After: cuboid added, routes of the β-decay transferred model on house_obstacle",
                 d["obst"], d["obst_world"], d["after"], old_routes=old)
    training_figure(fig_train, d["house_eps"], d["house_curve"], d["tr_eps"], d["tr_curve"], d["train"],
                    d["transfer"], d["scratch_curve"])
    return [fig_before, fig_after, fig_train]


def head_lines(args, d, ok):
    """The title and the one-line result."""
    all_drives = d["before"] + d["after"]
    return ["# lifelong_nav demo report", "",
            "Generated by `make demo` (`tools/demo.sh`)%s. Everything below was measured in this run; the raw "
            "tool outputs are in `runs/`, the logs in `logs/`." % (
                " in %s s" % args.elapsed if args.elapsed else ""), "",
            "**Result: %s** — %d/%d drives arrived within %.2f m of their goal with zero contacts; test success "
            "%s on house before the change, %s on house_obstacle after the β-decay transfer." % (
                "PASS" if ok else "FAIL", sum(r["result"]["success"] for r in all_drives), len(all_drives),
                all_drives[0]["result"]["tolerance_m"], pct(d["ev_before"]["test_success_rate"]),
                pct(d["ev_after"]["test_success_rate"])), ""]


def maps_section(maps):
    """Section 1: the shipped maps, validated, and their BFS oracle."""
    L = ["## 1. Shipped maps", "",
         "| map | nodes + U = states | destinations | waypoints | depth | BFS oracle: pairs, success, optimal |",
         "|---|---|---|---|---|---|"]
    for m, (v, o) in maps.items():
        L.append("| `%s` | %d + U = %d | %d | %d | %d | %d, %s, %s |" % (
            m, v["nodes"], v["states"], v["goals"], v["waypoints"], v["depth"], o["pairs"],
            pct(o["test_success_rate"]), pct(o["optimal_path_rate"])))
    L.append("")
    L.append("All four validated (`validate_map`) and rendered (`render_map`): " + ", ".join(
        "`%s` ([tree](maps/%s_tree.png), [floor plan](maps/%s_plan.png))" % (m, m, m) for m in maps) + ".")
    L.append("")
    return L


def training_section(seed, train, ev_before):
    """Section 2: training on the house and its evaluation."""
    return ["## 2. Training on the house", "",
            "`train --map maps/house.yaml --profile fast --seed %s`: %d episodes, %d environment steps, %d updates "
            "in %.2f s; `evaluate`: **test success %s, optimal paths %s** over %d pairs." % (
                seed, train["episodes"], train["env_steps"], train["updates"], train["wall_s"],
                pct(ev_before["test_success_rate"]), pct(ev_before["optimal_path_rate"]), ev_before["pairs"]), ""]


def before_section(rtf, before):
    """Section 3: the drives on the house before the change."""
    L = ["## 3. Driving the house (before the change)", "",
         "Everything below went through the planner stack as a user runs it: `roslaunch lifelong_nav stack.launch "
         "map:=house model:=house.model real_time_factor:=%s`, then `stack_client navigate` sends "
         "`dqn_planner/navigate` goals. The planner rolls its model out greedily, publishes the route's poses "
         "(through the corridors' `via` corners) on `dqn_planner/path`, and `path_follower_node` drives it; the "
         "robot goes back Home (by the parent chain) between goals. Contacts are the change of "
         "`tb3_sim/collisions` during the drive." % rtf, ""]
    L += DRIVE_HEADER
    L.extend(drive_rows(before))
    L += ["", "![floor plan before](floor_before.png)", ""]
    return L


def cuboid_section(cuboid):
    """Section 4: the cuboid added to the running simulator."""
    return ["## 4. The house changes: the cuboid", "",
            "`~add_obstacle` on the running simulator: `%s` at (%.2f, %.2f), %.2f × %.2f m, yaw %.2f, the pose of "
            "`maps/house_obstacle_world.yaml` — across the hall between V1 and V2, on the old routes." % (
                cuboid["obstacle"], cuboid["x"], cuboid["y"], cuboid["size_x"], cuboid["size_y"], cuboid["yaw"]),
            ""]


def transfer_section(args, out, d):
    """Section 5: the β-decay transfer of the map change against training from scratch."""
    transfer, tr_curve = d["transfer"], d["tr_curve"]
    L = ["## 5. β-decay transfer onto house_obstacle", "",
         "`stack_client update-map house_obstacle` (`transfer_manager/update_map`): the manager ran a %s transfer "
         "(profile %s, options %s, seed %s) from the served house model onto `maps/house_obstacle.yaml` (%d states, "
         "detour X1–X4 through the boot room) through `dqn_planner/train`, and the planner swapped the new model "
         "in (%s: it tests %s on the new map, the house model's routes %s). Its record: `%s`." % (
             transfer["variant"], transfer["profile"], " ".join(transfer["options"]) or "none", transfer["seed"],
             d["maps"]["house_obstacle"][0]["states"], "swapped" if d["update"]["swapped"] else "NOT swapped",
             pct(transfer["test_success_rate"]), pct(transfer["served_success_rate"]),
             os.path.relpath(args.record, out)), "",
         "| run | β₀ | episodes | wall | jumpstart | time to threshold | time to converge | test success | "
         "optimal |", "|---|---|---|---|---|---|---|---|---|"]
    for label, r in (("**β-decay transfer** (update_map)", transfer), ("from scratch (`transfer --variant none`)",
                                                                      d["scratch"])):
        L.append("| %s | %.3f | %d | %.2f s | %s | %s | %s | %s | %s |" % (
            label, r["beta0"], r["episodes"], r["wall_s"], fmt(r.get("jumpstart"), "%.3f"),
            fmt(r.get("time_to_threshold")), fmt(r.get("time_to_converge")), pct(r["test_success_rate"]),
            pct(r["optimal_path_rate"])))
    L.append("")
    L.append("Jumpstart: mean training success over the first 100 episodes; time to threshold: first episode whose "
             "100-episode moving training success reaches 0.425; time to converge: first periodic evaluation "
             "(every %d episodes here, the fast profile's) with 100 %% test success (docs/transfer.md). One seed (%s) here, not the ≥ 10-seed statistics of "
             "`make reproduce`." % (int(tr_curve[1]["episode"]) - int(tr_curve[0]["episode"]) if len(tr_curve) > 1
                                    else 0, args.seed))
    L.append("")
    L.append("Test success (`evaluate`, every (start, goal) pair): **before %s** (house model on house), "
             "**after %s** (transferred model on house_obstacle)." % (
                 pct(d["ev_before"]["test_success_rate"]), pct(d["ev_after"]["test_success_rate"])))
    L += ["", "![training curves](training.png)", ""]
    return L


def after_section(after):
    """Section 6: the drives around the cuboid after the change."""
    L = ["## 6. Driving around the cuboid (after the change)", ""]
    L += DRIVE_HEADER
    L.extend(drive_rows(after))
    L += ["", "![floor plan after](floor_after.png)", ""]
    return L


def files_section(record):
    """Where the demo's files are; `record` is the change's record relative to the demo folder."""
    return ["## Files", "",
            "- `house.model` — the house model; the transferred one is named in `%s/summary.json`" % record,
            "- `runs/drive_*.json` — navigate results (node path, poses, outcome); `runs/drive_*.odom.csv` — /odom "
            "trajectories (t, x, y, yaw)",
            "- `runs/train_house.*.csv`, `%s/*.csv` — per-episode logs and evaluation curves" % record,
            "- `maps/` — the shipped maps rendered; `logs/` — every tool's stderr and roslaunch's output", ""]


if __name__ == "__main__":
    sys.exit(main())

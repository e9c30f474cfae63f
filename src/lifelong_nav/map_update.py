"""Map changes for the transfer manager (ROS-free; the rospy node is transfer_manager_ros.py, docs/ros_api.md).

What an ``update_map`` request may name and how its map is checked and stored, and the lifelong record of a change:
one folder with the episode and evaluation CSVs, a PNG of both curves and a JSON summary, written together.
"""

import json
import os
import re

MAP_NAME = re.compile(r"^[A-Za-z0-9_]+$")


class UpdateRefused(Exception):
    """A request that is refused with a message; nothing changes."""


def map_for_request(map_name, yaml_text, maps_dir, map_dir, max_yaml_bytes):
    """(path of the new map, its name) for an UpdateMap request, or UpdateRefused naming the culprit.

    A stored yaml_text map is written under `map_dir` only once it has passed the loader; nothing is written for a
    refused request.
    """
    from lifelong_nav.topomap import MapError, from_yaml, load_map
    if bool(map_name) == bool(yaml_text):
        raise UpdateRefused("give exactly one of map_name (a map under maps/) and yaml_text (a whole map)")
    if map_name:
        name = map_name[:-5] if map_name.endswith(".yaml") else map_name
        if not MAP_NAME.match(name):
            raise UpdateRefused("map_name '%s' is not a map name under maps/ (letters, digits and _ only; no path)"
                                % map_name[:200])
        path = os.path.join(maps_dir, name + ".yaml")
        if not os.path.isfile(path):
            raise UpdateRefused("no map '%s' under %s" % (name, maps_dir))
        try:
            topo = load_map(path)
        except MapError as e:
            raise UpdateRefused(str(e))
        return path, topo.name
    data = yaml_text.encode("utf-8", "surrogatepass")
    if len(data) > max_yaml_bytes:
        raise UpdateRefused("yaml_text has %d bytes, more than the %d allowed (~max_yaml_bytes)"
                            % (len(data), max_yaml_bytes))
    try:
        topo = from_yaml(yaml_text, source="update_map yaml_text")
    except MapError as e:
        raise UpdateRefused(str(e))
    except Exception as e:  # noqa: BLE001 -- any parser failure is a refused request, never a crash
        raise UpdateRefused("update_map yaml_text: not a valid map: %s" % e)
    if not MAP_NAME.match(topo.name or ""):
        raise UpdateRefused("update_map yaml_text: map name '%s' cannot name a file (letters, digits and _ only)"
                            % str(topo.name)[:200])
    from lifelong_nav.files import write_atomic
    os.makedirs(map_dir, exist_ok=True)
    path = os.path.join(map_dir, topo.name + ".yaml")
    write_atomic([(path, yaml_text)])
    return path, topo.name


def plot_change(episodes_csv, evaluations_csv, title):
    """A figure of one change: the 100-episode moving training success (and β) and the test success at each
    evaluation."""
    from lifelong_nav import transfer_metrics as tm
    plt = tm._pyplot()
    tr = tm.read_training_csv(episodes_csv)
    ev = tm.read_evaluation_csv(evaluations_csv)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.plot(tr["episode"], tm.moving_success(tr["success"]), label="training success (100-episode mean)")
    if "beta" in tr:
        a.plot(tr["episode"], tr["beta"], label="β", linestyle="--")
    a.set_xlabel("episode")
    a.set_ylim(-0.02, 1.02)
    a.grid(alpha=0.3)
    a.legend(loc="best", fontsize="small")
    b.plot(ev["episode"], ev["test_success_rate"], marker=".", label="test success")
    b.plot(ev["episode"], ev["optimal_path_rate"], marker=".", label="optimal paths", alpha=0.7)
    b.set_xlabel("episode")
    b.set_ylim(-0.02, 1.05)
    b.grid(alpha=0.3)
    b.legend(loc="best", fontsize="small")
    fig.suptitle(title)
    fig.tight_layout()
    return plt, fig


def write_record(history_dir, name, episodes_csv, evaluations_csv, title, summary):
    """The lifelong record of one change, written together: ``history_dir``/NNN_<map>/ with episodes.csv,
    evaluations.csv, curves.png and summary.json. Returns the folder."""
    from lifelong_nav.files import read_input, write_atomic
    os.makedirs(history_dir, exist_ok=True)
    existing = [d for d in os.listdir(history_dir) if re.match(r"^\d{3}_", d)]
    folder = os.path.join(history_dir, "%03d_%s" % (len(existing) + 1, name))
    os.makedirs(folder, exist_ok=True)
    plt, fig = plot_change(episodes_csv, evaluations_csv, title)
    try:
        write_atomic([
            (os.path.join(folder, "episodes.csv"), read_input(episodes_csv, "episode log")),
            (os.path.join(folder, "evaluations.csv"), read_input(evaluations_csv, "evaluation log")),
            (os.path.join(folder, "curves.png"), lambda f: fig.savefig(f, format="png", dpi=110)),
            (os.path.join(folder, "summary.json"), json.dumps(summary, indent=2) + "\n"),
        ])
    finally:
        plt.close(fig)
    return folder

"""Map changes for the transfer manager (ROS-free; the rospy node is transfer_manager_ros.py, docs/ros_api.md).

What an ``update_map`` request may name and how its map is checked and stored, and the lifelong record of a change:
one folder with the episode and evaluation CSVs, a PNG of both curves and a JSON summary, written together.
"""

import hashlib
import json
import os
import re

MAP_NAME = re.compile(r"^[A-Za-z0-9_]+$")
FILE_NAME_CHARS = 200  # characters of a map name kept in a file or folder name (NAME_MAX is 255 bytes)


class UpdateRefused(Exception):
    """A request that is refused with a message; nothing changes."""


def stored_map_name(name, yaml_text):
    """The file name of a stored yaml_text map: its name (at most FILE_NAME_CHARS characters) and the first 12 hex
    digits of the text's SHA-256. A stored map is never overwritten by another one: the same name with other text is
    another file, so the served map's file stays as it was whatever a later request does (docs/ros_api.md)."""
    digest = hashlib.sha256(yaml_text.encode("utf-8", "surrogatepass")).hexdigest()[:12]
    return "%s.%s.yaml" % (name[:FILE_NAME_CHARS], digest)


def map_for_request(map_name, yaml_text, maps_dir, map_dir, max_yaml_bytes):
    """(path of the new map, its name, created) for an UpdateMap request, or UpdateRefused naming the culprit.

    A yaml_text map is stored under `map_dir` (stored_map_name) only once it has passed the loader; `created` says
    whether this call wrote the file (False when the same text was stored before, or for a map_name), so that a
    caller whose update then fails removes only what it added. Nothing is written for a refused request.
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
        return path, topo.name, False
    if "\ufffd" in yaml_text:
        # rospy decodes a string's invalid UTF-8 bytes as U+FFFD: the map is refused, never stored altered.
        raise UpdateRefused("update_map yaml_text: not valid UTF-8 (character %d is U+FFFD, the replacement of an "
                            "invalid byte); send the map as UTF-8 text" % yaml_text.index("\ufffd"))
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
    path = os.path.join(map_dir, stored_map_name(topo.name, yaml_text))
    if os.path.isfile(path):
        from lifelong_nav.files import read_input
        if read_input(path, "stored map") == data:
            return path, topo.name, False
    write_atomic([(path, yaml_text)])
    return path, topo.name, True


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
    folder = os.path.join(history_dir, "%03d_%s" % (len(existing) + 1, name[:FILE_NAME_CHARS]))
    os.makedirs(folder, exist_ok=True)
    try:
        outputs = [(os.path.join(folder, "summary.json"), json.dumps(summary, indent=2) + "\n")]
        if episodes_csv and evaluations_csv:
            plt, fig = plot_change(episodes_csv, evaluations_csv, title)
            try:
                write_atomic([
                    (os.path.join(folder, "episodes.csv"), read_input(episodes_csv, "episode log")),
                    (os.path.join(folder, "evaluations.csv"), read_input(evaluations_csv, "evaluation log")),
                    (os.path.join(folder, "curves.png"), lambda f: fig.savefig(f, format="png", dpi=110)),
                ] + outputs)
            finally:
                plt.close(fig)
        else:
            write_atomic(outputs)
    except BaseException:
        if not os.listdir(folder):
            os.rmdir(folder)  # a record is all of its files or none, never an empty folder
        raise
    return folder


def options_for_change(change, map_path, change_options, min_states):
    """The transfer manager's ``~change_options`` where they apply: a labelled change (the planner's blocked or
    reopened corridor, one corridor less or more than the served map) onto a map of ``min_states`` states or more,
    else none (docs/lifelong.md, "Transfer at scale")."""
    if not change or not change_options:
        return []
    from lifelong_nav import _core
    return [str(o) for o in change_options] if _core.TopoMap.load(map_path).num_states >= min_states else []


PENDING = "pending.json"


def check_writable(folder, what):
    """Raise UpdateRefused unless `folder` exists (it is created) and a file can be written in it: checked before a
    change starts, so that a change is never made without its record (docs/ros_api.md, "Atomic records")."""
    from lifelong_nav.files import FileError, write_atomic
    probe = os.path.join(folder, ".write_probe")
    try:
        os.makedirs(folder, exist_ok=True)
        write_atomic([(probe, "")])
        os.unlink(probe)
    except (OSError, FileError) as e:
        raise UpdateRefused("%s %s is not writable (%s); nothing was changed" % (what, folder, e))


def write_pending(history_dir, entry):
    """Mark a change as under way (history_dir/pending.json): a manager killed before its record is written finds
    it at its next start (recover_pending)."""
    from lifelong_nav.files import write_atomic
    write_atomic([(os.path.join(history_dir, PENDING), json.dumps(entry, indent=2) + "\n")])


def clear_pending(history_dir):
    path = os.path.join(history_dir, PENDING)
    if os.path.lexists(path):
        os.unlink(path)


def recover_pending(history_dir, served_map):
    """The record of a change that was interrupted (a manager killed mid-update), from pending.json and the map the
    planner serves now: a summary-only folder that says whether the change was swapped in. Returns the folder, or
    None when no change was pending."""
    from lifelong_nav.files import read_input
    path = os.path.join(history_dir, PENDING)
    if not os.path.lexists(path):
        return None
    try:
        entry = json.loads(read_input(path, "pending change").decode("utf-8"))
        if not isinstance(entry, dict):
            raise ValueError("not an object")
    except (ValueError, OSError) as e:
        entry = {"map": "unknown", "error": "unreadable %s: %s" % (PENDING, e)}
    name = str(entry.get("map") or "unknown")
    name = name if MAP_NAME.match(name) else "unknown"
    summary = dict(entry)
    summary.update({"interrupted": True, "served_map_after": served_map,
                    "swapped": bool(served_map) and served_map == entry.get("map_file"),
                    "message": "the transfer manager stopped before this change ended; swapped says whether the "
                               "planner serves its map now"})
    folder = write_record(history_dir, name, None, None, "", summary)
    clear_pending(history_dir)
    return folder

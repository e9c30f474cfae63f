"""The transfer manager's map requests and lifelong record (src/lifelong_nav/map_update.py), without ROS."""
import json
import os

import pytest

from lifelong_nav.map_update import (UpdateRefused, check_writable, map_for_request, options_for_change,
                                     recover_pending, stored_map_name, write_pending, write_record)

SMALL = """name: corridor
nodes:
  - {name: Home, kind: home, x: 0.0, y: 0.0}
  - {name: D1, kind: destination, x: 1.0, y: 0.0, parent: Home, branch: forward}
"""


def test_a_map_name_is_a_file_of_maps_dir(repo_root, tmp_path):
    maps = os.path.join(repo_root, "maps")
    path, name, created = map_for_request("house_obstacle", "", maps, str(tmp_path), 1 << 20)
    assert path == os.path.join(maps, "house_obstacle.yaml") and name == "house_obstacle" and not created
    assert map_for_request("house.yaml", "", maps, str(tmp_path), 1 << 20)[1] == "house"


@pytest.mark.parametrize("name, words", [
    ("../x", "not a map name"), ("/etc/passwd", "not a map name"), ("lifelong/hospital_1_blocked", "not a map name"),
    ("..", "not a map name"), ("nonexistent_map", "no map 'nonexistent_map'"), ("a\0b", "not a map name"),
])
def test_names_that_leave_maps_dir_or_do_not_exist_are_refused(repo_root, tmp_path, name, words):
    with pytest.raises(UpdateRefused, match=words):
        map_for_request(name, "", os.path.join(repo_root, "maps"), str(tmp_path), 1 << 20)
    assert os.listdir(str(tmp_path)) == []


@pytest.mark.parametrize("text, words", [
    ("name: [unclosed", "yaml"),
    (SMALL.replace("D1", "U"), "'U'"),
    (SMALL.replace("name: corridor", "name: ../../x"), "cannot name a file"),
    ("x" * 2000, "bytes"),
    (SMALL.replace("x: 1.0", "x: .nan"), "D1"),
])
def test_bad_yaml_text_is_refused_and_nothing_is_stored(repo_root, tmp_path, text, words):
    with pytest.raises(UpdateRefused) as e:
        map_for_request("", text, os.path.join(repo_root, "maps"), str(tmp_path / "store"), 1000)
    assert words.lower() in str(e.value).lower()
    assert not (tmp_path / "store").exists() or os.listdir(str(tmp_path / "store")) == []


def test_yaml_text_is_stored_under_its_name_and_digest(repo_root, tmp_path):
    path, name, created = map_for_request("", SMALL, os.path.join(repo_root, "maps"), str(tmp_path), 1 << 20)
    assert name == "corridor" and created and path == str(tmp_path / stored_map_name("corridor", SMALL))
    assert os.path.basename(path).startswith("corridor.") and open(path).read() == SMALL
    # The same text again is the same file, which this request did not create (a failure must not remove it).
    assert map_for_request("", SMALL, os.path.join(repo_root, "maps"), str(tmp_path), 1 << 20) == (path, name, False)


def test_a_second_map_of_the_same_name_never_overwrites_the_first(repo_root, tmp_path):
    first = map_for_request("", SMALL, os.path.join(repo_root, "maps"), str(tmp_path), 1 << 20)[0]
    before = open(first, "rb").read()
    other = SMALL.replace("x: 1.0", "x: 2.0")
    second, name, created = map_for_request("", other, os.path.join(repo_root, "maps"), str(tmp_path), 1 << 20)
    assert name == "corridor" and created and second != first
    assert open(first, "rb").read() == before and open(second).read() == other


def test_a_map_name_of_255_characters_is_stored(repo_root, tmp_path):
    long_name = "m" * 255
    path, name, _ = map_for_request("", SMALL.replace("corridor", long_name), os.path.join(repo_root, "maps"),
                                    str(tmp_path), 1 << 20)
    assert name == long_name and len(os.path.basename(path)) <= 255 and os.path.isfile(path)
    folder = write_record(str(tmp_path / "history"), long_name, None, None, "", {"swapped": False})
    assert os.path.isfile(os.path.join(folder, "summary.json"))


def test_invalid_utf8_replaced_by_ros_is_refused(repo_root, tmp_path):
    with pytest.raises(UpdateRefused, match="UTF-8"):
        map_for_request("", SMALL.replace("corridor", "corr\ufffdidor"), os.path.join(repo_root, "maps"),
                        str(tmp_path / "store"), 1 << 20)
    assert not (tmp_path / "store").exists()


def test_an_unwritable_folder_is_refused_before_anything(tmp_path):
    with pytest.raises(UpdateRefused, match="not writable"):
        check_writable("/proc/nope", "~history_dir")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(UpdateRefused, match="not writable"):
        check_writable(str(blocker / "history"), "~history_dir")
    check_writable(str(tmp_path / "new"), "~history_dir")
    assert os.listdir(str(tmp_path / "new")) == []


def test_an_interrupted_change_is_recorded_with_what_is_served(tmp_path):
    history = str(tmp_path / "history")
    assert recover_pending(history, "/maps/house.yaml") is None
    os.makedirs(history)
    write_pending(history, {"map": "corridor", "map_file": "/state/maps/corridor.abc.yaml"})
    folder = recover_pending(history, "/state/maps/corridor.abc.yaml")
    summary = json.load(open(os.path.join(folder, "summary.json")))
    assert summary["interrupted"] and summary["swapped"] and summary["map"] == "corridor"
    assert not os.path.exists(os.path.join(history, "pending.json"))
    write_pending(history, {"map": "corridor", "map_file": "/state/maps/corridor.abc.yaml"})
    second = recover_pending(history, "/maps/house.yaml")
    assert os.path.basename(second) == "002_corridor"
    assert json.load(open(os.path.join(second, "summary.json")))["swapped"] is False


def test_a_record_that_cannot_be_written_leaves_no_folder(tmp_path):
    history = tmp_path / "history"
    with pytest.raises(Exception):
        write_record(str(history), "corridor", str(tmp_path / "missing.csv"), str(tmp_path / "missing2.csv"), "t",
                     {"swapped": True})
    assert os.listdir(str(history)) == []


def test_exactly_one_of_name_and_text(repo_root, tmp_path):
    for args in (("house", SMALL), ("", "")):
        with pytest.raises(UpdateRefused, match="exactly one"):
            map_for_request(args[0], args[1], os.path.join(repo_root, "maps"), str(tmp_path), 1 << 20)


def test_the_record_of_a_change(tmp_path):
    ep = tmp_path / "episodes.csv"
    ev = tmp_path / "evaluations.csv"
    ep.write_text("episode,epsilon,beta,reward,success,steps\n" +
                  "".join("%d,0.5,0.7,1,%d,3\n" % (k, k % 2) for k in range(1, 201)))
    ev.write_text("episode,test_success_rate,optimal_path_rate,wall_s\n0,0.5,0.5,0\n100,0.9,0.8,1\n200,1,1,2\n")
    history = tmp_path / "history"
    first = write_record(str(history), "house_obstacle", str(ep), str(ev), "a change", {"swapped": True})
    second = write_record(str(history), "hospital", str(ep), str(ev), "another", {"swapped": False})
    assert os.path.basename(first) == "001_house_obstacle" and os.path.basename(second) == "002_hospital"
    for f in ("episodes.csv", "evaluations.csv", "curves.png", "summary.json"):
        assert os.path.getsize(os.path.join(first, f)) > 0
    assert open(os.path.join(first, "curves.png"), "rb").read(8) == b"\x89PNG\r\n\x1a\n"
    assert json.load(open(os.path.join(second, "summary.json"))) == {"swapped": False}


def test_change_options_apply_to_a_labelled_change_of_a_large_map(repo_root):
    house_loop = os.path.join(repo_root, "maps", "house_loop.yaml")  # 19 states
    hospital = os.path.join(repo_root, "maps", "hospital.yaml")
    extra = ["lr=0.0005"]
    assert options_for_change("blocked X1-X4", house_loop, extra, 19) == extra
    assert options_for_change("blocked X1-X4", house_loop, extra, 20) == []  # too small
    assert options_for_change("", house_loop, extra, 1) == []  # a new map from a person: `options` alone
    assert options_for_change("reopened X1-X4", hospital, [], 1) == []

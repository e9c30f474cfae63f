"""demo_drive's ROS-free parts: it reads plan_route's JSON (or a bare list of points), refuses bad route files
and arguments with one message (exit 2) before touching ROS, and finds the cuboid of the obstacle world."""
import json
import os
import subprocess

import pytest

from lifelong_nav import demo_drive_ros as dd


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_reads_plan_route_output(tool, repo_root, tmp_path):
    p = subprocess.run([tool("plan_route"), "--map", os.path.join(repo_root, "maps", "house.yaml"), "--oracle",
                        "--start", "Home", "--goal", "D5"], capture_output=True, text=True, timeout=30)
    assert p.returncode == 0, p.stderr
    route = write(tmp_path, "route.json", p.stdout)
    poses, info = dd.load_route(route)
    assert poses[0] == (0.0, 0.0) and poses[-1] == (5.85, 3.5)
    assert info["goal"] == "D5" and info["node_path"][0] == "Home"
    assert dd.polyline_length(poses) == pytest.approx(13.65)


def test_reads_a_bare_list_of_points(tmp_path):
    poses, info = dd.load_route(write(tmp_path, "r.json", "[[0, 0], [1.5, 0], [1.5, 2]]"))
    assert poses == [(0.0, 0.0), (1.5, 0.0), (1.5, 2.0)]
    assert info == {}


@pytest.mark.parametrize("text, words", [
    ("", "empty"),
    ("{not json", "not JSON"),
    ('{"poses": [[0, 0]]}', "at least two"),
    ('{"poses": [[0, 0], [1, "x"]]}', r"poses\[1\]"),
    ('{"poses": [[0, 0], [1, NaN]]}', r"poses\[1\]"),
    ('{"success": false, "node_path": ["Home", "V1", "U"], "poses": [[0, 0], [3, 0]]}', "does not reach"),
])
def test_bad_route_files_are_refused(tmp_path, text, words):
    with pytest.raises(dd.DriveError, match=words):
        dd.load_route(write(tmp_path, "bad.json", text))


def test_missing_route_file_names_it(tmp_path):
    with pytest.raises(dd.DriveError, match="nope.json"):
        dd.load_route(str(tmp_path / "nope.json"))


def test_obstacle_comes_from_the_world_file(repo_root):
    world = os.path.join(repo_root, "maps", "house_obstacle_world.yaml")
    box = dd.obstacle_from_world(world, "cuboid")
    assert (box.x, box.y, box.sx, box.sy, box.yaw) == (5.5, 0.0, 0.6, 1.5, 0.0)
    with pytest.raises(dd.DriveError, match="no obstacle named 'sofa'.*cuboid"):
        dd.obstacle_from_world(world, "sofa")


@pytest.mark.parametrize("argv, words", [
    ([], "nothing to do"),
    (["--add-obstacle", "cuboid"], "--world"),
    (["--poses", "r.json", "--tolerance", "0"], "--tolerance"),
    (["--poses", "r.json", "--speed", "3"], "unrecognized"),
])
def test_bad_arguments(argv, words):
    with pytest.raises(dd.DriveError, match=words):
        dd.parse_args(argv)


def test_script_exits_2_on_a_bad_route_without_a_master(repo_root, tmp_path):
    """Checked before any ROS call: no master is needed to be told the file is bad."""
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:1")
    env["PYTHONPATH"] = os.path.join(repo_root, "src") + os.pathsep + env.get("PYTHONPATH", "")
    p = subprocess.run(["/usr/bin/python3", os.path.join(repo_root, "scripts", "demo_drive"), "--poses",
                        write(tmp_path, "bad.json", json.dumps({"poses": [[0, 0]]}))],
                       capture_output=True, text=True, timeout=30, env=env)
    assert p.returncode == 2
    assert "at least two" in p.stderr and len(p.stderr.strip().splitlines()) == 1

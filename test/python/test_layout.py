"""The ROS-free parts stay ROS-free (docs/layout.md): no ROS header in the core, the simulator world or the tools."""
import os
import re

ROS_INCLUDE = re.compile(r'#\s*include\s*[<"](ros|actionlib|tf2_ros|nav_msgs|sensor_msgs|geometry_msgs|std_msgs)/')


def test_core_sim_and_tools_include_no_ros(repo_root):
    offenders = []
    for sub in ("src/core", "src/sim", "src/tools", "include/lifelong_nav"):
        for dirpath, _, files in os.walk(os.path.join(repo_root, sub)):
            if os.sep + "ros" in dirpath[len(repo_root):]:
                continue  # include/lifelong_nav/ros/ holds the ROS wrappers' headers
            for f in files:
                if f.endswith((".h", ".hpp", ".cpp")):
                    path = os.path.join(dirpath, f)
                    with open(path, errors="replace") as fh:
                        if ROS_INCLUDE.search(fh.read()):
                            offenders.append(os.path.relpath(path, repo_root))
    assert offenders == []


def test_ros_free_python_modules_do_not_import_rospy(repo_root):
    pkg = os.path.join(repo_root, "src", "lifelong_nav")
    offenders = []
    for dirpath, _, files in os.walk(pkg):  # subpackages too (sweeps/)
        for f in sorted(files):
            if f.endswith(".py") and not f.endswith("_ros.py"):
                path = os.path.join(dirpath, f)
                with open(path) as fh:
                    if re.search(r"^\s*(import|from)\s+(rospy|actionlib|tf2_ros)\b", fh.read(), re.M):
                        offenders.append(os.path.relpath(path, pkg))
    assert offenders == [], "ROS imports belong in *_ros.py modules"

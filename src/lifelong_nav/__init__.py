"""lifelong_nav Python package: ROS-free map, maze, rendering and metrics modules, plus *_ros.py glue."""
# The generated lifelong_nav.msg / lifelong_nav.srv live in the devel space's copy of this package;
# extending the path lets both be imported whichever copy comes first on sys.path.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)

"""lifelong_nav Python package: the binding of the ROS-free C++ core (_core) and, on top of it, ROS-free maps,
worlds, maze extraction, rendering and transfer metrics, plus *_ros.py glue (docs/layout.md)."""
# The generated lifelong_nav.msg / lifelong_nav.srv and the compiled lifelong_nav._core live in the devel space's
# copy of this package; extending the path lets all of them be imported whichever copy comes first on sys.path.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)

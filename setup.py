from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["lifelong_nav", "lifelong_nav.grid_topomap", "lifelong_nav.sweeps"],
                                 package_dir={"": "src"}))

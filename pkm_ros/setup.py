import glob
import importlib.util
import os
import shutil

from setuptools import find_packages, setup
from setuptools.command.build_py import build_py

package_name = "pkm_ros"
here = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(here, "..", "config")


def scheme_executables():
    """pkm_ros/nodes/scheme_executables.py, loaded by path (stdlib only): one
    ``<scheme>_controller`` console script per scheme module of pkm_ros/core/controllers."""
    path = os.path.join(here, package_name, "nodes", "scheme_executables.py")
    spec = importlib.util.spec_from_file_location("_pkm_scheme_executables", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.console_scripts(os.path.join(here, package_name, "core", "controllers"))


class BuildWithConfig(build_py):
    """Also copy the repository's config/ into the built package as pkm_ros/config (package
    data), so a non-editable install (a wheel, a container image) carries it."""

    def run(self):
        super().run()
        if os.path.isdir(os.path.join(CONFIG, "robots")):
            target = os.path.join(self.build_lib, package_name, "config")
            shutil.rmtree(target, ignore_errors=True)
            shutil.copytree(CONFIG, target, ignore=shutil.ignore_patterns("__pycache__"))


def config_files():
    """The repository's config/ tree, installed to share/pkm_ros/config for ros2 run users."""
    entries = [(f"share/{package_name}/config",
                [os.path.relpath(f, here) for f in sorted(glob.glob(os.path.join(
                    CONFIG, "*.yaml")))])]
    for kind, pattern in (("robots", "*.yaml"), ("controllers", "*.yaml"),
                          ("experiments", "*.yaml"), ("gcode", "*.nc")):
        files = sorted(glob.glob(os.path.join(CONFIG, kind, pattern)))
        if files:
            entries.append((f"share/{package_name}/config/{kind}",
                            [os.path.relpath(f, here) for f in files]))
    return entries


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        *config_files(),
    ],
    install_requires=["setuptools", "numpy", "pyyaml"],
    cmdclass={"build_py": BuildWithConfig},
    zip_safe=True,
    maintainer="pkm developers",
    maintainer_email="pkm@example.com",
    description="Lockstep ROS 2 control graph for parallel kinematic manipulators.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "pkm = pkm_ros.tools.cli:main",
            "plant = pkm_ros.nodes.plant_node:main",
            "trajectory = pkm_ros.nodes.trajectory_node:main",
            "recorder = pkm_ros.nodes.recorder_node:main",
            "controller = pkm_ros.nodes.controller_node:main",
            *scheme_executables(),  # <scheme>_controller for every scheme of the registry
        ],
    },
)

import glob
import os

from setuptools import find_packages, setup

package_name = "pkm_ros"
here = os.path.dirname(os.path.abspath(__file__))


def config_files():
    """The repository's config/ tree, installed to share/pkm_ros/config for ros2 run users."""
    entries = [(f"share/{package_name}/config",
                [os.path.relpath(f, here) for f in sorted(glob.glob(os.path.join(
                    here, "..", "config", "*.yaml")))])]
    for kind, pattern in (("robots", "*.yaml"), ("controllers", "*.yaml"),
                          ("experiments", "*.yaml"), ("gcode", "*.nc")):
        files = sorted(glob.glob(os.path.join(here, "..", "config", kind, pattern)))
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
            "computed_torque_controller = pkm_ros.nodes.controller_node:computed_torque_main",
            "pid_controller = pkm_ros.nodes.controller_node:pid_main",
        ],
    },
)

from setuptools import find_packages, setup

package_name = "pkm_interfaces_py"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools", "numpy"],
    zip_safe=True,
    maintainer="pkm developers",
    maintainer_email="pkm@example.com",
    description="Wire contract of the pkm control graph (topics, QoS, conversions).",
    license="Apache-2.0",
)

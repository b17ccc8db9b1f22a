"""ament_python's build of the mrpos_ros package: entry points, launch and parameter files."""

from glob import glob

from setuptools import setup

PACKAGE = "mrpos_ros"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=[PACKAGE],
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    description="MRPoS's robot side for ros2 run and ros2 launch",
    license="MIT",
    entry_points={
        "console_scripts": [
            f"daemon = {PACKAGE}.entry:daemon",
            f"sim_robot = {PACKAGE}.entry:sim_robot",
        ],
    },
)

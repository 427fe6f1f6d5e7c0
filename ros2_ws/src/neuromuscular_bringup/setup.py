from glob import glob

from setuptools import find_packages, setup

package_name = "neuromuscular_bringup"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/config", glob("config/*.yaml") + glob("config/*.xml")),
        ("share/" + package_name + "/scenarios", glob("scenarios/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Neuromuscular loop maintainers",
    maintainer_email="maintainers@neuromuscular-loop.org",
    description="The nmloop command: run scenarios as multi-process graphs, record/replay rosbag2 bags, report, benchmark.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'nmloop = neuromuscular_bringup.cli:main',
            'bag_recorder = neuromuscular_bringup.recorder_node:main',
            'bag_player = neuromuscular_bringup.player_node:main',
            'floor_node = neuromuscular_bringup.floor_graph:main'
        ],
    },
)

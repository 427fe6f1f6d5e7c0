from glob import glob

from setuptools import find_packages, setup

package_name = "neuromuscular_common"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["bodies/*.yaml", "bodies/*.osim", "bodies/*.json",
                                  # a body directory of its own (nmloop model import)
                                  "bodies/*/*.yaml", "bodies/*/*.osim", "bodies/*/*.json",
                                  "bodies/*/*.urdf", "bodies/*/LICENSE*",
                                  "bodies/*/Geometry/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Neuromuscular loop maintainers",
    maintainer_email="maintainers@neuromuscular-loop.org",
    description="Shared conventions: stamped/labelled Float64MultiArray layout, topic names, QoS, sim-time delay lines, lock-step step assembly and barrier.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            
        ],
    },
)

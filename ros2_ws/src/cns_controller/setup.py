from glob import glob

from setuptools import find_packages, setup

package_name = "cns_controller"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Neuromuscular loop maintainers",
    maintainer_email="maintainers@neuromuscular-loop.org",
    description="CNS gain programming (K 4.11-4.15), on-line velocity-gain schedule, delayed-reflex amplification, reference generation.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'cns_controller_node = cns_controller.cns_node:main',
        ],
    },
)

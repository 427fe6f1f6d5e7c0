from glob import glob

from setuptools import find_packages, setup

package_name = "afferent_mapper"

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
    description="Afferent rates to spinal segment activity C5-T1 (P 3.5, Table 3.3).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'afferent_mapper_node = afferent_mapper.mapper_node:main'
        ],
    },
)

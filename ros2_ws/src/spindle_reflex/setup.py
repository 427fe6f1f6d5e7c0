from glob import glob

from setuptools import find_packages, setup

package_name = "spindle_reflex"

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
    description="Spindle (K 4.4) and Prochazka Ia/II/Ib afferent models, conduction delay lines and the reciprocal reflex arc (K 4.7-4.8).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'spindle_reflex_node = spindle_reflex.spindle_node:main'
        ],
    },
)

from glob import glob

from setuptools import find_packages, setup

package_name = "muscle_model"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["data/paths/*.json"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Neuromuscular loop maintainers",
    maintainer_email="maintainers@neuromuscular-loop.org",
    description="Muscle geometry (lengths, velocities, moment arms) and force models: linear Hill (K 4.3).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'muscle_model_node = muscle_model.muscle_node:main'
        ],
    },
)

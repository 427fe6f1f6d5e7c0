from glob import glob

from setuptools import find_packages, setup

package_name = "arm_dynamics"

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
    description="Rigid-body plants (forearm K4; torso K3/K5 and primate arm later) and the plant node that owns /clock.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            'arm_dynamics_node = arm_dynamics.plant_node:main',
            'inverse_kinematics_node = arm_dynamics.ik_node:main',
        ],
    },
)

"""The READMEs stay true: every node parameter is documented in its package README, and the
README's two commands exist in the Makefile (and .ci/run calls the test one)."""
from __future__ import annotations

import re

import pytest

from conftest import ROOT
from afferent_mapper.segments import MAPPER_PARAMETERS
from arm_dynamics.plants import plant_node_parameters
from cns_controller.controllers import cns_node_parameters
from muscle_model.muscles import muscle_node_parameters
from spindle_reflex.sensors import SENSOR_PARAMETERS

TABLES = {
    "arm_dynamics": plant_node_parameters("forearm"),
    "muscle_model": muscle_node_parameters("forearm"),
    "spindle_reflex": SENSOR_PARAMETERS,
    "cns_controller": cns_node_parameters("forearm"),
    "afferent_mapper": MAPPER_PARAMETERS,
    "arm_dynamics (torso)": plant_node_parameters("torso"),
    "muscle_model (torso)": muscle_node_parameters("torso"),
    "cns_controller (torso)": cns_node_parameters("torso"),
}


@pytest.mark.parametrize("package", sorted(TABLES))
def test_every_parameter_is_in_the_package_readme(package):
    readme = (ROOT / "ros2_ws" / "src" / package.split()[0] / "README.md").read_text()
    missing = [name for name in TABLES[package] if f"`{name}`" not in readme]
    assert not missing, f"{package}/README.md does not document {missing}"


def test_readme_commands_are_the_makefile_targets_and_ci_runs_the_test_one():
    readme = (ROOT / "README.md").read_text()
    makefile = (ROOT / "Makefile").read_text()
    for target in ("demo", "test"):
        assert f"make {target}" in readme
        assert re.search(rf"^{target}:", makefile, re.M)
    assert "make test" in (ROOT / ".ci" / "run").read_text()

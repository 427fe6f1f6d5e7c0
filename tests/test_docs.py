"""The READMEs stay true: every node parameter is documented in its package README, and the
README's two commands exist in the Makefile (and .ci/run calls the test one)."""
from __future__ import annotations

import re

import pytest

from conftest import ROOT
from afferent_mapper.segments import MAPPER_PARAMETERS
from arm_dynamics.ik_setup import IK_NODE_PARAMETERS
from arm_dynamics.plants import PLANT_NODE_PARAMETERS
from cns_controller.controllers import CNS_NODE_PARAMETERS
from muscle_model.muscles import MUSCLE_NODE_PARAMETERS
from neuromuscular_common import registry
from spindle_reflex.sensors import SENSOR_PARAMETERS

#: package → (the node's own parameters, the registry role whose kinds the node runs)
NODES = {"arm_dynamics": (PLANT_NODE_PARAMETERS, "plant"),
         "muscle_model": (MUSCLE_NODE_PARAMETERS, "muscles"),
         "spindle_reflex": (SENSOR_PARAMETERS, None),
         "cns_controller": (CNS_NODE_PARAMETERS, "controller"),
         "afferent_mapper": (MAPPER_PARAMETERS, None)}
TABLES = {}
for package, (table, role) in NODES.items():
    TABLES[package] = table
    for kind in registry.KINDS.get(role, {}):
        TABLES[f"{package} ({kind})"] = registry.kind(role, kind).parameters
TABLES["arm_dynamics (inverse_kinematics_node)"] = IK_NODE_PARAMETERS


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

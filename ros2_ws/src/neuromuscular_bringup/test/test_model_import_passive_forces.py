"""The import report of a model with OpenSim's passive forces (issue 17 item 2): Ligament,
PathSpring, SpringGeneralizedForce and BushingForce are read (counted under ``read.forces``),
not listed as read past; a force the reader does not model still is. The models are
arm_dynamics' reference models (``tools/opensim/passive_force_reference.py``)."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from arm_dynamics.osim import load_osim, parse_osim
from neuromuscular_bringup import model_import as mi

DATA = Path(__file__).resolve().parents[2] / "arm_dynamics/test/data/passive_forces"
CLASSES = {"Ligament": "lig", "PathSpring": "spring", "SpringGeneralizedForce": "coordinate_spring",
           "BushingForce": "bushing"}


def test_passive_forces_are_read_not_read_past():
    for cls, name in CLASSES.items():
        path = DATA / f"{cls}.osim"
        model = load_osim(path, urdf_skeleton=False)
        xml_model = ET.parse(path).getroot().find("Model")
        assert mi.read_counts(model, xml_model)["forces"] == {cls: 1}
        assert not [d for d in mi.left_out(model, [])["read_past"] if d["element"].startswith("ForceSet/")]
    # a force class the reader does not model is still read past, with why
    text = (DATA / "SpringGeneralizedForce.osim").read_text().replace("SpringGeneralizedForce", "PointActuator")
    past = mi.left_out(parse_osim(text, "x.osim", urdf_skeleton=False), [])["read_past"]
    assert [d["element"] for d in past] == ["ForceSet/PointActuator 'coordinate_spring'"]

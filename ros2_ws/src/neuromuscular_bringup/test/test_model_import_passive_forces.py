"""The import report of a model with OpenSim's passive forces (issue 17 item 2):
CoordinateLimitForce, Ligament, PathSpring, SpringGeneralizedForce, BushingForce,
ExpressionBasedBushingForce and PointToPointSpring are read (counted under ``read.forces``, named under
``read.passive_forces``), not listed as read past; an actuator no controller drives and a
disabled force are read past with why; any other force is one error line naming it and the
``--drop`` way around it, with nothing written. The models are arm_dynamics' reference models
(``tools/opensim/passive_force_reference.py``)."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from arm_dynamics.osim import UnsupportedForce, load_osim, parse_osim
from neuromuscular_bringup import model_import as mi
from neuromuscular_bringup.cli import main
from neuromuscular_common.errors import EXIT_BAD_INPUT

DATA = Path(__file__).resolve().parents[2] / "arm_dynamics/test/data/passive_forces"
#: reference model → (its force's class, name)
CLASSES = {"CoordinateLimitForce": ("CoordinateLimitForce", "limit"), "Ligament": ("Ligament", "lig"),
           "PathSpring": ("PathSpring", "spring"),
           "SpringGeneralizedForce": ("SpringGeneralizedForce", "coordinate_spring"),
           "BushingForce": ("BushingForce", "bushing"),
           "ExpressionBushing": ("ExpressionBasedBushingForce", "expression_bushing"),
           "PointToPointSpring": ("PointToPointSpring", "p2p")}
SPRING = DATA / "SpringGeneralizedForce.osim"


def test_passive_forces_are_read_not_read_past():
    for kind, (cls, name) in CLASSES.items():
        path = DATA / f"{kind}.osim"
        model = load_osim(path, urdf_skeleton=False)
        xml_model = ET.parse(path).getroot().find("Model")
        read = mi.read_counts(model, xml_model)
        assert read["forces"] == {cls: 1}
        assert read["passive_forces"] == [f"ForceSet/{cls} {name!r}"]
        assert not [d for d in mi.left_out(model, [])["read_past"] if d["element"].startswith("ForceSet/")]


def _as(cls: str, extra: str = "") -> str:
    """The SpringGeneralizedForce model with its force's class renamed to ``cls``."""
    text = SPRING.read_text().replace("SpringGeneralizedForce", cls)
    return text.replace("<coordinate>q2</coordinate>", f"<coordinate>q2</coordinate>{extra}", 1)


def test_actuators_and_disabled_forces_are_read_past_with_why():
    past = mi.left_out(parse_osim(_as("PointActuator"), "x.osim", urdf_skeleton=False), [])["read_past"]
    assert past == [{"element": "ForceSet/PointActuator 'coordinate_spring'",
                     "why": "an actuator no controller drives here (OpenSim applies no force without a control)"}]
    off = parse_osim(_as("ExpressionBasedCoordinateForce", "<appliesForce>false</appliesForce>"), "x.osim",
                     urdf_skeleton=False)
    assert off.skipped == (("ForceSet/ExpressionBasedCoordinateForce 'coordinate_spring'",
                            "appliesForce false: OpenSim applies no force"),)


def test_another_force_is_refused_naming_it():
    with pytest.raises(UnsupportedForce, match=r"^x\.osim: ForceSet/ExpressionBasedCoordinateForce "
                                               r"'coordinate_spring': a force this reader does not model; "
                                               r"the forces supported are the muscles, .*PointToPointSpring") as e:
        parse_osim(_as("ExpressionBasedCoordinateForce"), "x.osim", urdf_skeleton=False)
    assert (e.value.element, e.value.name) == ("ForceSet/ExpressionBasedCoordinateForce 'coordinate_spring'",
                                               "coordinate_spring")
    # the default (URDF) reader reads it past, as before
    assert [s for s, _ in parse_osim(_as("ExpressionBasedCoordinateForce"), "x.osim").skipped] == \
        ["ForceSet/ExpressionBasedCoordinateForce 'coordinate_spring'"]


def test_import_refuses_it_in_one_line_and_drop_leaves_it_out(tmp_path, capsys):
    src = tmp_path / "contact.osim"
    src.write_text(_as("HuntCrossleyForce"))
    out = tmp_path / "body"
    code = main(["model", "import", str(src), "--name", "c", "--out", str(out), "--paths", "exact"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == EXIT_BAD_INPUT and len(err) == 1, err
    assert err[0].startswith(f"nmloop model import: {src}: ForceSet/HuntCrossleyForce 'coordinate_spring': "
                             "a force this reader does not model; the forces supported are "), err[0]
    assert err[0].endswith("(nmloop model import --drop force:coordinate_spring leaves it out)"), err[0]
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == ["contact.osim"]
    res = mi.import_model(src, "c", out, drops=["force:coordinate_spring"], paths="exact")
    left = res.report["left_out"]
    assert [(d["element"], d["kind"]) for d in left["dropped"]] == \
        [("ForceSet/HuntCrossleyForce 'coordinate_spring'", "force")]
    assert res.report["read"]["forces"] == {} and res.report["read"]["passive_forces"] == []
    assert "HuntCrossleyForce" not in (out / "c.osim").read_text()


def test_the_report_of_an_import_lists_the_forces_applied(tmp_path, capsys):
    out = tmp_path / "b"
    assert main(["model", "import", str(DATA / "BushingForce.osim"), "--name", "b", "--out", str(out),
                 "--paths", "exact", "--quiet"]) == 0
    assert "nmloop: passive forces applied: ForceSet/BushingForce 'bushing'" in capsys.readouterr().out
    report = json.loads((out / "b.import.json").read_text())
    assert report["read"]["passive_forces"] == ["ForceSet/BushingForce 'bushing'"]
    assert (out / "b.osim").read_bytes() == (DATA / "BushingForce.osim").read_bytes()   # the body's plant reads it
    # and nmloop model check prints them
    assert mi.passive_force_lines(report) == ["passive forces applied: ForceSet/BushingForce 'bushing'"]

"""Body files: the shipped bodies load, and every mistake names the file and the key."""
from pathlib import Path

import pytest

from neuromuscular_common import registry
from neuromuscular_common.body import BodyError, available_bodies, load_body, parse_body
from neuromuscular_common.parameters import ParameterError, Param, with_defaults

MINIMAL = {"joints": [{"name": "j"}], "plant": {"kind": "pendulum"}}


def test_the_shipped_bodies_load_and_name_registered_kinds():
    assert {"forearm", "torso"} <= set(available_bodies())
    forearm, torso = load_body("forearm"), load_body("torso")
    assert forearm.joint_names == ("elbow",) and forearm.muscle_names == ("biceps", "triceps")
    assert torso.joint_names == ("theta1", "theta2", "theta3") and len(torso.muscles) == 6
    for body in (forearm, torso):
        registry.kind("plant", body.plant.kind)
        registry.kind("muscles", body.muscle_model.kind)
        for kind in body.controllers:
            registry.kind("controller", kind)
        registry.kind("analysis", body.analysis)
    # one table written once and used twice through a YAML anchor
    assert forearm.plant.parameters["inertia"] == forearm.controllers["gain_programming"]["inertia"]


@pytest.mark.parametrize("change, message", [
    ({"extra": 1}, r"b.yaml: unknown key\(s\) \['extra'\]"),
    ({"joints": []}, r"b.yaml: 'joints' must list at least one joint"),
    ({"joints": [{"name": "j"}, {"name": "j"}]}, r"joint names \['j'\] are written more than once"),
    ({"plant": {}}, r"'plant.kind' must name a model kind"),
    ({"muscles": {"kind": "linear_hill", "list": [{"name": "m", "joint": "k"}]}},
     r"muscle 'm' spans joint 'k', which is not one of the joints \['j'\]"),
    ({"muscles": {"kind": "linear_hill", "list": [{"name": "m,n", "joint": "j"}]}},
     r"muscle name 'm,n' must be a non-empty string without commas"),
    ({"controllers": {"gain_programming": {}}, "default_controller": "lyapunov"},
     r"default_controller 'lyapunov' is not one of its controllers"),
])
def test_a_bad_body_file_names_the_file_and_the_key(change, message):
    with pytest.raises(BodyError, match=message):
        parse_body({**MINIMAL, **change}, Path("b.yaml"))


def test_unknown_bodies_and_kinds_are_named():
    with pytest.raises(BodyError, match=r"unknown body 'forarm'; known: \[.*'forearm'"):
        load_body("forarm")
    with pytest.raises(BodyError, match="body file /nowhere/b.yaml does not exist"):
        load_body("/nowhere/b.yaml")
    with pytest.raises(ParameterError, match=r"unknown plant kind 'rope'; known: \[.*'pendulum'.*'torso'\]"):
        registry.kind("plant", "rope")


def test_a_body_default_for_an_unknown_parameter_is_an_error():
    table = {"inertia": Param([0.2])}
    assert with_defaults(table, {"inertia": [1]}, "x")["inertia"].default == [1.0]
    with pytest.raises(ParameterError, match=r"b.yaml: plant.parameters: unknown parameter\(s\) \['inertai'\]"):
        with_defaults(table, {"inertai": [0.2]}, "b.yaml: plant.parameters")


def test_a_body_file_is_found_on_the_search_path(tmp_path, monkeypatch):
    (tmp_path / "mine.yaml").write_text("joints: [{name: j}]\nplant: {kind: pendulum}\n")
    monkeypatch.setenv("NMLOOP_BODY_PATH", str(tmp_path))
    assert available_bodies()["mine"] == tmp_path / "mine.yaml"
    assert load_body("mine").joint_names == ("j",)

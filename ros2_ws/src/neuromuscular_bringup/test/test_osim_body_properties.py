"""``body_description(own_properties=True)``: a muscle's own .osim properties in the body file
where they differ from what the hill_mtu kind would use; the kind then builds each muscle's
curves from them (arm26's Thelen properties, the TSM's rigid tendons and f_L floor)."""
import yaml

from arm_dynamics.osim import load_osim
from arm_dynamics.skeleton import find_model_file
from muscle_model.curve_sets import curve_set_with_properties
from muscle_model.hill_muscles import HILL_MTU, HillMuscles
from neuromuscular_bringup.model_import import body_description
from neuromuscular_common.body import parse_body
from neuromuscular_common.parameters import resolve


def test_own_properties_are_off_by_default():
    """(macaque_arm's derived body is made so, with the curve set's defaults.)"""
    for source in ("opensim-arm26/arm26.osim", "limblab-monkey-arm/monkeyArm_current.osim"):
        body = body_description(load_osim(find_model_file(source)), source, "b", "d", "p")
        for m in body["muscles"]["list"]:
            assert not {"curve_properties", "tendon", "activation_time_constant",
                        "max_contraction_velocity"} & set(m)
        assert "tendon" not in body["muscles"]["parameters"]


def test_arm26_with_its_own_properties_gets_its_own_thelen_curves(tmp_path):
    model = load_osim(find_model_file("opensim-arm26/arm26.osim"))
    body = body_description(model, "opensim-arm26/arm26.osim", "arm26-own", "d", "opensim-arm26",
                            "thelen2003", {}, own_properties=True)
    params = body["muscles"]["parameters"]
    assert params["tendon"] == "elastic"
    own = {"FmaxTendonStrain": 0.033, "KshapeActive": 0.5, "KshapePassive": 4.0, "Af": 0.3,
           "Flen": 1.8}
    for m in body["muscles"]["list"]:
        assert m["curve_properties"] == own
        assert "activation_time_constant" not in m        # the file's 10/40 ms = the kind's
        assert "tendon" not in m and "curve_set" not in m
    path = tmp_path / "arm26-own.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    parsed = parse_body(yaml.safe_load(path.read_text()), path)
    mus = HillMuscles(parsed, resolve(HILL_MTU.parameters, dict(parsed.muscle_model.parameters)))
    assert len(mus._groups) == 1 and mus.elastic.all()
    assert mus._groups[0].params.curves is curve_set_with_properties("thelen2003", own)


def test_tsm_muscles_write_their_rigid_tendons_and_curve_floor():
    model = load_osim(find_model_file("tsm-shoulder/TSM_subject_noWeight.osim"),
                      urdf_skeleton=False)
    body = body_description(model, "tsm-shoulder/TSM_subject_noWeight.osim", "tsm", "d", "p",
                            "millard2012", {}, own_properties=True)
    entries = {m["name"]: m for m in body["muscles"]["list"]}
    assert entries["TrapeziusScapula_M"]["tendon"] == "rigid"
    assert "tendon" not in entries["TRIlong"]                       # compliant: the default
    assert all(m["curve_properties"] == {"ActiveForceLengthCurve/minimum_value": 0.0}
               for m in entries.values())
    assert not any("activation_time_constant" in m or "min_activation" in m
                   for m in entries.values())                       # 10/40 ms, 0.01
    rigid = sum(m.properties.ignore_tendon_compliance for m in model.muscles)
    assert sum(m.get("tendon") == "rigid" for m in entries.values()) == rigid
    assert rigid == 14                     # the .osim: 14 of its 33 muscles

"""The seed's macaque-arm body (issue 7 item 5): generated files, segments, limits, MTUs and
the normalized fibre-length operating range over the reach workspace (P 2.1.3, P ch. 4)."""
import math
import re

import numpy as np
import pytest
import yaml

from arm_dynamics.osim import load_osim
from arm_dynamics.skeleton import find_model_file, repository_models
from muscle_model.hill_mtu import MTUParameters
from muscle_model.operating_range import normalized_fibre_length_range, workspace_poses
from muscle_model.path_surrogate import load_path_surrogate
from neuromuscular_bringup import macaque_arm as ma
from neuromuscular_common.body import load_body

# Muscles that cannot keep l̃M in [0.6, 1.4] over the reach workspace with any l_s, and why
# (docs/macaque-arm.md lists their ranges and the excursions, measured on the fitted paths):
# the path's l_MT excursion over the workspace is longer than 0.8 l_opt (Table 2.5's l_opt,
# or the model's for anconeus, is short for the model's moment arms), so no tendon length
# puts both ends inside.
_EXCURSION = "l_MT excursion over the workspace > 0.8 l_opt"
OUTSIDE_BAND: dict[str, str] = {
    "anconeus": _EXCURSION + " (1.16; the model's l_opt 0.81 cm)",
    "bicep_lh": _EXCURSION + " (0.85)",
    "ext_carpi_rad_longus": _EXCURSION + " (0.86)",
    "pectoralis_sup": "the path is shorter than l_opt + 1 mm at its short end (l_s at its "
                      "1 mm minimum)",
    "teres_minor": _EXCURSION + " (0.92)",
    "tricep_lon": _EXCURSION + " (1.27)",
}


_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _last_digit(token: str) -> float:
    """The value of one unit in the last printed digit of a number token."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def assert_same_up_to_rounding(committed: str, generated: str, where: str) -> None:
    """The texts are equal except for numbers that differ by at most one unit in their last
    printed digit or 1e-12 relative: what a 1-ulp difference of libm between CPUs (AMD and
    Intel differ) can make of a full-precision or a rounded figure. Any other change fails."""
    a, b = _NUMBER.split(committed), _NUMBER.split(generated)
    assert a == b, f"{where}: the text differs apart from its numbers"
    for x, y in zip(_NUMBER.findall(committed), _NUMBER.findall(generated)):
        bound = max(1e-12 * abs(float(x)), min(_last_digit(x), _last_digit(y)) * (1 + 1e-9))
        assert abs(float(x) - float(y)) <= bound, f"{where}: {x} != {y}"


@pytest.fixture(scope="module")
def derivation():
    return ma.load_derivation()


@pytest.fixture(scope="module")
def generated(derivation):
    return ma.fit_body(derivation, repository_models())


def test_the_model_file_is_what_the_derivation_makes(derivation):
    import json
    text, summary = ma.make_model(derivation, repository_models())
    model = find_model_file(derivation["model_file"])
    assert_same_up_to_rounding(model.read_text(encoding="utf-8"), text, str(model))
    factors = repository_models() / "macaque-arm" / "scale_factors.json"
    assert_same_up_to_rounding(json.dumps(json.loads(factors.read_text()), sort_keys=True),
                               json.dumps(summary, sort_keys=True), str(factors))


def test_the_body_file_is_what_the_generator_makes(derivation, generated):
    body, _ = generated
    path = load_body("macaque-arm").path
    assert yaml.safe_load(path.read_text(encoding="utf-8")).keys() == body.keys()
    assert_same_up_to_rounding(path.read_text(encoding="utf-8"), ma.body_text(body, derivation),
                               str(path))


def test_the_docs_table_is_what_the_generator_makes(derivation, generated):
    import json
    _, report = generated
    models = repository_models()
    summary = json.loads((models / "macaque-arm" / "scale_factors.json").read_text())
    doc = models.parent / "docs" / "macaque-arm.md"
    assert_same_up_to_rounding(doc.read_text(encoding="utf-8"),
                               ma.report_markdown(report, summary, derivation), str(doc))


def test_joint_names_equal_limblab_arms_and_limits_are_table_a1(derivation):
    mac, lim = load_body("macaque-arm"), load_body("limblab-arm")
    assert mac.joint_names == lim.joint_names
    model = load_osim(find_model_file(derivation["model_file"]))
    for c in model.coordinates:
        lo, hi = derivation["joint_limits_deg"][c.name]
        assert c.range == pytest.approx((math.radians(lo), math.radians(hi)), abs=1e-14)


def test_segments_have_the_seeds_lengths_and_masses(derivation):
    path = find_model_file(derivation["model_file"])
    model = load_osim(path)
    for seg, d in derivation["segments"].items():
        assert ma.measured_length(model, path, d["measure"]) == pytest.approx(d["length_m"], abs=1e-9), seg
        b = model.body(d["mass_body"])
        assert b.mass == d["mass_kg"]
        np.testing.assert_allclose(b.mass_center, [0.0, -d["com_fraction"] * d["length_m"], 0.0], atol=1e-15)
        r = ma.tissue_radius(d["mass_kg"], d["length_m"], derivation["tissue_density_kg_m3"])
        # P 2.1-2.2 about the base, back from the CoM by the parallel-axis theorem
        i_base = b.inertia[0, 0] + b.mass * (d["com_fraction"] * d["length_m"]) ** 2
        assert i_base == pytest.approx(b.mass * (r ** 2 / 4 + d["length_m"] ** 2 / 3), rel=1e-12)
        assert b.inertia[1, 1] == pytest.approx(b.mass * r ** 2 / 2, rel=1e-12)
    for body, m in derivation["fixed_bodies"].items():
        assert model.body(body).mass == m and not model.body(body).inertia.any()


def test_table_2_5_muscles_take_its_parameters_and_the_others_the_scaled_models(derivation):
    body = load_body("macaque-arm")
    model = load_osim(find_model_file(derivation["model_file"]))
    table = derivation["table_2_5"]
    assert len(table) == 24 and len(body.muscles) == 39
    assert sum(1 for m in body.muscles if m.name in table) == 24        # 21 muscles, 24 MTUs
    by_name = {m.name: m for m in model.muscles}
    for m in body.muscles:
        raw = next(x for x in yaml.safe_load(body.path.read_text(encoding="utf-8"))["muscles"]["list"] if x["name"] == m.name)
        if m.name in table:
            row = table[m.name]
            assert raw["max_isometric_force"] == pytest.approx(row["f_max_n"] / row.get("parts", 1))
            assert raw["optimal_fibre_length"] == pytest.approx(row["l_opt_cm"] / 100)
            assert raw["pennation_at_optimal"] == pytest.approx(math.radians(row["pennation_deg"]))
        else:
            assert raw["optimal_fibre_length"] == by_name[m.name].optimal_fiber_length
            assert raw["max_isometric_force"] == by_name[m.name].max_isometric_force
    lat = [x for x in yaml.safe_load(body.path.read_text(encoding="utf-8"))["muscles"]["list"] if x["name"].startswith("lat_dorsi")]
    assert sum(x["max_isometric_force"] for x in lat) == pytest.approx(126.0)


def test_spinal_rows(derivation):
    rows = {m.name: m.spinal_row for m in load_body("macaque-arm").muscles}
    assert rows["bicep_lh"] == rows["bicep_sh"] == "biceps"
    assert {rows[m] for m in ("tricep_lat", "tricep_lon", "tricep_sho")} == {"triceps"}
    assert {rows[m] for m in ("deltoid_ant", "deltoid_med", "deltoid_pos")} == {"deltoid"}
    assert rows["ext_carpi_rad_longus"] == rows["ext_carp_rad_brevis"] == "ext_carpi_radialis"
    assert rows["brachialis"] is None and rows["teres_major"] is None


def test_every_mtu_keeps_its_normalized_fibre_length_in_the_band(derivation):
    """Over an independent Latin hypercube of the reach workspace (another seed than the fit's,
    plus the corners): rigid tendon and the elastic static equilibrium at the derivation's
    activations. The bisections stop at 1e-12 l_opt; the band is checked as is."""
    raw = yaml.safe_load(load_body("macaque-arm").path.read_text(encoding="utf-8"))["muscles"]["list"]
    params = MTUParameters(
        max_isometric_force=np.array([m["max_isometric_force"] for m in raw]),
        optimal_fibre_length=np.array([m["optimal_fibre_length"] for m in raw]),
        tendon_slack_length=np.array([m["tendon_slack_length"] for m in raw]),
        pennation_at_optimal=np.array([m["pennation_at_optimal"] for m in raw]),
        curve_set=derivation["curve_set"])
    paths = load_path_surrogate(derivation["paths"])
    ws = derivation["reach_workspace"]
    lo = np.array([ws[c][0] for c in paths.coordinates])
    hi = np.array([ws[c][1] for c in paths.coordinates])
    poses = workspace_poses(lo, hi, 1000, int(derivation["workspace_seed"]) + 1)
    l_min, l_max = normalized_fibre_length_range(paths.lengths(poses), params,
                                                 tuple(derivation["check_activations"]))
    band = derivation["operating_range"]
    out = {m["name"]: (round(a, 3), round(b, 3)) for m, a, b in zip(raw, l_min, l_max)
           if a < band[0] or b > band[1]}
    assert set(out) == set(OUTSIDE_BAND), out


def test_the_workspace_lies_within_the_joint_limits(derivation):
    for c, (lo, hi) in derivation["reach_workspace"].items():
        a, b = derivation["joint_limits_deg"][c]
        assert math.radians(a) <= lo < hi <= math.radians(b), c


def test_nmloop_lists_and_inspects_the_body():
    from neuromuscular_bringup.model_inspection import inspect_pose
    from neuromuscular_common.body import available_bodies
    assert "macaque-arm" in available_bodies()
    body = load_body("macaque-arm")
    q = [0.0, 0.0, 0.5, 1.5, 0.0, 0.0, 0.0]
    out = inspect_pose(body, q)
    assert out["body"] == "macaque-arm" and len(out["muscles"]) == 39
    paths = load_path_surrogate("macaque-arm")
    lengths = paths.lengths(np.array(q))
    for name, m in out["muscles"].items():
        assert m["length"] == lengths[paths.muscles.index(name)]
        assert 0.5 <= m["norm_fibre_length_rigid"] and set(m["moment_arms"]) == set(body.joint_names)


def test_the_body_runs_the_whole_chain_in_process(tmp_path):
    """excitation → 39 Hill MTUs → the scaled skeleton → afferents → spinal map, 50 ms from a
    reach-workspace pose, with a constant excitation of 0.05: finite states, 7 joints."""
    from neuromuscular_bringup.inprocess import run_inprocess
    from neuromuscular_bringup.scenarios import load_scenario
    scenario = tmp_path / "macaque-smoke.yaml"
    scenario.write_text(yaml.safe_dump({
        "description": "macaque-arm smoke run", "body": "macaque-arm",
        "controller": "excitation_pattern", "roles": ["plant", "muscles", "sensors", "cns", "mapper"],
        "step_size": 0.001, "duration": 0.05,
        "parameters": {"arm_dynamics": {"initial_position": [0.0, 0.0, 0.3, 1.2, 0.0, 0.0, 0.0],
                                        "initial_velocity": [0.0] * 7},
                       "cns_controller": {"excitation": [0.05] * 39}},
        "cases": {1: {"description": "constant excitation"}}}), encoding="utf-8")
    js = run_inprocess(load_scenario(str(scenario))).joints()
    assert js.names == load_body("macaque-arm").joint_names and len(js.stamps_ns) == 51
    assert np.all(np.isfinite(js.position)) and np.all(np.isfinite(js.velocity))

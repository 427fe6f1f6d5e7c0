"""The forearm cases computed in one process (the same models the nodes run), Table 4.2."""
import numpy as np
import pytest

from neuromuscular_bringup.forearm_analysis import eigenvalues_vs_recruitment
from neuromuscular_bringup.inprocess import resolved_parameters, run_inprocess
from neuromuscular_bringup.scenarios import ScenarioError, load_scenario, parse_override
from neuromuscular_common import topics
from neuromuscular_common.parameters import ParameterError


@pytest.fixture(scope="module")
def results():
    return {case: run_inprocess(load_scenario("forearm", case)) for case in "12345"}


@pytest.mark.parametrize("case, target", [("1", 0.2), ("2", 0.4), ("3", 0.2)])
def test_point_to_point_cases_reach_the_target_without_overshoot(results, case, target):
    theta = results[case].position[:, 0]
    assert abs(theta[-1] - target) < 0.005
    assert (theta.max() - target) / abs(target - theta[0]) < 0.02


def test_table_4_4_figures_are_reproduced(results):
    """Steady flexor force = m g l sin θp / a; spindle steady outputs and max velocities of
    Table 4.4 (reading of the OCR: 2.2e-3/4.3e-3/2.2e-3, 0.52/1.0/0.73 rad/s)."""
    for case, force, ms, vmax, tol in (("1", 18.01, 2.2e-3, 0.52, 0.05), ("2", 35.30, 4.3e-3, 1.0, 0.05),
                                       ("3", 18.01, 2.2e-3, 0.73, 0.30)):
        r = results[case]
        assert r.field(topics.MUSCLE_STATE, "force")[-1, 0] == pytest.approx(force, rel=0.02)
        assert r.field(topics.REFLEX_DRIVE, "spindle_output")[-1, 0] == pytest.approx(ms, rel=0.05)
        assert r.joints().velocity.max() == pytest.approx(vmax, rel=tol)


def test_velocity_gain_rises_from_near_zero_to_the_fig_4_8_range(results):
    bsp = results["1"].field(topics.CNS_COMMAND, "dynamic_gain")[:, 0]
    assert bsp[0] < 0.02 and 1.0 <= bsp[-1] <= 1.4
    assert np.all(np.diff(bsp) >= 0)


def test_case_4_without_amplification_falls_and_with_it_holds():
    scenario = load_scenario("forearm", "4")
    js = run_inprocess(scenario).joints()
    held = js.position[:, 0]
    fell = run_inprocess(load_scenario("forearm", "4", ["cns_controller.delayed_gain_initial=1.0"]))
    assert abs(held[-1] - 0.2) < 0.01
    assert js.times_s[-1] == pytest.approx(5.0) and len(held) == round(5.0 / scenario.step_size) + 1
    assert np.all(np.abs(held[js.times_s >= 1.0] - 0.2) < 0.01)                # 1 s to 5 s
    assert np.abs(fell.position[:, 0]).max() > 0.5


def test_case_5_co_activation(results):
    f1, f5 = (results[c].field(topics.MUSCLE_STATE, "force") for c in "15")
    assert f5[:, 1].max() > f1[:, 1].max() and f5[-1, 0] > 1.0 and f5[-1, 1] > 1.0
    assert abs(results["5"].position[-1, 0] - 0.2) < 0.005


def test_table_4_2_pattern_of_eigenvalues_vs_recruitment_gain():
    eig = eigenvalues_vs_recruitment()
    for f0 in (80000.0, 8000.0):       # overdamped: two real negative
        assert np.all(np.abs(eig[f0].imag) < 1e-9) and np.all(eig[f0].real < 0)
    for f0 in (4000.0, 1000.0):        # damped oscillatory
        assert np.all(np.abs(eig[f0].imag) > 1.0) and np.all(eig[f0].real < 0)
    assert np.sum(eig[100.0].real > 0) == 1 and np.all(np.abs(eig[100.0].imag) < 1e-9)
    # the seed's numbers for orientation (gains unprinted): −388/−10 and −2.93/+1.69
    assert eig[80000.0].real.min() == pytest.approx(-388, rel=0.05)
    assert eig[80000.0].real.max() == pytest.approx(-10, rel=0.05)


def test_linearization_matches_the_closed_form_characteristic_polynomial():
    """I s² + c s + k, c = 2a² cos θp (B + F0 Bsp), k = [2a²(F0 ksp + K) − m g l] cos θp
    (x = a sin θ gives the cos θp; the torque arm is the constant a of K 4.1)."""
    from cns_controller.gain_programming import program_gains
    a2, f0, cos = 0.05 ** 2, 4000.0, np.cos(0.2)
    c = 2 * a2 * cos * (80 + f0 * 0.2)
    k = (2 * a2 * (f0 * 2.0 + program_gains(0.2).muscle_stiffness) - 1.85 * 9.8 * 0.25) * cos
    expected = np.sort_complex(np.roots([0.2, c, k]))
    np.testing.assert_allclose(eigenvalues_vs_recruitment(recruitment_gains=(f0,))[f0], expected,
                               rtol=1e-6)


def test_scenario_overrides_and_errors():
    s = load_scenario("forearm", "4", ["spindle_reflex.conduction_delay=0.02"])
    assert s.parameters["spindle_reflex"]["conduction_delay"] == 0.02
    assert parse_override("arm_dynamics.initial_position=[0.1]") == ("arm_dynamics", "initial_position", [0.1])
    with pytest.raises(ScenarioError, match="unknown node 'spindle'"):
        load_scenario("forearm", "1", ["spindle.conduction_delay=0.1"])
    with pytest.raises(ScenarioError, match="not node.param=value"):
        parse_override("conduction_delay=0.1")
    with pytest.raises(ParameterError, match="node muscle_model: unknown parameter"):
        resolved_parameters(load_scenario("forearm", "1", ["muscle_model.visc=1.0"]))

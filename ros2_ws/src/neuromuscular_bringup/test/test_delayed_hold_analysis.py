"""`nmloop analyze forearm`'s case-4 hold margin, and the delayed loop against the numerical
linearization of the model objects the nodes run (forearm_analysis.closed_loop_field)."""
import numpy as np
import pytest

from cns_controller.delayed_loop import linearize_hold, rightmost_roots
from cns_controller.gain_programming import program_gains
from neuromuscular_bringup.forearm_analysis import closed_loop_field, delayed_hold_lines, jacobian


@pytest.mark.parametrize("bsp", [0.0388, 0.2, 1.4])
def test_undelayed_roots_equal_the_eigenvalues_of_the_numerical_linearization(bsp):
    gains = {"spindle_position_gain": program_gains(0.2).spindle_position_gain,
             "spindle_velocity_gain": bsp, "viscosity": 80.0}
    a = jacobian(closed_loop_field(8000.0, 0.2, gains), np.array([0.2, 0.0]))
    numeric = np.sort_complex(np.linalg.eigvals(a))
    analytic = np.sort_complex(rightmost_roots(linearize_hold(0.2, bsp, 0.0)))
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6)


def test_analyze_forearm_prints_the_case_4_hold_margin():
    lines = delayed_hold_lines()
    text = "\n".join(lines)
    assert "d = 0.05 s" in text and "(stable)" in text
    assert "hold Bsp = 0.0388 s/m" in text
    assert "delay margin 109" in text and "phase margin" in text
    assert "+31.875+44.284j" in text.replace(" 31.875", " +31.875")  # the movement cap, unstable
    hold = next(line for line in lines if "hold Bsp" in line)
    first = complex(hold.split("roots ")[1].split(",")[0])
    assert first.real < -5.0


def test_no_hold_lines_for_an_undelayed_case():
    assert "no hold gains" in delayed_hold_lines("1")[-1]

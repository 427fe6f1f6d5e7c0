"""The linearized delayed forearm loop (K 4.1, 4.3, 4.4, 4.7-4.8) and the case-4 hold gains."""
import math

import numpy as np
import pytest

from cns_controller.delayed_loop import (DelayedLoop, count_roots_right_of, crossover_frequencies,
                                         delay_margin, design_hold, gain_margins, hold_angle,
                                         linearize_hold, pade_exp_coefficients, rightmost_roots,
                                         scaled, spectral_abscissa)
from cns_controller.programmed_cns import ProgrammedCNS, ProgrammedJoint
from cns_controller.gain_programming import (DelayAmplification, DelayedHold, InternalModel,
                                             program_gains)

D = 0.05  # K 4.4 case 4


@pytest.fixture(scope="module")
def hold():
    return design_hold(0.2, D)


def simulate_rate(loop: DelayedLoop, duration: float, window: float, h: float = 1e-5) -> float:
    """Growth rate of δθ from an explicit simulation of the linear DDE (an independent check
    of the roots): semi-implicit Euler, history at rest, δθ(0) = 1e-6; the log of the peak
    |δθ| over the last ``window`` s (> one period) against that over the window ending at half
    the duration."""
    n, lag = int(round(duration / h)), int(round(loop.delay / h))
    x = np.zeros(n + 1)
    v = np.zeros(n + 1)
    x[0] = 1e-6
    for k in range(n):
        j = k - lag
        xd, vd = (x[j], v[j]) if j >= 0 else (x[0], 0.0)
        a = -(loop.viscous * v[k] + loop.stiffness * x[k] + loop.spindle_stiffness * xd
              + loop.spindle_damping * vd) / loop.inertia
        v[k + 1] = v[k] + h * a
        x[k + 1] = x[k] + h * v[k + 1]
    w = int(round(window / h))
    early, late = np.abs(x[n // 2 - w:n // 2]).max(), np.abs(x[n - w:]).max()
    return float(math.log(late / early) / (h * (n - n // 2)))


def test_pade_pair_approximates_exp():
    p, q = pade_exp_coefficients(8)
    x = np.linspace(-2, 2, 9)
    approx = np.polynomial.polynomial.polyval(x, p) / np.polynomial.polynomial.polyval(x, q)
    np.testing.assert_allclose(approx, np.exp(-x), rtol=1e-10)


def test_coefficients_follow_k_4_1_to_4_8():
    g = program_gains(0.2)
    loop = linearize_hold(0.2, 0.5, D)
    a, c = 0.05, math.cos(0.2)
    assert loop.inertia == 0.2
    assert loop.viscous == pytest.approx(2 * a * a * c * 80.0)
    assert loop.spindle_stiffness == pytest.approx(2 * a * a * c * 8000 * g.spindle_position_gain)
    assert loop.spindle_damping == pytest.approx(2 * a * a * c * 8000 * 0.5)
    assert loop.stiffness == pytest.approx(2 * a * a * c * g.muscle_stiffness - 1.85 * 9.8 * 0.25 * c)
    # unstable without the spindle (gravity wins), stable statically with it
    assert loop.stiffness < 0 < loop.stiffness + loop.spindle_stiffness
    # extensor slack: the flexor alone balances gravity at every angle (K 4.14-4.15)
    slack = linearize_hold(0.2, 0.5, D, sides=1)
    assert slack.stiffness + slack.spindle_stiffness == pytest.approx(0.0, abs=1e-12)


def test_hold_angle_is_the_target_only_without_amplification():
    assert hold_angle(0.2) == pytest.approx(0.2, abs=1e-12)
    amplified = hold_angle(0.2, amplification=1.05)
    assert amplified < 0.19
    # static balance with the programmed forces at θ*
    g, a, f0, x = program_gains(0.2), 0.05, 8000.0, 0.05 * math.sin(amplified)
    ms = 1.05 * g.spindle_position_gain * x
    ff = f0 * ms + g.muscle_stiffness * x
    fe = f0 * (g.extensor_command - ms) - g.muscle_stiffness * x
    assert fe > 0 and a * (fe - ff) + 1.85 * 9.8 * 0.25 * math.sin(amplified) == pytest.approx(0, abs=1e-9)


@pytest.mark.parametrize("bsp", [0.0, 0.0388, 0.2, 1.4])
def test_without_delay_the_roots_are_the_eigenvalues_of_the_linearization(bsp):
    loop = linearize_hold(0.2, bsp, 0.0)
    np.testing.assert_allclose(np.sort_complex(rightmost_roots(loop)),
                               np.sort_complex(np.linalg.eigvals(loop.state_matrix())), rtol=1e-10)
    # a tiny delay moves them continuously
    near = rightmost_roots(linearize_hold(0.2, bsp, 1e-6))[:2]
    np.testing.assert_allclose(np.sort_complex(near), np.sort_complex(rightmost_roots(loop)),
                               rtol=1e-3, atol=1e-3)


@pytest.mark.parametrize("bsp", [0.0, 0.005, 0.0388, 0.1, 0.3, 1.4])
def test_roots_solve_the_quasi_polynomial_and_none_is_missing(bsp):
    loop = linearize_hold(0.2, bsp, D)
    roots = rightmost_roots(loop)
    assert len(roots) >= 6
    for s in roots[:6]:
        scale = abs(loop.inertia * s * s) + abs(loop.spindle_damping * s) + abs(loop.stiffness) + 1
        assert abs(loop.characteristic(s)) < 1e-9 * scale
    # argument principle (no Padé) agrees with the count of found roots right of σ
    for sigma in (roots[0].real - 0.5, 0.0, -2.0, -10.0):
        found = int(np.sum(roots.real > sigma))
        assert count_roots_right_of(loop, sigma) == found, sigma


def test_movement_cap_is_unstable_with_the_delay_and_the_hold_is_stable(hold):
    moving = linearize_hold(0.2, 1.4, D)
    assert spectral_abscissa(moving) > 25.0             # today's instability: +31.9 ± 44.3i
    assert count_roots_right_of(moving, 0.0) >= 2
    assert spectral_abscissa(moving.without_delay()) < 0     # stable without the delay (−0.08, −276)
    assert 0.02 < hold.dynamic_gain < 0.06 and hold.amplification == 1.0
    assert hold.roots[0].real < -5.0
    assert count_roots_right_of(hold.loop, -5.0) == 0
    lo, hi = hold.stable_range
    assert lo < hold.dynamic_gain < hi < 1.4
    assert spectral_abscissa(linearize_hold(0.2, lo * 0.9, D)) > 0
    assert spectral_abscissa(linearize_hold(0.2, hi * 1.1, D)) > 0
    assert spectral_abscissa(linearize_hold(0.2, lo * 1.1, D)) < 0
    # optimal: neighbouring gains decay more slowly
    for b in (0.8 * hold.dynamic_gain, 1.2 * hold.dynamic_gain):
        assert spectral_abscissa(linearize_hold(0.2, b, D)) > hold.roots[0].real


@pytest.mark.parametrize("bsp, duration, window", [(0.03, 5.0, 1.6), (0.0, 10.0, 1.6),
                                                   (1.4, 0.8, 0.3)])
def test_simulated_dde_grows_at_the_rightmost_root_rate(bsp, duration, window):
    loop = linearize_hold(0.2, bsp, D)
    rate = simulate_rate(loop, duration, window)
    assert rate == pytest.approx(spectral_abscissa(loop), abs=0.05 * abs(spectral_abscissa(loop)) + 0.03)


def test_delay_margin_is_where_the_roots_cross_the_imaginary_axis(hold):
    m = delay_margin(hold.loop)
    (wc,) = crossover_frequencies(hold.loop)
    assert m.crossover == pytest.approx(wc)
    assert abs(hold.loop.open_loop(1j * wc)) == pytest.approx(1.0)
    assert m.margin > 0.08 and m.critical_delay == pytest.approx(D + m.margin)
    assert m.phase_margin == pytest.approx(wc * m.margin)
    at = linearize_hold(0.2, hold.dynamic_gain, m.critical_delay)
    assert abs(at.characteristic(1j * wc)) < 1e-9
    assert spectral_abscissa(linearize_hold(0.2, hold.dynamic_gain, m.critical_delay - 1e-3)) < 0
    assert spectral_abscissa(linearize_hold(0.2, hold.dynamic_gain, m.critical_delay + 1e-3)) > 0
    # today's cap: the 50 ms delay is already beyond its critical delay
    assert delay_margin(linearize_hold(0.2, 1.4, D)).margin < 0


def test_gain_margins_bracket_the_amplification(hold):
    lo, hi = gain_margins(hold.loop)
    assert lo == pytest.approx(-hold.loop.stiffness / hold.loop.spindle_stiffness, rel=1e-5)
    assert 2.0 < hi < 10.0
    assert spectral_abscissa(scaled(hold.loop, hi)) == pytest.approx(0.0, abs=1e-3)


def test_no_stable_hold_beyond_every_gains_delay_margin():
    with pytest.raises(ValueError, match="no spindle velocity gain"):
        design_hold(0.2, 0.5)


class _OneJoint:
    """A ProgrammedCNS on one flexor/extensor pair, stepped with scalars."""

    def __init__(self, **kwargs) -> None:
        self.cns = ProgrammedCNS(["biceps", "triceps"], [ProgrammedJoint("elbow", 0, 1)], **kwargs)

    @property
    def programs_hold(self) -> bool:
        return self.cns.programs_hold

    def step(self, t, target, q, v):
        return self.cns.step(t, [target], [q], [v])


def cns(delay: float, initial: float = 2.0) -> _OneJoint:
    return _OneJoint(amplification=DelayAmplification(initial, 0.2), hold=DelayedHold(delay))


def test_cns_switches_to_the_hold_gains_when_the_movement_ends(hold):
    c = cns(D)
    assert c.step(0.0, 0.2, 0.0, 0.0).dynamic_gain[0] == pytest.approx(0.01)
    moving = c.step(0.5, 0.2, 0.19, 0.2)               # toward the target: the schedule
    assert moving.dynamic_gain[0] > 0.05 and moving.delayed_gain[0] > 1.05
    turned = c.step(0.6, 0.2, 0.199, -1e-4)            # the velocity has passed zero
    assert turned.dynamic_gain[0] == pytest.approx(hold.dynamic_gain, rel=1e-6)
    assert turned.delayed_gain[0] == 1.0
    later = c.step(3.0, 0.2, 0.2, 0.0)                 # and stays (no ratchet to 1.4)
    assert later.dynamic_gain[0] == turned.dynamic_gain[0]
    assert c.step(3.1, 0.3, 0.2, 0.0).dynamic_gain[0] < 0.02   # a new movement


@pytest.mark.parametrize("delay, initial", [(0.0, 2.0), (D, 1.0)])
def test_no_hold_without_a_known_delay_or_without_amplification(delay, initial):
    c, plain = cns(delay, initial), _OneJoint(amplification=DelayAmplification(initial, 0.2))
    for t, q, v in ((0.0, 0.0, 0.0), (0.5, 0.19, 0.1), (0.6, 0.199, -1e-4), (1.9, 0.2, 0.0)):
        a, b = c.step(t, 0.2, q, v), plain.step(t, 0.2, q, v)
        np.testing.assert_array_equal(a.command(), b.command())
    assert not c.programs_hold


def test_a_delay_no_gain_can_hold_is_a_parameter_error():
    from cns_controller.controllers import build_controller, controller_parameters
    from neuromuscular_common.body import load_body
    from neuromuscular_common.parameters import ParameterError, resolve

    body = load_body("forearm")
    values = resolve(controller_parameters(body, "gain_programming"),
                     {"spindle_delay": 0.5, "delayed_gain_initial": 2.0})
    with pytest.raises(ParameterError, match="spindle_delay' = 0.5: no spindle velocity gain"):
        build_controller(body, "gain_programming", values)
    ok = build_controller(body, "gain_programming", {**values, "spindle_delay": D})
    assert ok.cns.programs_hold

"""Tests of Prochazka's afferent rates (P 3.1-3.4) against values computed by hand."""
import dataclasses

import numpy as np
import pytest

from spindle_reflex.afferents import (
    DEFAULT_COEFFICIENTS,
    ProchazkaCoefficients,
    afferent_rates,
    ia_rate,
    ib_rate,
    ii_rate,
)

# Reference state (SI): v = 0.01 m/s = 10 mm/s, l_M = 50 mm, l_opt = 46 mm, a = 0.2.
V, L, L_OPT, A = 0.01, 0.050, 0.046, 0.2
TEN_POW_0_6 = 3.981071705534972  # 10 ** 0.6, by hand/calculator
# Ia (P 3.1): 4.3 * 10^0.6 + 2 * 4 + 50 * 0.2 + 20
IA_REF = 4.3 * TEN_POW_0_6 + 8.0 + 10.0 + 20.0  # = 55.1186...
# II (P 3.3): 13.5 * 4 + 20 * 0.2 + 10
II_REF = 54.0 + 4.0 + 10.0  # = 68


def test_default_coefficients_are_the_seed_values():
    c = ProchazkaCoefficients()
    assert (c.ia_velocity_gain, c.ia_velocity_exponent, c.ia_length_gain) == (4.3, 0.6, 2.0)
    assert (c.ia_activation_gain, c.ia_constant) == (50.0, 20.0)
    assert c.ib_force_gain == 333.0
    assert (c.ii_length_gain, c.ii_activation_gain, c.ii_constant) == (13.5, 20.0, 10.0)
    assert c == DEFAULT_COEFFICIENTS


def test_coefficients_are_frozen_and_validated():
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_COEFFICIENTS.ia_constant = 10.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="ia_length_gain"):
        ProchazkaCoefficients(ia_length_gain=float("nan"))
    with pytest.raises(ValueError, match="ia_velocity_exponent"):
        ProchazkaCoefficients(ia_velocity_exponent=0.0)


def test_ia_hand_value():
    assert ia_rate(V, L, L_OPT, A) == pytest.approx(55.11860833380038, rel=1e-12)
    assert ia_rate(V, L, L_OPT, A) == pytest.approx(IA_REF, rel=1e-12)


def test_ia_velocity_term_is_odd():
    # v = -10 mm/s: -4.3 * 10^0.6 + 8 + 10 + 20 = 20.8814
    assert ia_rate(-V, L, L_OPT, A) == pytest.approx(-4.3 * TEN_POW_0_6 + 38.0, rel=1e-12)
    # v = 0: sign(0) = 0, only length, activation and constant remain
    assert ia_rate(0.0, L, L_OPT, A) == pytest.approx(38.0, rel=1e-12)


def test_ii_hand_value():
    assert ii_rate(L, L_OPT, A) == pytest.approx(II_REF, rel=1e-12)


def test_ib_hand_value():
    # F_M = F_max / 2 (bicep long, F_max = 129 N): 333 * 0.5
    assert ib_rate(64.5, 129.0) == pytest.approx(166.5, rel=1e-12)


def test_mm_conversion_of_each_term():
    base = ia_rate(0.0, L_OPT, L_OPT, 0.0)
    assert base == pytest.approx(20.0)  # const_I only
    # 1 mm of stretch = 0.001 m -> +k_dI = +2 imp/s (Ia) and +k_dII = +13.5 imp/s (II)
    assert ia_rate(0.0, L_OPT + 0.001, L_OPT, 0.0) - base == pytest.approx(2.0)
    assert ii_rate(L_OPT + 0.001, L_OPT, 0.0) - ii_rate(L_OPT, L_OPT, 0.0) == pytest.approx(13.5)
    # 1 mm/s = 0.001 m/s -> k_v * 1^0.6 = 4.3 imp/s ; 100 mm/s -> 4.3 * 100^0.6 = 4.3 * 15.84893 = 68.15041
    assert ia_rate(0.001, L_OPT, L_OPT, 0.0) - base == pytest.approx(4.3)
    assert ia_rate(0.1, L_OPT, L_OPT, 0.0) - base == pytest.approx(68.150407, rel=1e-6)


def test_clipping_at_zero():
    # Ia: v = -100 mm/s -> 20 - 68.15 < 0 -> 0
    assert ia_rate(-0.1, L_OPT, L_OPT, 0.0) == 0.0
    # II: l_M 6 mm short of l_opt -> -81 + 10 < 0 -> 0
    assert ii_rate(0.040, L_OPT, 0.0) == 0.0
    # Ib: a negative fibre force gives 0, not a negative rate
    assert ib_rate(-5.0, 100.0) == 0.0
    # just above zero is not clipped: II with -0.7 mm -> -9.45 + 10 = 0.55
    assert ii_rate(L_OPT - 0.0007, L_OPT, 0.0) == pytest.approx(0.55)


def test_activation_gains_zero_fig_3_6():
    c = DEFAULT_COEFFICIENTS.replace(ia_activation_gain=0.0, ii_activation_gain=0.0)
    # Ia without the 50 a term: 4.3 * 10^0.6 + 8 + 20 ; II without 20 a: 54 + 10
    assert ia_rate(V, L, L_OPT, A, c) == pytest.approx(4.3 * TEN_POW_0_6 + 28.0, rel=1e-12)
    assert ii_rate(L, L_OPT, A, c) == pytest.approx(64.0, rel=1e-12)
    # and the rates no longer depend on activation
    assert ia_rate(V, L, L_OPT, 1.0, c) == ia_rate(V, L, L_OPT, 0.0, c)


def test_other_constants_are_used():
    c = DEFAULT_COEFFICIENTS.replace(ia_constant=10.0, ii_constant=0.0, ib_force_gain=100.0)
    assert ia_rate(0.0, L_OPT, L_OPT, 0.0, c) == pytest.approx(10.0)
    assert ii_rate(L, L_OPT, 0.0, c) == pytest.approx(54.0)
    assert ib_rate(50.0, 200.0, c) == pytest.approx(25.0)


def test_vectorized_over_time_and_muscles():
    # 3 time steps x 2 muscles, l_opt per muscle (broadcast over time)
    l_opt = np.array([0.046, 0.065])
    v = np.array([[0.01, 0.0], [-0.01, 0.001], [-0.1, 0.0]])
    l_m = np.array([[0.050, 0.065], [0.050, 0.066], [0.046, 0.060]])
    a = np.array([[0.2, 0.0], [0.2, 0.5], [0.0, 1.0]])
    expected_ia = np.array(
        [
            [IA_REF, 20.0],
            [-4.3 * TEN_POW_0_6 + 38.0, 4.3 + 2.0 + 25.0 + 20.0],
            [0.0, -10.0 + 50.0 + 20.0],
        ]
    )
    expected_ii = np.array(
        [[II_REF, 10.0], [II_REF, 13.5 + 10.0 + 10.0], [10.0, max(-67.5 + 20.0 + 10.0, 0.0)]]
    )
    ia = ia_rate(v, l_m, l_opt, a)
    ii = ii_rate(l_m, l_opt, a)
    assert ia.shape == (3, 2) and ii.shape == (3, 2)
    np.testing.assert_allclose(ia, expected_ia, rtol=1e-12)
    np.testing.assert_allclose(ii, expected_ii, rtol=1e-12, atol=1e-12)


def test_afferent_rates_dict():
    out = afferent_rates(
        np.array([V, 0.0]),
        np.array([L, L_OPT]),
        np.array([L_OPT, L_OPT]),
        np.array([A, 0.0]),
        np.array([64.5, 10.0]),
        np.array([129.0, 100.0]),
    )
    assert set(out) == {"ia", "ii", "ib"}
    np.testing.assert_allclose(out["ia"], [IA_REF, 20.0], rtol=1e-12)
    np.testing.assert_allclose(out["ii"], [II_REF, 10.0], rtol=1e-12)
    np.testing.assert_allclose(out["ib"], [166.5, 33.3], rtol=1e-12)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: ia_rate(np.nan, L, L_OPT, A), "fibre_velocity"),
        (lambda: ia_rate(V, [L, np.nan], L_OPT, A), "fibre_length"),
        (lambda: ia_rate(V, L, L_OPT, np.nan), "activation"),
        (lambda: ii_rate(L, np.nan, A), "optimal_length"),
        (lambda: ib_rate(np.nan, 100.0), "fibre_force"),
        (lambda: ib_rate(1.0, np.nan), "max_isometric_force"),
    ],
)
def test_nan_inputs_raise_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name} contains NaN"):
        call()


def test_non_positive_optimal_length_and_max_force_raise():
    with pytest.raises(ValueError, match="optimal_length must be > 0"):
        ia_rate(V, L, 0.0, A)
    with pytest.raises(ValueError, match="optimal_length must be > 0"):
        ii_rate(L, [0.046, -0.01], A)
    with pytest.raises(ValueError, match="max_isometric_force must be > 0"):
        ib_rate(10.0, 0.0)
    with pytest.raises(ValueError, match="max_isometric_force must be > 0"):
        afferent_rates(V, L, L_OPT, A, 10.0, -1.0)


def test_ia_rises_with_lengthening_velocity_and_ii_does_not():
    """P 3.1 has the velocity term, P 3.3 has none: along a sweep of fibre velocity at one
    length and activation, Ia increases strictly (where not clipped) and II is constant."""
    velocities = np.linspace(-0.005, 0.05, 23)          # m/s: shortening to fast stretch
    lengths = np.full_like(velocities, L)
    rates = afferent_rates(velocities, lengths, L_OPT, A, np.zeros_like(velocities), 1.0)
    ia, ii = rates["ia"], rates["ii"]
    assert np.all(np.diff(ia) > 0)
    np.testing.assert_array_equal(ii, ii[0])
    assert ii[0] == pytest.approx(II_REF, rel=1e-12)

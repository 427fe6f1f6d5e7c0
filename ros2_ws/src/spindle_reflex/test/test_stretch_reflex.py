"""Per-pathway afferent conduction delays and the Ia stretch reflex (stretch_reflex.py).

Every comparison is exact (==) where the computation copies numbers (delay lines, the zero
drive), and to 1e-12 relative where the test recomputes the law by hand in floating point.
"""
import numpy as np
import pytest

from neuromuscular_common.body import load_body
from neuromuscular_common.delay_line import DelayLine
from neuromuscular_common.parameters import ParameterError, resolve
from spindle_reflex.afferents import afferent_rates
from spindle_reflex.sensors import SENSOR_PARAMETERS, SpinalSensors
from spindle_reflex.stretch_reflex import AfferentConduction, IaStretchReflex

MUSCLES = ("TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA")   # arm26, array order


def test_each_pathway_delays_by_its_own_whole_number_of_steps():
    delays = {"ia": 3, "ii": 7, "ib": 0}
    conduction = AfferentConduction(delays)
    sent = [{p: np.array([100.0 * k + i, -k]) for i, p in enumerate(("ia", "ii", "ib"))}
            for k in range(20)]
    arrived = [conduction.push(rates) for rates in sent]
    for p, d in delays.items():
        for k in range(20):
            # before the line has filled, the pathway carries the step-0 rate (at rest)
            np.testing.assert_array_equal(arrived[k][p], sent[max(k - d, 0)][p])


def test_upcoming_is_what_the_next_push_returns():
    line = DelayLine(4)
    assert line.upcoming() is None
    for k in range(12):
        line.push(np.array([float(k)]))
        expected = line.upcoming()
        assert line.push(np.array([float(k) + 0.5]))[0] == expected[0]
        line.push(np.array([float(k)]))   # keep going with another sample
    with pytest.raises(ValueError, match="0 steps"):
        DelayLine(0).upcoming()


def _reflex(gain, loop=("BIClong", "BICshort"), steps=2):
    line = DelayLine(steps)
    return IaStretchReflex(MUSCLES, list(loop), gain, line), line


def test_reflex_law_on_hand_computed_rates():
    """reflex_m(k) = g (Ia_m(k − d) − Ia_m(0))⁺ in the loop, 0 outside it; d = 2 steps."""
    reflex, line = _reflex(0.004)
    ia = [np.array([30.0, 31.0, 32.0, 40.0, 41.0, 50.0]),      # k = 0: the rest rates
          np.array([35.0, 31.0, 32.0, 55.0, 36.0, 80.0]),      # k = 1
          np.array([35.0, 31.0, 32.0, 60.0, 51.0, 80.0])]      # k = 2
    drives = [reflex.drive()]              # step 0: no afferent step yet → 0
    for rate in ia:                        # afferents(k), then the reflex of step k + 1
        reflex.observe(rate)
        line.push(rate)
        drives.append(reflex.drive())
    np.testing.assert_array_equal(drives[0], np.zeros(6))
    np.testing.assert_array_equal(drives[1], np.zeros(6))  # arriving at k = 1: Ia(−1) = rest
    np.testing.assert_array_equal(drives[2], np.zeros(6))  # arriving at k = 2: Ia(0) = rest
    # arriving at k = 3: Ia(1): BIClong 0.004·15, BICshort (36 − 41)⁺ = 0; BRA not in the loop
    np.testing.assert_allclose(drives[3], [0, 0, 0, 0.004 * 15.0, 0, 0], rtol=1e-12, atol=0)


def test_zero_gain_or_no_muscles_is_no_reflex():
    for reflex, _ in (_reflex(0.0), _reflex(0.01, loop=())):
        assert not reflex.active
        reflex.observe(np.full(6, 10.0))
        np.testing.assert_array_equal(reflex.drive(), np.zeros(6))


def test_unknown_muscle_and_a_loop_within_a_step_are_refused_by_name():
    with pytest.raises(ValueError, match=r"stretch_reflex_muscles.*unknown name\(s\) \['biceps'\]"):
        IaStretchReflex(MUSCLES, ["biceps"], 0.01, DelayLine(5))
    with pytest.raises(ValueError, match="ia_conduction_delay"):
        IaStretchReflex(MUSCLES, ["BIClong"], 0.01, DelayLine(0))


def _sensors(**values):
    return SpinalSensors(load_body("arm26"), resolve(SENSOR_PARAMETERS, {"body": "arm26", **values}))


def test_sensor_parameters_name_the_bad_delay_and_muscle():
    with pytest.raises(ParameterError, match="ii_conduction_delay = 0.0025 s is not a whole number"):
        _sensors(ii_conduction_delay=0.0025)
    with pytest.raises(ParameterError, match="arm26.*stretch_reflex_muscles.*'bicep_lh'"):
        _sensors(stretch_reflex_muscles=["bicep_lh"], stretch_reflex_gain=0.01,
                 ia_conduction_delay=0.02)
    with pytest.raises(ParameterError, match="stretch_reflex_gain"):
        _sensors(stretch_reflex_gain=-1.0)


def _state(k):
    """A muscle state of step k (SI): BIClong lengthening from step 3, the others at rest."""
    n = len(MUSCLES)
    v = np.zeros(n)
    v[3] = 0.02 * max(k - 2, 0)
    return dict(fibre_velocity=v, fibre_length=np.full(n, 0.11), optimal_length=np.full(n, 0.1),
                activation=np.full(n, 0.01), fibre_force=np.full(n, 5.0),
                max_isometric_force=np.full(n, 600.0))


def test_central_delay_shifts_the_drive_by_whole_steps():
    line = DelayLine(1)
    reflex = IaStretchReflex(MUSCLES, ["BRA"], 0.5, line, central_delay_steps=3)
    drives = [reflex.drive()]
    for k in range(8):
        rate = np.full(6, 10.0 + k)          # Ia rises by 1 imp/s per step from rest
        reflex.observe(rate)
        line.push(rate)
        drives.append(reflex.drive())
    # at the cord, step k: 0.5 (Ia(k − 1) − Ia(0))⁺ = 0.5 max(k − 1, 0); then 3 steps more
    assert [d[5] for d in drives] == [0.5 * max(k - 4, 0) for k in range(9)]
    assert all(d[:5].tolist() == [0.0] * 5 for d in drives)


def test_sensors_publish_the_delayed_rates_and_the_reflex_reads_the_published_ia():
    """The node's order: reflex(k), afferents(k). The rates published at k are the rates of
    k − d_p; the loop muscle's reflex drive at k is g (published Ia(k − d_c) − Ia(0))⁺."""
    d_ia, d_ii, d_c, gain = 5, 2, 3, 0.003
    sensors = _sensors(ia_conduction_delay=d_ia * 1e-3, ii_conduction_delay=d_ii * 1e-3,
                       stretch_reflex_central_delay=d_c * 1e-3,
                       stretch_reflex_muscles=["BIClong"], stretch_reflex_gain=gain)
    assert sensors.reflex_reads_afferents
    zeros = np.zeros(6)
    drive, published, produced = [], [], []
    for k in range(20):
        drive.append(sensors.reflex(zeros, zeros, zeros, zeros, np.ones(6))[:, 3])
        s = _state(k)
        published.append(sensors.afferents(s["fibre_velocity"], s["fibre_length"],
                                           s["optimal_length"], s["activation"],
                                           s["fibre_force"], s["max_isometric_force"]))
        produced.append(afferent_rates(**_state(k), coeffs=sensors.coefficients))
    for k in range(20):
        np.testing.assert_array_equal(published[k]["ia"], produced[max(k - d_ia, 0)]["ia"])
        np.testing.assert_array_equal(published[k]["ii"], produced[max(k - d_ii, 0)]["ii"])
        np.testing.assert_array_equal(published[k]["ib"], produced[k]["ib"])
        at_cord = published[k - d_c]["ia"][3] if k >= d_c else published[0]["ia"][3]
        expected = gain * max(at_cord - published[0]["ia"][3], 0.0)
        assert drive[k][3] == pytest.approx(expected, rel=1e-12, abs=0)
        assert drive[k][[0, 1, 2, 4, 5]].tolist() == [0.0] * 5   # outside the loop
    # BIClong's Ia first rises at step 3 (its velocity), its reflex d_ia + d_c steps later
    first = next(k for k in range(20) if drive[k][3] > 0)
    assert first == 3 + d_ia + d_c


def test_without_delays_or_reflex_the_sensors_are_unchanged():
    """Defaults: the rates are P 3.1-3.4 of the step and the drive is the K 4.7-4.8 arc's."""
    sensors = _sensors()
    assert not sensors.reflex_reads_afferents
    s = _state(7)
    out = sensors.afferents(s["fibre_velocity"], s["fibre_length"], s["optimal_length"],
                            s["activation"], s["fibre_force"], s["max_isometric_force"])
    for p, rate in afferent_rates(**_state(7), coeffs=sensors.coefficients).items():
        np.testing.assert_array_equal(out[p], rate)

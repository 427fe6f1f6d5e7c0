"""Tests of the spinal-segment map (P 3.5, Table 3.3)."""
import numpy as np
import pytest

from afferent_mapper.segments import (
    SEGMENTS,
    TABLE_3_3,
    TABLE_3_3_SEGMENTS,
    SegmentMap,
    row_for_muscle,
)

# Table 3.3 values typed again here (C5..T1 columns), independent of the module's table.
BICEPS = {"C5": 0.2016, "C6": 0.4651, "C7": 0.2523, "C8": 0.0808, "T1": 0.0}
TRICEPS = {"C5": 0.0054, "C6": 0.0475, "C7": 0.2608, "C8": 0.5331, "T1": 0.1498}


def test_segments_default_is_c5_to_t1():
    assert SEGMENTS == ("C5", "C6", "C7", "C8", "T1")
    assert TABLE_3_3_SEGMENTS == ("C4", "C5", "C6", "C7", "C8", "T1", "T2")


def test_table_3_3_rows_sum_to_one():
    # 4-decimal entries, up to 7 per row: rounding error <= 7 * 0.00005 = 3.5e-4; allow 1e-3.
    assert len(TABLE_3_3) == 12
    for name, row in TABLE_3_3.items():
        assert len(row) == 7, name
        assert sum(row) == pytest.approx(1.0, abs=1e-3), name
        assert min(row) >= 0.0, name


def test_table_3_3_spot_values_and_deltoid_equals_biceps():
    col = TABLE_3_3_SEGMENTS.index
    assert TABLE_3_3["deltoid"] == TABLE_3_3["biceps"]
    assert TABLE_3_3["ext_carpi_radialis"][col("C4")] == 0.0042
    assert TABLE_3_3["triceps"][col("T2")] == 0.0033
    assert TABLE_3_3["flex_digit_profundus"][col("T2")] == 0.0308
    assert TABLE_3_3["ext_carpi_ulnaris"][col("C6")] == 0.0197
    assert TABLE_3_3["abd_poll_longus"][col("T1")] == 0.5907


@pytest.mark.parametrize(
    "name, row",
    [
        ("biceps", "biceps"),
        ("bicep_long", "biceps"),
        ("bicep short", "biceps"),
        ("biceps_brachii", "biceps"),
        ("Biceps-Brachii", "biceps"),
        ("tricep_lateral", "triceps"),
        ("tricep long", "triceps"),
        ("triceps", "triceps"),
        ("deltoid_anterior", "deltoid"),
        ("deltoid posterior", "deltoid"),
        ("ext_carpi_radialis_longus", "ext_carpi_radialis"),
        ("ext. carpi radialis brevis", "ext_carpi_radialis"),
        ("flex_carpi_ulnaris", "flex_carpi_ulnaris"),
        ("ext_digitorum", "ext_digitorum"),
        ("ext_digiti_minimi", "ext_digiti"),
        ("FLEX DIGIT PROFUNDUS", "flex_digit_profundus"),
    ],
)
def test_row_for_muscle_heads(name, row):
    assert row_for_muscle(name) == row


@pytest.mark.parametrize(
    "name", ["brachialis", "brachioradialis", "dorsoepitrochlearis", "bicepsx", "ext_carpi"]
)
def test_row_for_muscle_without_row(name):
    assert row_for_muscle(name) is None


def test_weights_biceps_triceps():
    m = SegmentMap(["biceps", "triceps"])
    assert m.segments == SEGMENTS
    assert m.weights.shape == (5, 2)
    np.testing.assert_array_equal(m.weights[:, 0], [BICEPS[s] for s in SEGMENTS])
    np.testing.assert_array_equal(m.weights[:, 1], [TRICEPS[s] for s in SEGMENTS])
    assert m.muscles_without_row == ()
    with pytest.raises(ValueError):
        m.weights[0, 0] = 1.0  # read-only


def test_activity_biceps_triceps_by_hand():
    m = SegmentMap(["biceps", "triceps"])
    f = np.array([10.0, 30.0])
    a = m.activity(f)
    assert a.shape == (5,)
    # C6 by hand: (0.4651*10 + 0.0475*30) / (0.4651 + 0.0475) = 6.076 / 0.5126
    assert a[SEGMENTS.index("C6")] == pytest.approx(11.853297, rel=1e-6)
    # C5: (2.016 + 0.162) / 0.2070 = 10.521739
    assert a[SEGMENTS.index("C5")] == pytest.approx(10.521739, rel=1e-6)
    # T1: only the triceps projects there -> its rate
    assert a[SEGMENTS.index("T1")] == pytest.approx(30.0)
    # a weighted mean stays between the extreme rates
    assert np.all((a >= 10.0) & (a <= 30.0))


def test_activity_time_vectorized():
    m = SegmentMap(["biceps", "triceps"])
    f = np.array([[10.0, 30.0], [0.0, 0.0], [20.0, 20.0], [40.0, 0.0]])
    a = m.activity(f)
    assert a.shape == (4, 5)
    c6 = SEGMENTS.index("C6")
    np.testing.assert_allclose(
        a[:, c6], [6.076 / 0.5126, 0.0, 20.0, 40.0 * 0.4651 / 0.5126], rtol=1e-12
    )
    # equal rates everywhere give that rate in every segment with a projection
    np.testing.assert_allclose(a[2], 20.0)
    # T1 gets no biceps weight: 40 imp/s in biceps alone gives 0 in T1
    assert a[3, SEGMENTS.index("T1")] == 0.0


def test_zero_weight_segment_gives_zero():
    m = SegmentMap(["biceps", "deltoid_middle"])
    t1 = SEGMENTS.index("T1")
    assert m.weights[t1].sum() == 0.0
    a = m.activity([50.0, 70.0])
    assert a[t1] == 0.0
    # biceps and deltoid share a row: equal weights, plain mean elsewhere
    np.testing.assert_allclose(np.delete(a, t1), 60.0)


def test_unknown_muscles_have_zero_weight():
    m = SegmentMap(["brachialis", "bicep_long", "brachioradialis"])
    assert m.muscles_without_row == ("brachialis", "brachioradialis")
    assert m.rows == (None, "biceps", None)
    np.testing.assert_array_equal(m.weights[:, [0, 2]], 0.0)
    # rates of muscles without a row do not change the activity
    a = m.activity([1000.0, 12.0, -5.0])
    np.testing.assert_allclose(a[:4], 12.0)
    assert a[4] == 0.0
    only_unknown = SegmentMap(["brachialis"])
    np.testing.assert_array_equal(only_unknown.activity([33.0]), np.zeros(5))


def test_heads_each_carry_the_full_row():
    m = SegmentMap(["tricep_long", "tricep_lateral", "tricep_medial", "bicep_long"])
    for j in range(3):
        np.testing.assert_array_equal(m.weights[:, j], [TRICEPS[s] for s in SEGMENTS])
    # C5: (0.0054 * (1 + 2 + 3) + 0.2016 * 4) / (3 * 0.0054 + 0.2016)
    a = m.activity([1.0, 2.0, 3.0, 4.0])
    assert a[0] == pytest.approx((0.0054 * 6 + 0.2016 * 4) / (3 * 0.0054 + 0.2016), rel=1e-12)


def test_other_segments_selection():
    m = SegmentMap(["triceps", "ext_carpi_radialis"], segments=("C4", "T2"))
    np.testing.assert_array_equal(m.weights, [[0.0, 0.0042], [0.0033, 0.0]])
    np.testing.assert_allclose(m.activity([5.0, 7.0]), [7.0, 5.0])
    with pytest.raises(ValueError, match="unknown segments"):
        SegmentMap(["biceps"], segments=("C3", "C5"))


def test_errors():
    with pytest.raises(ValueError, match="empty"):
        SegmentMap([])
    with pytest.raises(TypeError):
        SegmentMap("biceps")
    m = SegmentMap(["biceps", "triceps"])
    with pytest.raises(ValueError, match=r"shape \(2,\) or \(n_times, 2\).*got shape \(3,\)"):
        m.activity([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"got shape \(4, 3\)"):
        m.activity(np.ones((4, 3)))
    with pytest.raises(ValueError, match=r"got shape \(2, 2, 2\)"):
        m.activity(np.ones((2, 2, 2)))
    with pytest.raises(ValueError, match="NaN"):
        m.activity([1.0, np.nan])

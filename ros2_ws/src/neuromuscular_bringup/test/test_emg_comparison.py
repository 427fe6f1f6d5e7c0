"""emg_comparison: P 2.22's peak cross-correlation and lag, the Savitzky–Golay window, the
normalization, the EMG envelope and the channel → muscle mapping, on synthetic signals with
known answers (tolerances stated per test)."""
from __future__ import annotations

import numpy as np
import pytest

from neuromuscular_bringup import emg_comparison as ec

DT = 0.01  # the kinematic base of the seed: 100 Hz


def burst(t: np.ndarray, centre: float, width: float = 0.08) -> np.ndarray:
    """A smooth non-negative activation burst (Gaussian), peak 1 at ``centre``."""
    return np.exp(-0.5 * ((t - centre) / width) ** 2)


@pytest.mark.parametrize("shift_s", [0.0, 0.03, 0.07, -0.05, 0.10])
def test_a_shifted_copy_gives_peak_1_at_its_shift(shift_s: float) -> None:
    """a(t) = EMG(t − s): a(t + s) = EMG(t) so the peak is 1 (to 1e-12) at Δt = s (exact, to
    the sample: s is a whole number of samples)."""
    t = np.arange(0.0, 2.0, DT)
    emg = burst(t, 0.8) + 0.4 * burst(t, 1.3, 0.05)
    a = burst(t - shift_s, 0.8) + 0.4 * burst(t - shift_s, 1.3, 0.05)
    peak, lag = ec.peak_cross_correlation(emg, a, DT)
    assert peak == pytest.approx(1.0, abs=1e-12)
    assert lag == pytest.approx(shift_s, abs=1e-12)
    c_peak, c_lag = ec.peak_cross_correlation(emg, a, DT, centred=True)
    assert c_peak == pytest.approx(1.0, abs=1e-9) and c_lag == pytest.approx(shift_s, abs=1e-12)


def test_a_shift_beyond_the_window_is_not_found() -> None:
    """A 0.2 s delay lies outside |Δt| ≤ 0.1 s: the best lag is the window's edge (0.10 s)
    and the peak is well below 1 (< 0.9 for bursts of σ = 0.05 s)."""
    t = np.arange(0.0, 2.0, DT)
    emg, a = burst(t, 0.8, 0.05), burst(t, 1.0, 0.05)
    xc = ec.cross_correlation(emg, a, DT)
    assert xc.lag_s == pytest.approx(0.10, abs=1e-12)
    assert xc.peak < 0.9
    assert xc.lags_s.min() == pytest.approx(-0.10) and xc.lags_s.max() == pytest.approx(0.10)
    assert xc.lags_s.size == 21


def test_the_lag_sign_says_the_activation_is_later() -> None:
    """Δt > 0 when the activation peaks after the EMG (P 2.22: a(t + Δt) matches EMG(t))."""
    t = np.arange(0.0, 1.5, DT)
    assert ec.peak_cross_correlation(burst(t, 0.6), burst(t, 0.64), DT)[1] == pytest.approx(0.04)
    assert ec.peak_cross_correlation(burst(t, 0.64), burst(t, 0.6), DT)[1] == pytest.approx(-0.04)


def test_scaling_and_an_unrelated_signal() -> None:
    """The normalized correlation ignores amplitude (peak 1 for 5 × the copy, to 1e-12); two
    bursts 0.5 s apart correlate less than 0.05 (centred: below 0.1) within ±0.1 s."""
    t = np.arange(0.0, 2.0, DT)
    assert ec.peak_cross_correlation(burst(t, 1.0), 5 * burst(t, 1.0), DT)[0] == pytest.approx(1.0)
    assert ec.peak_cross_correlation(burst(t, 0.5, 0.05), burst(t, 1.0, 0.05), DT)[0] < 0.05
    assert ec.peak_cross_correlation(burst(t, 0.5, 0.05), burst(t, 1.0, 0.05), DT,
                                     centred=True)[0] < 0.1


def test_sg_window_is_0_1_s() -> None:
    """P 2.2: 0.1 s at 100 Hz is 11 points; 101 at 1 kHz; an even count is made odd."""
    assert ec.sg_window_points(0.01) == 11
    assert ec.sg_window_points(0.001) == 101
    assert ec.sg_window_points(0.02) == 7      # round(5) + 1 = 6 -> 7
    assert ec.sg_window_points(0.01, 0.05) == 7


def test_sg_filter_keeps_a_quadratic_and_flattens_a_spike() -> None:
    """Order 2: a quadratic passes unchanged (to 1e-10, edges included: mode 'interp'); a
    one-sample numerical spike of 1 at 1 kHz shrinks to the 101-point fit's centre weight
    (0.0223 < 0.025), the spike the seed filters out."""
    t = np.arange(0.0, 1.0, 0.001)
    quad = 0.2 + 0.5 * t - 0.3 * t**2
    np.testing.assert_allclose(ec.savgol_activation(t, quad), quad, atol=1e-10)
    spike = np.zeros_like(t)
    spike[500] = 1.0
    assert np.abs(ec.savgol_activation(t, spike)).max() < 0.025
    two = np.column_stack([quad, spike])
    assert ec.savgol_activation(t, two).shape == (t.size, 2)
    # the window's length decides: a 0.1 s window at 100 Hz (11 points) keeps more of it
    t100 = np.arange(0.0, 1.0, 0.01)
    s100 = np.zeros_like(t100)
    s100[50] = 1.0
    assert 0.1 < ec.savgol_activation(t100, s100)[50] < 0.3   # 11-point order-2 centre 0.207


def test_sg_filter_refuses_too_short_or_irregular_signals() -> None:
    with pytest.raises(ec.EmgError, match="shorter than the Savitzky"):
        ec.savgol_activation(np.arange(5) * 0.01, np.ones(5))
    with pytest.raises(ec.EmgError, match="not uniform"):
        ec.savgol_activation(np.array([0.0, 0.01, 0.03, 0.04]), np.ones(4))


def test_normalize_divides_by_the_peak() -> None:
    x = np.column_stack([[0.0, 2.0, 4.0], [1.0, 0.5, 0.25]])
    np.testing.assert_allclose(ec.normalize(x), [[0.0, 1.0], [0.5, 0.5], [1.0, 0.25]])
    assert ec.normalize(np.array([0.1, 0.3])).max() == 1.0
    with pytest.raises(ec.EmgError, match="column.*1.*no positive"):
        ec.normalize(np.column_stack([[1.0, 2.0], [0.0, 0.0]]), "EMG")


def test_envelope_follows_the_modulation_of_noise() -> None:
    """2 kHz white noise amplitude-modulated by a 0.6 s burst: the 10-20 Hz envelope,
    normalized, correlates with the modulation at > 0.95 with |lag| ≤ 10 ms (zero-phase
    filters do not delay it); it is ≥ 0 and has no DC offset at rest (< 5 % of its peak)."""
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 3.0, 0.0005)
    modulation = 0.05 + burst(t, 1.5, 0.15)
    raw = modulation * rng.standard_normal(t.size) + 0.3      # + a DC offset the high-pass removes
    env = ec.emg_envelope(t, raw)
    assert env.shape == t.shape and env.min() >= 0.0
    base = np.arange(0.0, 3.0, DT)
    e = ec.normalize(ec.resample_onto(t, env, base))
    m = ec.normalize(ec.resample_onto(t, modulation, base))
    peak, lag = ec.peak_cross_correlation(e, m, DT)
    assert peak > 0.95 and abs(lag) <= 0.01
    assert e[(base > 0.2) & (base < 0.6)].mean() < 0.1


def test_envelope_refuses_a_low_pass_above_nyquist() -> None:
    with pytest.raises(ec.EmgError, match="Nyquist"):
        ec.emg_envelope(np.arange(100) * 0.05, np.ones(100))   # 20 Hz sampling, nyquist 10


def test_the_shipped_mapping_names_the_recording_s_channels() -> None:
    """config/emg_muscles.yaml: every EMG label of data/vicon-pyomeca (its README) has an
    entry; biceps → both heads, F_max-weighted; trapezius and serratus are not modelled."""
    mapping = ec.load_emg_mapping()
    for label in ("Delt_ant.EMG1", "Delt_med.EMG2", "Delt_post.EMG3", "Biceps.EMG4",
                  "Triceps.EMG5", "Pec.IM EMG12", "Infra.EMG10", "Subscap.EMG11", "Supra.EMG9",
                  "Gd_dors.IM EMG13", "Trap_sup.EMG6", "Trap_inf.EMG7", "Gd_dent.EMG8"):
        assert ec.channel_key(label) in mapping, label
    biceps = mapping["biceps"]
    assert {"bicep_lh", "bicep_sh"} <= set(biceps.muscles)
    assert biceps.combine == "max_force_weighted"
    assert mapping["delt_ant"].muscles == ("deltoid_ant",)
    assert mapping["trap_sup"].muscles == ()


def test_combined_activation_rules() -> None:
    a = np.array([[0.2, 0.6, 1.0], [0.4, 0.0, 0.0]])
    names = ("bicep_lh", "bicep_sh", "triceps")
    f = np.array([129.0, 39.0, 100.0])                     # P Table 2.5 F_max of the heads
    w = ec.combined_activation(a, names, ("bicep_lh", "bicep_sh"), "max_force_weighted", f)
    np.testing.assert_allclose(w, [(129 * 0.2 + 39 * 0.6) / 168, 129 * 0.4 / 168])
    np.testing.assert_allclose(ec.combined_activation(a, names, ("bicep_lh", "bicep_sh"), "mean"),
                               [0.4, 0.2])
    np.testing.assert_allclose(ec.combined_activation(a, names, ("bicep_lh", "bicep_sh"), "max"),
                               [0.6, 0.4])
    with pytest.raises(ec.EmgError, match="not among"):
        ec.combined_activation(a, names, ("deltoid_ant",), "mean")


def test_bad_mapping_file_names_the_file_and_channel(tmp_path) -> None:
    bad = tmp_path / "m.yaml"
    bad.write_text("channels:\n  Biceps: {muscles: [bicep_lh], combine: median}\n")
    with pytest.raises(ec.EmgError, match=r"m\.yaml.*Biceps.*median"):
        ec.load_emg_mapping(bad)


def test_compare_emg_recovers_a_known_delay_from_raw_emg() -> None:
    """The whole chain: raw 2 kHz EMG whose envelope is a burst at 0.8 s; 1 kHz activations
    of two biceps heads bursting 40 ms later (plus a 1-sample numerical spike the SG filter
    removes); 100 Hz kinematic base. The biceps channel is compared with the heads' F_max-
    weighted activation: lag 0.04 ± 0.01 s, peak > 0.95; the unmapped channel is left out."""
    rng = np.random.default_rng(3)
    te = np.arange(0.0, 2.0, 0.0005)
    raw = np.column_stack([(0.05 + burst(te, 0.8, 0.1)) * rng.standard_normal(te.size),
                           rng.standard_normal(te.size)])
    ta = np.arange(0.0, 2.0, 0.001)
    a = np.column_stack([0.01 + 0.5 * burst(ta, 0.84, 0.1), 0.01 + 0.3 * burst(ta, 0.84, 0.1)])
    a[900, 0] += 0.5
    base = np.arange(0.0, 2.0, DT)
    out = ec.compare_emg(te, raw, ("Biceps.EMG4", "Trap_sup.EMG6"), ta, a,
                         ("bicep_lh", "bicep_sh"), base, ec.load_emg_mapping(),
                         max_forces=np.array([129.0, 39.0]))
    assert [c.channel for c in out] == ["Biceps.EMG4"]
    c = out[0]
    assert c.muscles == ("bicep_lh", "bicep_sh")
    assert c.lag_s == pytest.approx(0.04, abs=0.01)
    assert c.peak > 0.95
    assert c.times_s[0] >= 0.05 - 1e-9                      # the seed's initial 0.05 s cut
    assert c.emg.max() == pytest.approx(1.0) and c.activation.max() == pytest.approx(1.0)
    assert set(c.as_dict()) >= {"peak", "lag_s", "centred_peak", "centred_lag_s", "muscles"}


def test_a_channel_named_after_a_model_muscle_is_compared_with_it() -> None:
    """``nmloop import`` names the EMG channels its mapping lists after the model's MTUs
    (bags/mocap/pyomeca-arm: ``bicep_lh``, …): such a channel, absent from the label mapping,
    is compared with that one muscle; a name that is neither a label nor a muscle is left out."""
    rng = np.random.default_rng(4)
    te = np.arange(0.0, 2.0, 0.0005)
    raw = np.column_stack([(0.05 + burst(te, 0.8, 0.1)) * rng.standard_normal(te.size),
                           rng.standard_normal(te.size)])
    ta = np.arange(0.0, 2.0, 0.001)
    a = np.column_stack([0.01 + 0.5 * burst(ta, 0.83, 0.1), 0.01 + 0.3 * burst(ta, 1.5, 0.1)])
    out = ec.compare_emg(te, raw, ("bicep_lh", "not_a_muscle"), ta, a, ("bicep_lh", "bicep_sh"),
                         np.arange(0.0, 2.0, DT), ec.load_emg_mapping(),
                         max_forces=np.array([129.0, 39.0]))
    assert [(c.channel, c.muscles) for c in out] == [("bicep_lh", ("bicep_lh",))]
    assert out[0].lag_s == pytest.approx(0.03, abs=0.01) and out[0].peak > 0.95

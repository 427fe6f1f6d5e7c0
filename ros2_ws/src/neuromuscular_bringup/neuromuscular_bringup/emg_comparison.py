"""EMG against predicted activation: the comparison of P 2.2 and P 2.2 (ROS-free).

The steps, as the seed did them (P 2.2, "EMG Data", "Custom signal processing",
"Comparison"), on plain arrays (times in s, shapes (T,) or (T, n), one column per channel or
muscle):

1. EMG envelope (:func:`emg_envelope`): high-pass at 10 Hz, full-wave rectify, low-pass at
   20 Hz — the seed's cut-offs ("EMGs were then high-pass filtered at 10 Hz, rectified, and
   low-pass filtered at 20 Hz"). The filters are 4th-order Butterworth run forward and
   backward (zero phase, so the envelope is not delayed and the lag measured below is the
   model's, not the filter's; the forward-backward pass squares the magnitude response:
   −6 dB at the cut-offs). The 10 Hz high-pass removes motion artefact and electrode drift;
   the 20 Hz low-pass leaves the envelope's band (the activation dynamics of P 2.3-2.4 pass
   little above ≈ 10 Hz). Rectification ringing below 0 is clipped at 0.
2. Activations (:func:`savgol_activation`): Savitzky–Golay filter, window 0.1 s, order 2
   (P 2.2; the seed: "window length .1s, i.e. 11 points at 100 Hz"): the window is
   ``round(0.1 s / dt) + 1`` samples, made odd (11 at 100 Hz, 101 at 1 kHz).
3. Both resampled on the kinematic time base (:func:`resample_onto`, linear, held outside
   the samples as :mod:`neuromuscular_bringup.resample` does); the seed filtered first, then
   resampled ("the muscle activations are eventually resampled on the recorded kinematics time
   points ... But before, the activations are filtered").
4. Normalized (:func:`normalize`): each signal divided by its peak over the compared span,
   so both lie in [0, 1] (the seed normalizes both, "the EMG amplitude cannot be taken into
   account"; it does not say how: peak normalization is the common choice and keeps the tonic
   level, which eq. 2.22 weighs).
5. Peak cross-correlation (:func:`peak_cross_correlation`, P 2.22):
   max over |Δt| ≤ 0.10 s of ∫ EMG(t) a(t + Δt) dt, normalized so that a copy of a signal gives
   1: at each lag the integral runs over the span where both signals are recorded and is
   divided by the L2 norms of the two signals over that same span (Cauchy–Schwarz: ≤ 1, = 1
   for proportional signals). Lag convention: Δt > 0 means the predicted activation comes
   *later* than the EMG (a(t + Δt) matches EMG(t)) — the seed's "the predicted muscle activity
   a is allowed to be delayed to match with the measured muscle response"; the electromechanical
   delay (25-100 ms in humans) makes Δt > 0 the expected sign. Both signs are searched.
   With ``centred=True`` the means over the span are removed first (a Pearson correlation):
   eq. 2.22 as written is not centred, and two positive envelopes always correlate well under
   it, so the report gives both.

An EMG channel maps to one or more model muscles (:func:`load_emg_mapping`, the YAML file
``config/emg_muscles.yaml`` of this package): a channel recorded over several heads or
parts (biceps → bicep_lh + bicep_sh) is compared with their combined activation
(:func:`combined_activation`), by default weighted by each part's F_max — the electrode sees
the motor units of the whole muscle, and F_max (∝ PCSA, P 2.11) measures how much of the
muscle each part is.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Optional, Sequence, Union

import numpy as np
import yaml

SEED_HIGHPASS_HZ = 10.0    #: P 2.2 "EMG Data": high-pass at 10 Hz before rectification
SEED_LOWPASS_HZ = 20.0     #: P 2.2 "EMG Data": low-pass at 20 Hz after rectification
FILTER_ORDER = 4           #: Butterworth order of each pass (chosen; forward-backward)
SG_WINDOW_S = 0.1          #: P 2.2 / P 2.2: Savitzky–Golay window, s
SG_ORDER = 2               #: P 2.2 / P 2.2: Savitzky–Golay polynomial order
MAX_LAG_S = 0.10           #: P 2.2 / P 2.22: |Δt| ≤ 0.10 s
SKIP_INITIAL_S = 0.05      #: P 2.2 Fig 2.17: "a starting time window of 0.05 s is cut"
COMBINE_RULES = ("max_force_weighted", "mean", "max")
UNIFORM_TOLERANCE = 1e-3   #: a time base is uniform if every step is within 0.1 % of the median


class EmgError(ValueError):
    """Signals that cannot be compared as asked; the message names the channel/file."""


# ----------------------------------------------------------------------------- signals

def sample_interval(times_s: np.ndarray, what: str = "signal") -> float:
    """The sampling interval (s) of a uniform time base (T,) (EmgError otherwise)."""
    t = np.asarray(times_s, dtype=np.float64)
    if t.ndim != 1 or t.size < 2:
        raise EmgError(f"{what}: needs at least 2 samples, got {t.size}")
    steps = np.diff(t)
    dt = float(np.median(steps))
    if dt <= 0.0 or np.any(np.abs(steps - dt) > UNIFORM_TOLERANCE * dt):
        raise EmgError(f"{what}: the time base is not uniform (steps {steps.min():.6g} to "
                       f"{steps.max():.6g} s); resample it first")
    return dt


def _columns(values: np.ndarray) -> tuple[np.ndarray, bool]:
    """(T, n) float64 view of (T,) or (T, n) values and whether the input was 1-D."""
    v = np.asarray(values, dtype=np.float64)
    return (v[:, None], True) if v.ndim == 1 else (v, False)


def emg_envelope(times_s: np.ndarray, emg: np.ndarray, highpass_hz: float = SEED_HIGHPASS_HZ,
                 lowpass_hz: float = SEED_LOWPASS_HZ, order: int = FILTER_ORDER) -> np.ndarray:
    """The linear envelope of raw EMG (module docstring, step 1; P 2.2 "EMG Data").

    Args:
        times_s: (T,) uniform sample times, s (e.g. 2 kHz analog samples).
        emg: (T,) or (T, n) raw EMG, any unit (V); NaN is not allowed.
        highpass_hz: high-pass cut-off before rectification (≤ 0: none), Hz.
        lowpass_hz: low-pass cut-off of the rectified signal, Hz.
        order: Butterworth order of each (forward, backward) pass.

    Returns:
        The envelope, same shape as ``emg``, ≥ 0, in the unit of ``emg``.
    """
    dt = sample_interval(times_s, "EMG")
    nyquist = 0.5 / dt
    if not 0.0 < lowpass_hz < nyquist:
        raise EmgError(f"EMG low-pass {lowpass_hz} Hz must be in (0, {nyquist:g}) Hz "
                       f"(the Nyquist frequency of {1 / dt:g} Hz sampling)")
    if highpass_hz >= lowpass_hz:
        raise EmgError(f"EMG high-pass {highpass_hz} Hz must be below the low-pass {lowpass_hz} Hz")
    from scipy import signal
    x, flat = _columns(emg)
    if not np.all(np.isfinite(x)):
        raise EmgError("EMG holds non-finite samples (gaps): fill or cut them first")
    try:
        if highpass_hz > 0.0:
            sos = signal.butter(order, highpass_hz, "highpass", fs=1.0 / dt, output="sos")
            x = signal.sosfiltfilt(sos, x, axis=0)
        sos = signal.butter(order, lowpass_hz, "lowpass", fs=1.0 / dt, output="sos")
        envelope = np.clip(signal.sosfiltfilt(sos, np.abs(x), axis=0), 0.0, None)
    except ValueError as exc:   # too short for the filters' padding
        raise EmgError(f"EMG of {x.shape[0]} samples is too short to filter: {exc}") from None
    return envelope[:, 0] if flat else envelope


def sg_window_points(dt: float, window_s: float = SG_WINDOW_S) -> int:
    """Samples of a Savitzky–Golay window of ``window_s`` at step ``dt``: round(window/dt) + 1,
    made odd (P 2.2: 0.1 s at 100 Hz = 11 points)."""
    n = int(round(window_s / dt)) + 1
    return n if n % 2 else n + 1


def savgol_activation(times_s: np.ndarray, activation: np.ndarray,
                      window_s: float = SG_WINDOW_S, order: int = SG_ORDER) -> np.ndarray:
    """Savitzky–Golay filtered activations (P 2.2; P 2.2 "Custom signal processing").

    Args:
        times_s: (T,) uniform sample times, s.
        activation: (T,) or (T, m) activations (-).
        window_s: window length, s (0.1); order: polynomial order (2).

    Returns:
        The filtered activations, same shape (scipy ``savgol_filter``, ``mode='interp'``: the
        polynomial fitted to the first/last window gives the edge values).
    """
    dt = sample_interval(times_s, "activation")
    points = sg_window_points(dt, window_s)
    a, flat = _columns(activation)
    if points > a.shape[0]:
        raise EmgError(f"activation of {a.shape[0]} samples is shorter than the "
                       f"Savitzky–Golay window of {points} samples ({window_s} s)")
    if order >= points:
        raise EmgError(f"Savitzky–Golay order {order} must be below the window of {points} samples")
    from scipy import signal
    filtered = signal.savgol_filter(a, points, order, axis=0, mode="interp")
    return filtered[:, 0] if flat else filtered


def resample_onto(times_s: np.ndarray, values: np.ndarray, query_s: np.ndarray) -> np.ndarray:
    """Linear interpolation of (T,) or (T, n) samples at ``query_s`` (K,), held outside."""
    v, flat = _columns(values)
    t = np.asarray(times_s, dtype=np.float64)
    out = np.column_stack([np.interp(query_s, t, v[:, j]) for j in range(v.shape[1])])
    return out[:, 0] if flat else out


def normalize(values: np.ndarray, what: str = "signal") -> np.ndarray:
    """Each column divided by its peak (max) value: in [0, 1] for a non-negative signal.

    Raises:
        EmgError: a column whose peak is not positive (nothing to normalize), naming it.
    """
    v, flat = _columns(values)
    peak = v.max(axis=0)
    if np.any(~(peak > 0.0)):
        raise EmgError(f"{what}: column(s) {np.flatnonzero(~(peak > 0.0)).tolist()} have no "
                       "positive value to normalize by")
    out = v / peak
    return out[:, 0] if flat else out


@dataclass(frozen=True)
class CrossCorrelation:
    """P 2.22 over the searched lags: ``peak`` at ``lag_s`` (> 0: the activation is later);
    ``lags_s`` (L,) and ``values`` (L,) the whole normalized cross-correlation."""

    peak: float
    lag_s: float
    lags_s: np.ndarray
    values: np.ndarray


def cross_correlation(emg: np.ndarray, activation: np.ndarray, dt: float,
                      max_lag_s: float = MAX_LAG_S, centred: bool = False) -> CrossCorrelation:
    """P 2.22, normalized: r(Δt) = ∫ EMG(t) a(t+Δt) dt / (‖EMG‖ ‖a‖) over the overlap, for
    Δt = k dt, |Δt| ≤ ``max_lag_s``; the peak and its lag (ties: the smallest |Δt|).

    Args:
        emg, activation: (T,) on the same uniform time base of step ``dt`` (s).
        max_lag_s: the largest |Δt| searched, s (0.10).
        centred: remove each signal's mean over the overlap first (Pearson).
    """
    e = np.asarray(emg, dtype=np.float64)
    a = np.asarray(activation, dtype=np.float64)
    if e.ndim != 1 or e.shape != a.shape:
        raise EmgError(f"EMG {e.shape} and activation {a.shape} must be 1-D of one length")
    n = e.size
    k_max = min(int(np.floor(max_lag_s / dt + 1e-9)), n - 2)
    if k_max < 0:
        raise EmgError(f"{n} samples are too few to correlate")
    lags = np.arange(-k_max, k_max + 1)
    values = np.empty(lags.size)
    for i, k in enumerate(lags):
        x, y = (e[:n - k], a[k:]) if k >= 0 else (e[-k:], a[:n + k])
        if centred:
            x, y = x - x.mean(), y - y.mean()
        norm = float(np.sqrt(np.dot(x, x) * np.dot(y, y)))
        values[i] = np.dot(x, y) / norm if norm > 0.0 else 0.0
    best = values.max()
    candidates = np.flatnonzero(values >= best - 1e-12)
    j = int(candidates[np.argmin(np.abs(lags[candidates]))])
    return CrossCorrelation(float(values[j]), float(lags[j] * dt), lags * dt, values)


def peak_cross_correlation(emg: np.ndarray, activation: np.ndarray, dt: float,
                           max_lag_s: float = MAX_LAG_S, centred: bool = False) -> tuple[float, float]:
    """(peak, lag s) of :func:`cross_correlation` (P 2.22)."""
    xc = cross_correlation(emg, activation, dt, max_lag_s, centred)
    return xc.peak, xc.lag_s


# ----------------------------------------------------------------------------- mapping

@dataclass(frozen=True)
class ChannelMapping:
    """An EMG channel (by its label's key, :func:`channel_key`) and the model muscles it
    records, combined by ``combine`` (one of :data:`COMBINE_RULES`); no muscles: not modelled."""

    channel: str
    muscles: tuple[str, ...]
    combine: str = "max_force_weighted"
    note: str = ""


def channel_key(label: str) -> str:
    """The mapping key of a channel label: the part before the first '.', stripped, lower
    case (the C3D's ``Biceps.EMG4`` and ``Pec.IM EMG12`` → ``biceps``, ``pec``)."""
    return label.split(".", 1)[0].strip().lower()


def default_mapping_file() -> Path:
    """``config/emg_muscles.yaml`` of this package (installed share/ copy, else the source)."""
    from .environment import package_config

    return package_config("neuromuscular_bringup", "emg_muscles.yaml")


def load_emg_mapping(path: Optional[Union[str, Path]] = None) -> dict[str, ChannelMapping]:
    """The EMG channel → muscles mapping (YAML: ``channels: {label: {muscles: [...],
    combine: rule, note: text}}``), keyed by :func:`channel_key`.

    Raises:
        EmgError: a malformed file, naming it and the channel.
    """
    path = Path(path) if path is not None else default_mapping_file()
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise EmgError(f"{path}: cannot read the EMG mapping: {exc}") from None
    channels = (data or {}).get("channels")
    if not isinstance(channels, dict):
        raise EmgError(f"{path}: needs a 'channels' mapping of channel label → muscles")
    out = {}
    for label, entry in channels.items():
        entry = entry or {}
        muscles = entry.get("muscles") or []
        combine = entry.get("combine", "max_force_weighted")
        if not isinstance(muscles, list) or not all(isinstance(m, str) for m in muscles):
            raise EmgError(f"{path}: channel {label!r}: 'muscles' must be a list of names")
        if combine not in COMBINE_RULES:
            raise EmgError(f"{path}: channel {label!r}: combine {combine!r} is not one of "
                           f"{list(COMBINE_RULES)}")
        out[channel_key(str(label))] = ChannelMapping(str(label), tuple(muscles), combine,
                                                      str(entry.get("note", "")))
    return out


def combined_activation(activation: np.ndarray, muscles: Sequence[str], chosen: Sequence[str],
                        rule: str = "max_force_weighted",
                        max_forces: Optional[np.ndarray] = None) -> np.ndarray:
    """The activation (T,) an electrode over the ``chosen`` muscles sees.

    Args:
        activation: (T, m) activations of ``muscles`` (m names).
        chosen: the muscles combined (a subset of ``muscles``).
        rule: ``max_force_weighted`` Σ F_max,i a_i / Σ F_max,i (needs ``max_forces`` (m,) N),
            ``mean`` the plain mean, ``max`` the largest at each sample.
    """
    missing = [c for c in chosen if c not in muscles]
    if missing or not chosen:
        raise EmgError(f"muscles {missing or list(chosen)} are not among {list(muscles)}")
    idx = [list(muscles).index(c) for c in chosen]
    a = np.asarray(activation, dtype=np.float64)[:, idx]
    if rule == "mean":
        return a.mean(axis=1)
    if rule == "max":
        return a.max(axis=1)
    if rule != "max_force_weighted":
        raise EmgError(f"combine rule {rule!r} is not one of {list(COMBINE_RULES)}")
    if max_forces is None:
        raise EmgError("combine rule max_force_weighted needs the muscles' F_max")
    w = np.asarray(max_forces, dtype=np.float64)[idx]
    return a @ w / w.sum()


# ----------------------------------------------------------------------------- comparison

@dataclass(frozen=True)
class EmgComparison:
    """One EMG channel against its muscles' predicted activation on the kinematic time base.

    ``emg`` and ``activation`` (K,) are the normalized signals at ``times_s`` (K,), s;
    ``peak``/``lag_s`` P 2.22 (normalized, not centred), ``centred_peak``/``centred_lag_s``
    the Pearson variant (lag > 0: the activation is later than the EMG)."""

    channel: str
    muscles: tuple[str, ...]
    combine: str
    times_s: np.ndarray
    emg: np.ndarray
    activation: np.ndarray
    peak: float
    lag_s: float
    centred_peak: float
    centred_lag_s: float
    max_lag_s: float

    def as_dict(self) -> dict:
        """The summary.json entry of the channel."""
        return {"muscles": list(self.muscles), "combine": self.combine, "peak": self.peak,
                "lag_s": self.lag_s, "centred_peak": self.centred_peak,
                "centred_lag_s": self.centred_lag_s, "max_lag_s": self.max_lag_s,
                "samples": int(self.times_s.size)}


def compare_emg(emg_times_s: np.ndarray, emg: np.ndarray, channels: Sequence[str],
                activation_times_s: np.ndarray, activation: np.ndarray,
                muscles: Sequence[str], base_times_s: np.ndarray,
                mapping: Mapping[str, ChannelMapping],
                max_forces: Optional[np.ndarray] = None, envelope: bool = True,
                highpass_hz: float = SEED_HIGHPASS_HZ, lowpass_hz: float = SEED_LOWPASS_HZ,
                window_s: float = SG_WINDOW_S, max_lag_s: float = MAX_LAG_S,
                skip_initial_s: float = SKIP_INITIAL_S) -> list[EmgComparison]:
    """Every mapped EMG channel against its muscles (module docstring, steps 1-5).

    Args:
        emg_times_s, emg: (Te,), (Te, c) EMG samples of the ``channels`` (c labels); raw
            (``envelope=True``: :func:`emg_envelope` first) or an envelope already.
        activation_times_s, activation: (Ta,), (Ta, m) predicted activations of ``muscles``.
        base_times_s: (K,) the kinematic time base (uniform), s; the span compared is its
            part inside both recordings, after ``skip_initial_s`` from the later start.
        mapping: :func:`load_emg_mapping`; a channel it does not name but that is itself one
            of ``muscles`` (``nmloop import`` names the channels its mapping lists after the
            model's MTUs) is compared with that muscle; other channels, or whose muscles are
            not among ``muscles``, are left out.
        max_forces: (m,) F_max, N (for ``max_force_weighted``).

    Returns:
        One :class:`EmgComparison` per compared channel, in ``channels`` order.
    """
    start = max(emg_times_s[0], activation_times_s[0]) + skip_initial_s
    end = min(emg_times_s[-1], activation_times_s[-1])
    base = np.asarray(base_times_s, dtype=np.float64)
    base = base[(base >= start - 1e-9) & (base <= end + 1e-9)]
    if base.size < 3:
        raise EmgError(f"the EMG ({emg_times_s[0]:.3f}-{emg_times_s[-1]:.3f} s) and the "
                       f"activations ({activation_times_s[0]:.3f}-{activation_times_s[-1]:.3f} s) "
                       "share fewer than 3 samples of the kinematic time base")
    dt = sample_interval(base, "kinematic time base")
    env = (emg_envelope(emg_times_s, emg, highpass_hz, lowpass_hz) if envelope
           else np.asarray(emg, dtype=np.float64))
    filtered = savgol_activation(activation_times_s, activation, window_s)
    out = []
    for c, label in enumerate(channels):
        entry = mapping.get(channel_key(label))
        if entry is None and label in muscles:
            entry = ChannelMapping(label, (label,))
        chosen = tuple(m for m in (entry.muscles if entry else ()) if m in muscles)
        if not chosen:
            continue
        e = resample_onto(emg_times_s, env[:, c], base)
        a = resample_onto(activation_times_s,
                          combined_activation(filtered, muscles, chosen, entry.combine,
                                              max_forces), base)
        e = normalize(e, f"EMG channel {label}")
        a = normalize(a, f"activation of {'+'.join(chosen)}")
        peak, lag = peak_cross_correlation(e, a, dt, max_lag_s)
        c_peak, c_lag = peak_cross_correlation(e, a, dt, max_lag_s, centred=True)
        out.append(EmgComparison(label, chosen, entry.combine, base, e, a, peak, lag,
                                 c_peak, c_lag, max_lag_s))
    return out

"""PNG figures of a run (K chs. 3-5; P Fig 3.5 for the spinal maps), chosen by what its bag holds.

ROS-free: the bag is read with :mod:`neuromuscular_bringup.bag_io` (rosbags) and drawn with
matplotlib's Agg backend. :func:`write_report` writes, into ``out_dir``, every figure of
:data:`FIGURES` whose topics and key fields the bag holds, in this order:

=================== ============================================================= ==============
file                content; drawn when                                           seed figure
=================== ============================================================= ==============
angle_velocity.png  θ (rad), θ̇ (rad/s) per joint of /joint_states (always); the   K Figs 4.5,
                    reference dashed: /reference/joint_states, else               4.9c, 3.8-3.9,
                    /cns/plane_control ``reference_position``/``_velocity``       5.9, 5.16-5.19
                    (entity j = joint j)
muscle_forces.png   /muscle/state ``force`` per muscle (N)                        K 4.7, 4.10,
                                                                                  5.10, 5.20-5.24
spindle_output.png  /reflex/drive ``spindle_output`` per muscle                   K 4.6, 5.11,
                                                                                  5.22-5.23
velocity_gain.png   /cns/command ``dynamic_gain`` Bsp (s/m), when it varies       K 4.8
delayed_spindle.png ``spindle_output``, ``delayed_output``, ``amplified_output``  K 4.9a-b
                    of the muscle whose spindle fires most, and its /cns/command
                    ``delayed_gain``; when the delayed output differs from the
                    spindle output or the gain is not constant 1
spinal_map.png      /spinal/activity ``ia``/``ii``/``ib`` heat maps (imp/s)       P Fig 3.5
afferents.png       /afferents/rates ``ia``/``ii``/``ib`` per muscle (imp/s)      P 3.1-3.3
afferent_maps.png   the same as muscle × time heat maps per fibre type; when       P 3.1-3.3
                    there are more than MAX_LINES muscles
activations.png     /muscle/state ``drive`` (excitation u) and ``activation`` a   P 2.3-2.4
                    per muscle (heat maps of more than MAX_LINES); when a is not
                    the clipped u (activation dynamics)
fibre_lengths.png   l̃M = ``fibre_length`` / ``optimal_length`` per muscle with    P 2.5-2.10,
                    the 0.6-1.4 band (of more than MAX_LINES: the muscles leaving  P ch. 2
                    it labelled, the others grey, plus a heat map); when the
                    fibre length is not /muscle/kinematics ``length`` (MTUs)
reactions.png       /plant/reaction: vertical ``fy`` with its final value dotted, K 3.10-3.11
                    horizontal ``fx``, ``fz`` (N, inertial axes, y up)
torques.png         /cns/joint_torques effort per joint (N m, body axes)          K 3.12
muscle_torques.png  /muscle/joint_torques effort per joint (N m)                  K 4.1, 5.7
lyapunov.png        /cns/lyapunov ``V`` (J) and ``V_dot`` (W)                     K 3.13
constraint.png      /plant/constraint ``torque`` (N m) and the angle of the joint K 3.14-3.15
                    whose name starts the stop's entity name, in-contact spans
                    shaded; when the stop engaged (contact or torque ≠ 0)
control_inputs.png  /cns/plane_control ``bias``, ``feedback``, ``command``; α     K 5.25-5.27
                    inputs per muscle: /muscle/state ``drive``, else /cns/command
                    ``alpha_drive`` + /reflex/drive ``reflex_drive`` (panel left
                    out, with a warning, when neither is there)
muscle_lengths.png  /muscle/kinematics ``length`` (m) and its change from the     K 5.28-5.29
                    first sample (mm)
joint_loop.png      per joint (deg): q⁰ /reference/joint_states (IK), q¹         P Figs
                    /joint_states (CMC closed loop), q̃¹ /forward/joint_states or  2.19-2.21
                    the ``forward`` bag's /joint_states; for a motion-capture
                    loop's bag (:func:`.mocap_loop.is_mocap_loop`)
activations_filtered /muscle/state ``activation`` Savitzky–Golay filtered (0.1 s,  P 2.2
.png                order 2), raw faint (of many: the 8 largest + a heat map);
                    for a motion-capture loop's bag
reserve_torques.png /cns/reserve_torques against /muscle/joint_torques per joint  P 2.2, P 2.4
                    (N m), the ±0.1 × max|τ_muscle| band, the ratio in the title
emg_activation.png  per EMG'd muscle: normalized EMG envelope, SG-filtered         P Fig 2.17,
                    activation and the activation shifted by the lag; title: peak  P 2.22
                    cross-correlation and lag (:mod:`.emg_comparison`); when a
                    /mocap/emg channel maps to muscles of /muscle/state
emg_xcorr.png       the peaks (P 2.22 and centred) and lags per EMG'd muscle, the  P Fig 2.16
                    seed's 0.85 line; same condition
=================== ============================================================= ==============

``nmloop report BAG --animation`` also writes ``arm.gif`` (:mod:`.animation`).

A figure whose topic is not in the bag (not part of the scenario's graph) or lacks the
figure's key field is skipped silently; a topic that was recorded but holds no message (a
partial bag) skips its figures with a warning on stderr. A bag without /joint_states (or with
an empty one) raises :class:`~neuromuscular_bringup.bag_io.BagError`, and so does any other bag
problem (undecodable message, a chosen figure's topic lacking another field it needs).

A line panel of more than :data:`MAX_LINES` entities (the arm's 39 muscles) draws the
:data:`MAX_LINES` with the largest peak |value| (muscle lengths: the largest change) and says
so in its title. Series longer than :data:`MAX_POINTS` samples are plotted with a stride. Lines that would hide
one another (within :data:`COINCIDENT` of the panel's span at every sample, e.g. two joints of
a symmetric motion) are drawn wide and faint under the later one, labelled "(≈ …)"; when a
panel has more than :data:`LEGEND_INSIDE` lines, every panel of the figure gets its legend
outside on the right.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from neuromuscular_common import topics  # noqa: E402

from .bag_io import (ArraySeries, BagContents, BagError, BagSource, JointSeries,  # noqa: E402
                     open_bag, read_arrays, read_joint_states)
from .emg_comparison import EmgComparison, savgol_activation  # noqa: E402
from .mocap_loop import (RESERVE_LIMIT, emg_comparisons, is_mocap_loop,  # noqa: E402
                         loop_angles)

MAX_POINTS = 5000  #: longer series are plotted with a stride
DPI = 110
FIBRES = (("ia", "Ia"), ("ii", "II"), ("ib", "Ib"))
JOINT_FIELDS = ("position", "velocity", "effort")  #: the fields of a JointState topic
#: (topic, position field, velocity field) of the reference, in order of preference
REFERENCES = ((topics.REFERENCE_JOINT_STATES, "position", "velocity"),
              (topics.CNS_PLANE_CONTROL, "reference_position", "reference_velocity"))
VERTICAL = "fy"  #: the vertical field of /plant/reaction (inertial axes, y up, K 3.57)
COINCIDENT = 1e-2  #: lines closer than this fraction of the panel's span are coincident
LEGEND_INSIDE = 3  #: panels with more legend entries put every legend of the figure outside
MAX_LINES = 8  #: a per-entity panel draws at most this many lines (the largest peaks)
FIBRE_BAND = (0.6, 1.4)  #: the operating range of the normalized fibre length (P ch. 2)


class _Run:
    """The bag of one run; every topic decoded once and read one field at a time."""

    def __init__(self, bag: BagContents, forward: Optional[JointSeries] = None,
                 emg_mapping: Optional[str] = None) -> None:
        self.bag = bag
        self.forward = forward          #: q̃¹ from a second (forward-dynamics) bag, if given
        self.emg_mapping = emg_mapping  #: EMG channel → muscles file (None: the shipped one)
        self._series: dict[str, Union[ArraySeries, JointSeries]] = {}
        self._emg: Optional[list[EmgComparison]] = None

    def emg(self) -> list[EmgComparison]:
        """The EMG comparisons of the bag (:func:`.mocap_loop.emg_comparisons`), once."""
        if self._emg is None:
            self._emg = emg_comparisons(self.bag, self.emg_mapping)
        return self._emg

    def has(self, topic: str) -> bool:
        return self.bag.has_messages(topic)

    def _read(self, topic: str) -> Union[ArraySeries, JointSeries]:
        if topic not in self._series:
            joints = self.bag.msgtypes.get(topic) == topics.JOINT_STATE_TYPE
            self._series[topic] = (read_joint_states if joints else read_arrays)(self.bag, topic)
        return self._series[topic]

    def fields(self, topic: str) -> tuple[str, ...]:
        """The field names of a topic (JointState: :data:`JOINT_FIELDS`); () if it is empty."""
        if not self.has(topic):
            return ()
        series = self._read(topic)
        return JOINT_FIELDS if isinstance(series, JointSeries) else series.fields

    def field(self, topic: str, name: str,
              full: bool = False) -> tuple[np.ndarray, tuple[str, ...], np.ndarray]:
        """(times s, entities, values (T, n)) of one field of a stamped-array topic (or of
        position/velocity/effort of a JointState topic), strided unless ``full``."""
        if name not in self.fields(topic):
            raise BagError(f"{self.bag.path}: topic {topic} has no field {name!r} "
                           f"(fields: {list(self.fields(topic))})")
        series = self._read(topic)
        if isinstance(series, JointSeries):
            entities, values = series.names, getattr(series, name)
        else:
            entities, values = series.entities, series.values[:, :, series.fields.index(name)]
        s = 1 if full else _stride(len(series.times_s))
        return series.times_s[::s], entities, values[::s]


def _stride(n: int) -> int:
    return max(1, -(-n // MAX_POINTS))


def _warn(text: str) -> None:
    print(f"warning: {text}", file=sys.stderr)


# ----------------------------------------------------------------------------- drawing helpers

def _label(name: str) -> str:
    """An entity as drawn: Greek-letter joint names as symbols ("theta1" → "θ1")."""
    return name.replace("theta", "θ")


def _plot(ax: plt.Axes, t: np.ndarray, names: Sequence[str], values: np.ndarray,
          label: str = "{}", style: str = "-", entities: Optional[Sequence[str]] = None,
          colours: Optional[Sequence[str]] = None) -> list:
    """One line per entity (or per given entity) of a (T, n) field, labelled
    ``label.format(entity)``, in ``colours[i]`` if given; returns the lines."""
    lines = []
    for i, name in enumerate(names):
        if entities is None or name in entities:
            colour = {"color": colours[i]} if colours is not None and i < len(colours) else {}
            lines += ax.plot(t, values[:, i], style, label=label.format(_label(name)), **colour)
    return lines


def _setup(ax: plt.Axes, title: str, ylabel: str, xlabel: str = "time (s)",
           grid: bool = True) -> None:
    """The common axes set-up: title, labels with units, grid (legends: :func:`_save`)."""
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if grid:
        ax.grid(True, alpha=0.3)


def _largest(names: Sequence[str], values: np.ndarray, count: int = MAX_LINES) -> tuple[str, ...]:
    """The ``count`` entities of a (T, n) field with the largest peak |value|, in their order."""
    if len(names) <= count:
        return tuple(names)
    keep = set(np.argsort(-np.abs(values).max(axis=0), kind="stable")[:count])
    return tuple(n for i, n in enumerate(names) if i in keep)


def _lines(ax: plt.Axes, run: _Run, topic: str, name: str, title: str, ylabel: str,
           entities: Optional[Sequence[str]] = None, label: str = "{}") -> None:
    """A panel of one field of a topic: one line per entity (or per given entity); of more
    than :data:`MAX_LINES` entities, the :data:`MAX_LINES` with the largest peak |value|."""
    t, names, values = run.field(topic, name)
    if entities is None and len(names) > MAX_LINES:
        entities = _largest(names, values)
        title += f" [the {MAX_LINES} of {len(names)} with the largest peaks]"
    _plot(ax, t, names, values, label=label, entities=entities)
    _setup(ax, title, ylabel)


def _heat_map(fig: plt.Figure, ax: plt.Axes, t: np.ndarray, names: Sequence[str],
              values: np.ndarray, title: str, unit: str, ylabel: str, cmap: str = "viridis",
              limits: tuple[Optional[float], Optional[float]] = (None, None)) -> None:
    """Entities (rows, top to bottom in their order) × time heat map of a (T, n) field, with
    a colour bar in ``unit``; values beyond ``limits`` saturate (the bar's ends say so)."""
    half = 0.5 * (float(np.median(np.diff(t))) if len(t) > 1 else 1e-3)
    image = ax.imshow(values.T, aspect="auto", origin="upper", interpolation="nearest",
                      cmap=cmap, vmin=limits[0], vmax=limits[1],
                      extent=(t[0] - half, t[-1] + half, len(names) - 0.5, -0.5))
    ax.set_yticks(range(len(names)), [_label(n) for n in names],
                  fontsize=6 if len(names) > 2 * MAX_LINES else 8)
    extend = {(False, False): "neither", (True, False): "min", (False, True): "max",
              (True, True): "both"}[(limits[0] is not None and bool(values.min() < limits[0]),
                                     limits[1] is not None and bool(values.max() > limits[1]))]
    # the bar in an inset right of the axes: beside it even when another panel's legend
    # widens the column (constrained layout would put an ``ax=`` bar beyond that legend)
    fig.colorbar(image, cax=ax.inset_axes((1.02, 0.0, 0.025, 1.0)), label=unit, extend=extend)
    _setup(ax, title, ylabel, grid=False)


def _map_height(n: int) -> float:
    """Height (in) of a heat-map panel of ``n`` rows: readable tick labels."""
    return max(2.4, 0.6 + 0.11 * n)


def _figure(rows: int, height: float = 3.0) -> tuple[plt.Figure, np.ndarray]:
    fig, axes = plt.subplots(rows, 1, figsize=(8, 0.6 + height * rows), squeeze=False,
                             constrained_layout=True)
    return fig, axes[:, 0]


def _shade(ax: plt.Axes, t: np.ndarray, mask: np.ndarray, label: Optional[str] = None) -> None:
    """Shade the spans where ``mask`` is true (a span ends at the next sample)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    for i, (start, stop) in enumerate(zip(edges[::2], edges[1::2])):
        end = t[min(stop, len(t) - 1)]
        ax.axvspan(t[start], end, color="tab:orange", alpha=0.15, lw=0,
                   label=label if i == 0 else None)


def _mark_coincident(ax: plt.Axes) -> None:
    """Make lines hidden under an earlier one visible: the earlier is drawn wide and faint, the
    later is labelled "(≈ earlier)". Coincident = same style and, at every sample, within
    :data:`COINCIDENT` of the axis' data span (a line's width on a panel of this size)."""
    lines = [line for line in ax.get_lines() if not line.get_label().startswith("_")]
    ys = [np.asarray(line.get_ydata(), dtype=float) for line in lines]
    span = max((float(np.ptp(y)) for y in ys if y.size), default=0.0)
    for i, line in enumerate(lines):
        for j in range(i):
            if (ys[j].shape == ys[i].shape and lines[j].get_linestyle() == line.get_linestyle()
                    and np.allclose(ys[i], ys[j], rtol=0.0, atol=COINCIDENT * span + 1e-12)):
                lines[j].set(linewidth=4.0, alpha=0.45)
                line.set_label(f"{line.get_label()} (≈ {lines[j].get_label().split(' (≈')[0]})")
                break


def _save(fig: plt.Figure, out_dir: Path, name: str) -> Path:
    """Reveal coincident lines, draw the legends (outside on the right, for every panel, when
    one has more than :data:`LEGEND_INSIDE` entries, so that panels stay aligned, the figure
    widened to keep the plot width) and write ``out_dir/name``."""
    axes = [ax for ax in fig.axes if ax.get_legend_handles_labels()[0]]
    outside = any(len(ax.get_legend_handles_labels()[0]) > LEGEND_INSIDE for ax in axes)
    if outside:
        fig.set_size_inches(fig.get_figwidth() + 2.4, fig.get_figheight())
    for ax in axes:
        _mark_coincident(ax)
        place = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0)) if outside else dict(loc="best")
        ax.legend(fontsize=8, **place)
    path = out_dir / name
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------- figures

@dataclass(frozen=True)
class Figure:
    """One figure of the report: its file, its drawing, the (topic, key field) it is chosen by
    (field None: the topic alone) and an optional condition on the data."""

    file: str
    draw: Callable[[_Run], plt.Figure]
    needs: tuple[tuple[str, Optional[str]], ...]
    when: Optional[Callable[[_Run], bool]] = None


def field_figure(file: str, topic: str, field: str, title: str, ylabel: str,
                 label: str = "{}") -> Figure:
    """The one-panel figure of one field of one topic, one line per entity, chosen by it."""
    def draw(run: _Run) -> plt.Figure:
        fig, (ax,) = _figure(1, 3.6)
        _lines(ax, run, topic, field, title, ylabel, label=label)
        return fig

    return Figure(file, draw, ((topic, field),))


def _reference(run: _Run) -> Optional[tuple[str, str, str]]:
    """The first of :data:`REFERENCES` the bag holds; warns if only empty ones were recorded."""
    empty = []
    for topic, position, velocity in REFERENCES:
        if position in run.fields(topic):
            return topic, position, velocity
        if topic in run.bag.msgtypes and not run.has(topic):
            empty.append(topic)
    if empty:
        _warn(f"{run.bag.path}: no messages on {', '.join(empty)}; angle_velocity.png drawn "
              "without the reference")
    return None


def _angle_velocity(run: _Run) -> plt.Figure:
    fig, axes = _figure(2)
    reference = _reference(run)
    panels = ((JOINT_FIELDS[0], "Joint angles θ", "K Figs 4.5, 4.9c, 3.8, 5.9, 5.16-5.18",
               "θ (rad)"),
              (JOINT_FIELDS[1], "Joint velocities θ̇", "K Figs 4.5, 4.9c, 3.9, 5.19",
               "θ̇ (rad/s)"))
    for i, (ax, (name, title, seed, unit)) in enumerate(zip(axes, panels)):
        _, joints, _ = series = run.field(topics.JOINT_STATES, name)
        lines = _plot(ax, *series)
        if reference is not None:
            t, _, values = run.field(reference[0], reference[1 + i])
            n = min(len(joints), values.shape[1])
            _plot(ax, t, joints[:n], values, "{} reference", "--",
                  colours=[line.get_color() for line in lines])
            title += ", reference dashed"
        _setup(ax, f"{title} ({seed})", unit)
    return fig


def _varies(topic: str, name: str) -> Callable[[_Run], bool]:
    """Condition: ``topic``'s ``name`` changes over the run."""
    def when(run: _Run) -> bool:
        _, _, values = run.field(topic, name, full=True)
        return bool(np.any(values != values[:1]))

    return when


def _velocity_gain(run: _Run) -> plt.Figure:
    t, names, values = run.field(topics.CNS_COMMAND, "dynamic_gain")
    fig, (ax,) = _figure(1, 3.6)
    if np.allclose(values, values[:, :1]):
        ax.plot(t, values[:, 0], label="Bsp (every muscle)")
    else:
        _plot(ax, t, names, values, label="Bsp ({})")
    _setup(ax, "Programmed spindle velocity gain Bsp (dynamic γ) (K Fig 4.8)", "Bsp (s/m)")
    return fig


def _most_active_spindle(run: _Run) -> str:
    """The muscle whose spindle fires most (largest |spindle_output| of the run)."""
    _, names, spindle = run.field(topics.REFLEX_DRIVE, "spindle_output", full=True)
    return names[int(np.argmax(np.abs(spindle).max(axis=0)))]


def _delay_matters(run: _Run) -> bool:
    """The delayed spindle output differs from the output, or the amplification is not 1."""
    _, _, spindle = run.field(topics.REFLEX_DRIVE, "spindle_output", full=True)
    _, _, delayed = run.field(topics.REFLEX_DRIVE, "delayed_output", full=True)
    _, _, gain = run.field(topics.CNS_COMMAND, "delayed_gain", full=True)
    return not np.array_equal(spindle, delayed) or bool(np.any(gain != 1.0))


def _delayed_spindle(run: _Run) -> plt.Figure:
    muscle = _most_active_spindle(run)
    fig, (ax_s, ax_g) = _figure(2)
    for name, label in (("spindle_output", "spindle output"), ("delayed_output", "delayed"),
                        ("amplified_output", "delayed × amplification")):
        _plot(ax_s, *run.field(topics.REFLEX_DRIVE, name), label=label, entities=(muscle,))
    _setup(ax_s, f"{_label(muscle)} spindle signal through the conduction delay (K Fig 4.9b)",
           "MS (dimensionless)")
    _lines(ax_g, run, topics.CNS_COMMAND, "delayed_gain",
           "Programmed amplification of the delayed spindle signal (K Fig 4.9a)",
           "amplification (-)", entities=(muscle,))
    return fig


def _spinal_map(run: _Run) -> plt.Figure:
    fig, axes = _figure(3, 2.4)
    for ax, (kind, label) in zip(axes, FIBRES):
        _heat_map(fig, ax, *run.field(topics.SPINAL_ACTIVITY, kind),
                  f"{label} activity per spinal segment (P Fig 3.5)", "activity (imp/s)",
                  "segment")
    return fig


def _afferents(run: _Run) -> plt.Figure:
    fig, axes = _figure(3, 2.4)
    for ax, (kind, label) in zip(axes, FIBRES):
        _lines(ax, run, topics.AFFERENT_RATES, kind,
               f"{label} afferent ensemble rate per muscle (Prochazka, P 3.1-3.3)",
               "rate (imp/s)")
    return fig


def _many_muscles(topic: str) -> Callable[[_Run], bool]:
    """Condition: ``topic`` has more entities than a panel draws lines (:data:`MAX_LINES`)."""
    def when(run: _Run) -> bool:
        return len(run.field(topic, run.fields(topic)[0])[1]) > MAX_LINES

    return when


def _afferent_maps(run: _Run) -> plt.Figure:
    n = len(run.field(topics.AFFERENT_RATES, FIBRES[0][0])[1])
    fig, axes = _figure(3, _map_height(n))
    for ax, (kind, label) in zip(axes, FIBRES):
        _heat_map(fig, ax, *run.field(topics.AFFERENT_RATES, kind),
                  f"{label} afferent ensemble rate per muscle (Prochazka, P 3.1-3.3)",
                  "rate (imp/s)", "muscle")
    return fig


def _activation_dynamics(run: _Run) -> bool:
    """Condition: the activation is not the clipped drive (the MTUs have activation dynamics,
    P 2.3-2.4)."""
    _, _, a = run.field(topics.MUSCLE_STATE, "activation", full=True)
    _, _, u = run.field(topics.MUSCLE_STATE, "drive", full=True)
    return not np.array_equal(a, np.clip(u, 0.0, 1.0))


def _activations(run: _Run) -> plt.Figure:
    t, names, u = run.field(topics.MUSCLE_STATE, "drive")
    _, _, a = run.field(topics.MUSCLE_STATE, "activation")
    panels = ((u, "Excitation u per muscle (the MTUs' input, P 2.3)", "u (-)"),
              (a, "Activation a per muscle (P 2.3-2.4: faster rise than fall)", "a (-)"))
    if len(names) <= MAX_LINES:
        fig, axes = _figure(2)
        for ax, (values, title, unit) in zip(axes, panels):
            _plot(ax, t, names, values)
            _setup(ax, title, unit)
        return fig
    fig, axes = _figure(2, _map_height(len(names)))
    for ax, (values, title, unit) in zip(axes, panels):
        _heat_map(fig, ax, t, names, values, title, unit, "muscle", "magma", (0.0, 1.0))
    return fig


def _has_fibres(run: _Run) -> bool:
    """Condition: the fibre length is not the path length (MTUs with tendon or pennation)."""
    _, _, fibre = run.field(topics.MUSCLE_STATE, "fibre_length", full=True)
    _, _, path = run.field(topics.MUSCLE_KINEMATICS, "length", full=True)
    return fibre.shape != path.shape or not np.allclose(fibre, path, rtol=1e-12, atol=0.0)


def _fibre_lengths(run: _Run) -> plt.Figure:
    t, names, fibre = run.field(topics.MUSCLE_STATE, "fibre_length")
    _, _, optimal = run.field(topics.MUSCLE_STATE, "optimal_length")
    norm = fibre / optimal
    low, high = FIBRE_BAND
    outside = tuple(n for i, n in enumerate(names)
                    if norm[:, i].min() < low or norm[:, i].max() > high)
    many = len(names) > MAX_LINES
    fig, axes = _figure(2 if many else 1, _map_height(len(names)) if many else 3.6)
    ax = axes[0]
    ax.axhspan(low, high, color="tab:green", alpha=0.12, lw=0,
               label=f"operating range {low}-{high}")
    if many:   # every muscle thin and grey; the ones leaving the range in colour, labelled
        for i in range(len(names)):
            if names[i] not in outside:
                ax.plot(t, norm[:, i], color="0.6", lw=0.6, label="_")
        _plot(ax, t, names, norm, entities=outside)
        inside = len(names) - len(outside)
        title = (f"Normalized fibre length l̃M = lM / l_opt: {inside} of {len(names)} muscles "
                 f"within {low}-{high} (grey), the others labelled")
    else:
        _plot(ax, t, names, norm)
        title = "Normalized fibre length l̃M = lM / l_opt per muscle (P 2.5-2.10)"
    _setup(ax, title, "l̃M (-)")
    if many:
        _heat_map(fig, axes[1], t, names, norm, "l̃M per muscle (colour scale = the operating "
                  "range; beyond it saturates)", "l̃M (-)", "muscle", "coolwarm", FIBRE_BAND)
    return fig


def _reactions(run: _Run) -> plt.Figure:
    fig, (ax_v, ax_h) = _figure(2)
    _lines(ax_v, run, topics.PLANT_REACTION, VERTICAL, "Vertical base reaction (K Fig 3.10)",
           "force (N)", label=f"{VERTICAL} (vertical)")
    final = float(run.field(topics.PLANT_REACTION, VERTICAL, full=True)[2][-1, 0])
    ax_v.axhline(final, color="k", ls=":", lw=1, label=f"final {VERTICAL} = {final:.1f} N")
    for name in run.fields(topics.PLANT_REACTION):
        if name != VERTICAL:
            _plot(ax_h, *run.field(topics.PLANT_REACTION, name), label=f"{name} (horizontal)")
    ax_h.axhline(0.0, color="k", lw=0.5)
    _setup(ax_h, "Horizontal base reactions, inertial axes (K Fig 3.11)", "force (N)")
    return fig


def _lyapunov(run: _Run) -> plt.Figure:
    fig, (ax_v, ax_d) = _figure(2)
    panels = ((ax_v, "V", "Lyapunov function V = ½(θᵀK1θ + WᵀK2W)", "V (J)"),
              (ax_d, "V_dot", "Its derivative V̇ = −Wᵀ J0 W ≤ 0", "V̇ (W)"))
    for ax, name, title, unit in panels:
        _lines(ax, run, topics.CNS_LYAPUNOV, name, f"{title} (K Fig 3.13)", unit, label="_")
    return fig


def _stop_engaged(run: _Run) -> bool:
    _, _, contact = run.field(topics.PLANT_CONSTRAINT, "in_contact", full=True)
    _, _, torque = run.field(topics.PLANT_CONSTRAINT, "torque", full=True)
    return bool(np.any(contact > 0.5) or np.any(torque != 0.0))


def _stopped_joint(run: _Run, stop: str) -> Optional[str]:
    """The joint of /joint_states whose name starts the stop's entity name (the longest)."""
    _, joints, _ = run.field(topics.JOINT_STATES, "position")
    return next((j for j in sorted(joints, key=len, reverse=True) if stop.startswith(j)), None)


def _constraint(run: _Run) -> plt.Figure:
    t, (stop, *_), torque = run.field(topics.PLANT_CONSTRAINT, "torque")
    _, _, contact = run.field(topics.PLANT_CONSTRAINT, "in_contact")
    joint = _stopped_joint(run, stop)
    fig, axes = _figure(1 if joint is None else 2)
    axes[0].plot(t, torque[:, 0], label="stop torque τ")
    _setup(axes[0], f"Hard stop {_label(stop)}: constraint torque (K Fig 3.14)", "τ (N m)")
    if joint is not None:
        _lines(axes[1], run, topics.JOINT_STATES, "position",
               f"{_label(joint)} against the stop (K Fig 3.15)", f"{_label(joint)} (rad)",
               entities=(joint,))
        axes[1].axhline(0.0, color="k", lw=0.5)
    for ax in axes:
        _shade(ax, t, contact[:, 0] > 0.5, label="in contact")
    return fig


def _alpha_inputs(ax: plt.Axes, run: _Run) -> bool:
    """α input per muscle: /muscle/state ``drive``, else α command + reflex drive.

    Returns False (nothing drawn) when neither is in the bag."""
    title = "α inputs to the muscles (K Fig 5.27)"
    if "drive" in run.fields(topics.MUSCLE_STATE):
        _lines(ax, run, topics.MUSCLE_STATE, "drive", f"{title}: /muscle/state drive",
               "α (dimensionless)")
        return True
    if not (run.has(topics.CNS_COMMAND) and run.has(topics.REFLEX_DRIVE)):
        return False
    t, names, alpha = run.field(topics.CNS_COMMAND, "alpha_drive")
    _, reflex_names, reflex = run.field(topics.REFLEX_DRIVE, "reflex_drive")
    if reflex_names != names or len(reflex) != len(alpha):
        raise BagError(f"{run.bag.path}: {topics.CNS_COMMAND} and {topics.REFLEX_DRIVE} do not "
                       "line up (muscles or samples differ)")
    _plot(ax, t, names, alpha + reflex)
    _setup(ax, f"{title}: α command + reflex drive", "α (dimensionless)")
    return True


def _control_inputs(run: _Run) -> plt.Figure:
    fig, axes = _figure(4, 2.4)
    for ax, name, title in zip(axes, ("bias", "feedback", "command"), (
            "Bias: static gravity inverse at the reference (K Fig 5.25)",
            "State feedback on the reference error (K Fig 5.26)",
            "Plane command u = bias + feedback (K Fig 5.26)")):
        _lines(ax, run, topics.CNS_PLANE_CONTROL, name, title, "u (dimensionless)")
    if not _alpha_inputs(axes[3], run):
        _warn(f"{run.bag.path}: no {topics.MUSCLE_STATE} drive nor {topics.CNS_COMMAND} + "
              f"{topics.REFLEX_DRIVE}; control_inputs.png drawn without the α inputs")
        fig.delaxes(axes[3])
    return fig


def _muscle_lengths(run: _Run) -> plt.Figure:
    t, names, length = run.field(topics.MUSCLE_KINEMATICS, "length")
    fig, (ax_l, ax_d) = _figure(2)
    shown = _largest(names, length - length[:1])   # of many: those that change most
    some = f" [the {len(shown)} of {len(names)} that change most]" if len(shown) < len(names) else ""
    _plot(ax_l, t, names, length, entities=shown)
    _setup(ax_l, f"Muscle lengths L (K Figs 5.28-5.29){some}", "length L (m)")
    _plot(ax_d, t, names, 1e3 * (length - length[:1]), entities=shown)
    _setup(ax_d, f"Change from the initial length L − L(0) (K Figs 5.28-5.29){some}", "ΔL (mm)")
    return fig


# ----------------------------------------------------------------- motion-capture loop (P 2.2-2.3)

def _in_loop(run: _Run) -> bool:
    """Condition: the bag is a motion-capture loop's (:func:`.mocap_loop.is_mocap_loop`)."""
    return is_mocap_loop(run.bag, run.forward)


def _joint_grid(n: int, height: float = 2.2) -> tuple[plt.Figure, list[plt.Axes]]:
    """``n`` panels in two columns (one if n = 1), the unused last cell removed."""
    cols = 1 if n == 1 else 2
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(8 if cols == 1 else 11, 1.0 + height * rows),
                             squeeze=False, constrained_layout=True)
    flat = list(axes.ravel())
    for ax in flat[n:]:
        fig.delaxes(ax)
    return fig, flat[:n]


def _joint_loop(run: _Run) -> plt.Figure:
    angles = loop_angles(run.bag, run.forward)
    q1 = angles.closed_loop
    fig, axes = _joint_grid(len(q1.names))
    series = (("q⁰: IK (/reference/joint_states)", angles.ik,
               dict(color="0.55", lw=4.0, alpha=0.6)),
              ("q¹: CMC closed loop (/joint_states)", q1, dict(color="tab:blue", lw=1.3)),
              ("q̃¹: forward dynamics", angles.forward,
               dict(color="tab:orange", lw=1.3, ls="--")))
    for ax, name in zip(axes, q1.names):
        for label, js, style in series:
            if js is not None and name in js.names:
                s = _stride(len(js.times_s))
                ax.plot(js.times_s[::s], np.degrees(js.position[::s, js.names.index(name)]),
                        label=label, **style)
        _setup(ax, _label(name), "angle (deg)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize=9)
    missing = "" if angles.forward is not None else " (q̃¹: no forward run given)"
    fig.suptitle("Joint angles at the three steps of the loop (P Figs 2.19-2.21)" + missing,
                 fontsize=11)
    for ax in axes:   # the figure legend says it all; no per-panel legend from _save
        for line in ax.get_lines():
            line.set_label("_" + line.get_label())
    return fig


def _activations_filtered(run: _Run) -> plt.Figure:
    t, names, a = run.field(topics.MUSCLE_STATE, "activation", full=True)
    filtered = savgol_activation(t, a)
    s = _stride(len(t))
    shown = _largest(names, filtered)
    many = len(shown) < len(names)
    fig, axes = _figure(2 if many else 1, _map_height(len(names)) if many else 3.6)
    ax = axes[0]
    for i, name in enumerate(names):
        if name in shown:
            (line,) = ax.plot(t[::s], filtered[::s, i], lw=1.4, label=_label(name))
            ax.plot(t[::s], a[::s, i], lw=0.6, alpha=0.35, color=line.get_color(), label="_")
    some = f" [the {len(shown)} of {len(names)} with the largest peaks]" if many else ""
    _setup(ax, "Activations a, Savitzky–Golay filtered (0.1 s, order 2; raw faint) "
           f"(P 2.2){some}", "a (-)")
    if many:
        _heat_map(fig, axes[1], t[::s], names, filtered[::s],
                  "Savitzky–Golay filtered activation per muscle", "a (-)", "muscle", "magma",
                  (0.0, 1.0))
    return fig


def _reserve_torques(run: _Run) -> plt.Figure:
    t, joints, reserve = run.field(topics.CNS_RESERVE_TORQUES, "effort")
    muscle = (run.field(topics.MUSCLE_JOINT_TORQUES, "effort")
              if "effort" in run.fields(topics.MUSCLE_JOINT_TORQUES) else None)
    fig, axes = _joint_grid(len(joints))
    for j, (ax, name) in enumerate(zip(axes, joints)):
        title = _label(name)
        if muscle is not None and name in muscle[1]:
            tau = muscle[2][:, muscle[1].index(name)]
            peak = float(np.abs(tau).max())
            if peak > 0.0:
                ax.axhspan(-RESERVE_LIMIT * peak, RESERVE_LIMIT * peak, color="tab:green",
                           alpha=0.12, lw=0, label=f"±{RESERVE_LIMIT:g} × max|τ_muscle|")
                title += f": max|τ_res| / max|τ_muscle| = {np.abs(reserve[:, j]).max() / peak:.3f}"
            ax.plot(muscle[0], tau, color="tab:blue", label="muscle torque (/muscle/joint_torques)")
        ax.plot(t, reserve[:, j], color="tab:red", label="reserve torque (/cns/reserve_torques)")
        _setup(ax, title, "torque (N m)")
    handles, labels = max((ax.get_legend_handles_labels() for ax in axes), key=lambda h: len(h[0]))
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize=9)
    fig.suptitle(f"Reserve use per joint: CMC reserve torques against the muscle torques "
                 f"(P 2.2: at most {RESERVE_LIMIT:g} × the muscles')", fontsize=11)
    for ax in axes:
        for line in [*ax.get_lines(), *ax.patches]:
            line.set_label("_" + line.get_label())
    return fig


def _has_emg_comparison(run: _Run) -> bool:
    """Condition: at least one EMG channel maps to a muscle of the bag."""
    return bool(run.emg())


def _emg_title(c: EmgComparison) -> str:
    return (f"{c.channel} vs {' + '.join(c.muscles)}: peak xcorr {c.peak:.3f} at lag "
            f"{1e3 * c.lag_s:+.0f} ms (centred {c.centred_peak:.3f} at "
            f"{1e3 * c.centred_lag_s:+.0f} ms)")


def _emg_activation(run: _Run) -> plt.Figure:
    comparisons = run.emg()
    fig, axes = _figure(len(comparisons), 2.3)
    for ax, c in zip(axes, comparisons):
        ax.plot(c.times_s, c.emg, color="k", lw=1.2, label="EMG envelope")
        ax.plot(c.times_s, c.activation, color="tab:blue", lw=1.2, label="activation a(t)")
        ax.plot(c.times_s - c.lag_s, c.activation, color="tab:blue", lw=1.0, ls="--",
                label=f"a(t + Δt), Δt = {1e3 * c.lag_s:+.0f} ms")
        ax.set_xlim(c.times_s[0], c.times_s[-1])
        _setup(ax, _emg_title(c), "normalized (-)")
    fig.suptitle("EMG (10 Hz high-pass, rectified, 20 Hz low-pass) against the predicted "
                 "activation (SG-filtered), both normalized to their peak; peak "
                 "cross-correlation P 2.22, |Δt| ≤ 0.1 s (P Fig 2.17)", fontsize=9, wrap=True)
    return fig


def _emg_xcorr(run: _Run) -> plt.Figure:
    comparisons = run.emg()
    fig, (ax,) = _figure(1, max(2.0, 0.45 * len(comparisons) + 1.0))
    y = np.arange(len(comparisons))
    ax.barh(y - 0.18, [c.peak for c in comparisons], 0.36, color="tab:blue",
            label="P 2.22, normalized")
    ax.barh(y + 0.18, [c.centred_peak for c in comparisons], 0.36, color="tab:cyan",
            label="centred (Pearson)")
    for yi, c in zip(y, comparisons):
        ax.text(max(c.peak, 0.0) + 0.01, yi - 0.18, f"{c.peak:.3f}, lag {1e3 * c.lag_s:+.0f} ms",
                va="center", fontsize=7)
        ax.text(max(c.centred_peak, 0.0) + 0.01, yi + 0.18,
                f"{c.centred_peak:.3f}, lag {1e3 * c.centred_lag_s:+.0f} ms", va="center",
                fontsize=7)
    ax.set_yticks(y, [f"{c.channel}\n({'+'.join(c.muscles)})" for c in comparisons], fontsize=7)
    ax.invert_yaxis()
    ax.axvline(0.85, color="k", ls=":", lw=1, label="the seed's confidence line 0.85")
    ax.set_xlim(min(0.0, min(c.centred_peak for c in comparisons)), 1.3)
    _setup(ax, "Peak cross-correlation of EMG and predicted activation per EMG'd muscle,\n"
           "|lag| ≤ 0.1 s, lag > 0: activation later (P 2.22, Fig 2.16)", "",
           xlabel="peak cross-correlation (-)")
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize=8)
    for artist in [*ax.get_lines(), *ax.containers]:   # the figure legend only (not _save's)
        artist.set_label("_" + artist.get_label())
    for patch in ax.patches:
        patch.set_label("_")
    return fig


#: every figure of the report, in the order written (see the module docstring)
FIGURES: tuple[Figure, ...] = (
    Figure("angle_velocity.png", _angle_velocity, ((topics.JOINT_STATES, "position"),)),
    field_figure("muscle_forces.png", topics.MUSCLE_STATE, "force",
                 "Muscle forces (K Figs 4.7, 4.10, 5.10, 5.20-5.21, 5.24)", "force F (N)"),
    field_figure("spindle_output.png", topics.REFLEX_DRIVE, "spindle_output",
                 "Spindle output MS = (ksp x + Bsp ẋ)·H(x) per muscle "
                 "(K Figs 4.6, 5.11, 5.22-5.23)", "MS (dimensionless)"),
    Figure("velocity_gain.png", _velocity_gain, ((topics.CNS_COMMAND, "dynamic_gain"),),
           _varies(topics.CNS_COMMAND, "dynamic_gain")),
    Figure("delayed_spindle.png", _delayed_spindle,
           ((topics.REFLEX_DRIVE, "delayed_output"), (topics.CNS_COMMAND, "delayed_gain")),
           _delay_matters),
    Figure("spinal_map.png", _spinal_map, ((topics.SPINAL_ACTIVITY, None),)),
    Figure("afferents.png", _afferents, ((topics.AFFERENT_RATES, None),)),
    Figure("afferent_maps.png", _afferent_maps, ((topics.AFFERENT_RATES, None),),
           _many_muscles(topics.AFFERENT_RATES)),
    Figure("activations.png", _activations,
           ((topics.MUSCLE_STATE, "activation"), (topics.MUSCLE_STATE, "drive")),
           _activation_dynamics),
    Figure("fibre_lengths.png", _fibre_lengths,
           ((topics.MUSCLE_STATE, "fibre_length"), (topics.MUSCLE_STATE, "optimal_length"),
            (topics.MUSCLE_KINEMATICS, "length")), _has_fibres),
    Figure("reactions.png", _reactions, ((topics.PLANT_REACTION, None),)),
    field_figure("torques.png", topics.CNS_JOINT_TORQUES, "effort",
                 "CNS torque N, body axes (K Fig 3.12)", "torque (N m)",
                 label="N along {} axis"),
    field_figure("muscle_torques.png", topics.MUSCLE_JOINT_TORQUES, "effort",
                 "Muscle torque per joint, Σ moment arm × force (K 4.1, 5.7)", "torque (N m)"),
    Figure("lyapunov.png", _lyapunov, ((topics.CNS_LYAPUNOV, None),)),
    Figure("constraint.png", _constraint, ((topics.PLANT_CONSTRAINT, None),), _stop_engaged),
    Figure("control_inputs.png", _control_inputs, ((topics.CNS_PLANE_CONTROL, None),)),
    Figure("muscle_lengths.png", _muscle_lengths, ((topics.MUSCLE_KINEMATICS, "length"),)),
    Figure("joint_loop.png", _joint_loop, ((topics.REFERENCE_JOINT_STATES, "position"),),
           _in_loop),
    Figure("activations_filtered.png", _activations_filtered,
           ((topics.MUSCLE_STATE, "activation"),), _in_loop),
    Figure("reserve_torques.png", _reserve_torques, ((topics.CNS_RESERVE_TORQUES, "effort"),)),
    Figure("emg_activation.png", _emg_activation,
           ((topics.MOCAP_EMG, None), (topics.MUSCLE_STATE, "activation")), _has_emg_comparison),
    Figure("emg_xcorr.png", _emg_xcorr,
           ((topics.MOCAP_EMG, None), (topics.MUSCLE_STATE, "activation")), _has_emg_comparison),
)


def _chosen(run: _Run, figure: Figure) -> bool:
    """Whether the bag holds what ``figure`` is chosen by (warns on recorded-but-empty)."""
    needed = list(dict.fromkeys(topic for topic, _ in figure.needs))
    if any(topic not in run.bag.msgtypes for topic in needed):
        return False  # not part of this scenario's graph
    empty = [topic for topic in needed if not run.has(topic)]
    if empty:  # recorded but empty: a partial bag
        _warn(f"{run.bag.path}: no messages on {', '.join(empty)}; skipping {figure.file}")
        return False
    if any(name is not None and name not in run.fields(topic) for topic, name in figure.needs):
        return False
    return figure.when is None or figure.when(run)


def write_report(bag_path: BagSource, out_dir: Union[str, Path],
                 forward: Optional[BagSource] = None,
                 emg_mapping: Optional[str] = None) -> list[Path]:
    """Write the figures a run's bag holds into ``out_dir`` (created if needed).

    Args:
        bag_path: the bag (directory or bare .mcap/.db3) or an already opened
            :class:`~neuromuscular_bringup.bag_io.BagContents`.
        out_dir: the folder for the PNGs (existing files of the same names are replaced).
        forward: the bag of the forward-dynamics run (its /joint_states = q̃¹ of
            joint_loop.png), if it is a separate run.
        emg_mapping: the EMG channel → muscles YAML (default: config/emg_muscles.yaml).

    Returns:
        The paths written, in the order of :data:`FIGURES`.

    Raises:
        BagError: the bag cannot be read, has no (or an empty) /joint_states, or the topic of
            a chosen figure lacks another field the figure needs.
    """
    bag = bag_path if isinstance(bag_path, BagContents) else open_bag(bag_path)
    bag.require_messages(topics.JOINT_STATES)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    q_forward = None
    if forward is not None:
        fwd = forward if isinstance(forward, BagContents) else open_bag(forward)
        fwd.require_messages(topics.JOINT_STATES)
        q_forward = read_joint_states(fwd, topics.JOINT_STATES)
    run = _Run(bag, q_forward, emg_mapping)
    return [_save(figure.draw(run), out, figure.file) for figure in FIGURES if _chosen(run, figure)]

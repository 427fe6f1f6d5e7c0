"""PNG figures of a forearm run (K ch. 4; P Fig 3.5 for the spinal maps), read from its bag.

ROS-free: the bag is read with :mod:`neuromuscular_bringup.bag_io` (rosbags) and drawn with
matplotlib's Agg backend. :func:`write_forearm_report` writes, into ``out_dir``:

==================== ==================================================== ================
file                 content                                              seed figure
==================== ==================================================== ================
angle_velocity.png   θ (rad), θ̇ (rad/s) from /joint_states, reference     K Fig 4.5/4.9c
                     (/reference/joint_states) dashed
muscle_forces.png    /muscle/state ``force`` per muscle (N)               K Fig 4.7/4.10
spindle_output.png   /reflex/drive ``spindle_output`` per muscle          K Fig 4.6
velocity_gain.png    /cns/command ``dynamic_gain`` Bsp (s/m)            K Fig 4.8
delayed_spindle.png  flexor spindle output, delayed and amplified; the    K Fig 4.9a-b
                     amplification /cns/command ``delayed_gain``
spinal_map.png       /spinal/activity ``ia``/``ii``/``ib`` heat maps (imp/s)    P Fig 3.5
afferents.png        /afferents/{ia,ii,ib} ``rate`` per muscle (imp/s)    P 3.1-3.3
==================== ==================================================== ================

A figure whose topics are absent from the bag (or hold no message) is skipped with a warning
line on stderr, so a partial bag still gets the figures it can; a bag without /joint_states
raises :class:`~neuromuscular_bringup.bag_io.BagError`. Any other bag problem (undecodable
message, missing field) raises too. Series longer than :data:`MAX_POINTS` samples are
plotted with a stride.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Callable, Sequence, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from neuromuscular_common import topics  # noqa: E402

from .bag_io import (ArraySeries, BagContents, BagError, BagSource, open_bag,  # noqa: E402
                     read_arrays, read_joint_states)

MAX_POINTS = 5000  #: longer series are plotted with a stride
DPI = 110
FIBRES = (("ia", "Ia"), ("ii", "II"), ("ib", "Ib"))


class _Run:
    """The bag of one run with its array topics read once (field columns, strided)."""

    def __init__(self, bag: BagContents) -> None:
        self.bag = bag
        self._arrays: dict[str, ArraySeries] = {}

    def field(self, topic: str, name: str) -> tuple[np.ndarray, tuple[str, ...], np.ndarray]:
        """(times s, entities, values (T, n)) of one field of a stamped-array topic."""
        if topic not in self._arrays:
            self._arrays[topic] = read_arrays(self.bag, topic)
        series = self._arrays[topic]
        if name not in series.fields:
            raise BagError(f"{self.bag.path}: topic {topic} has no field {name!r} "
                           f"(fields: {list(series.fields)})")
        s = _stride(len(series.times_s))
        column = series.values[::s, :, series.fields.index(name)]
        return series.times_s[::s], series.entities, column


def _stride(n: int) -> int:
    return max(1, -(-n // MAX_POINTS))


def _setup(ax: plt.Axes, title: str, ylabel: str, xlabel: str = "time (s)",
           grid: bool = True) -> None:
    """The common axes set-up: title, labels with units, grid, legend when lines are named."""
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if grid:
        ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, loc="best")


def _lines(ax: plt.Axes, run: _Run, topic: str, name: str, title: str, ylabel: str,
           entities: Sequence[str] | None = None) -> None:
    """One line per entity (or the given entities) of one field of a topic."""
    t, names, values = run.field(topic, name)
    for i, entity in enumerate(names):
        if entities is None or entity in entities:
            ax.plot(t, values[:, i], label=entity)
    _setup(ax, title, ylabel)


def _figure(rows: int, height: float = 3.0) -> tuple[plt.Figure, np.ndarray]:
    fig, axes = plt.subplots(rows, 1, figsize=(8, 0.6 + height * rows), squeeze=False,
                             constrained_layout=True)
    return fig, axes[:, 0]


def _save(fig: plt.Figure, out_dir: Path, name: str) -> Path:
    path = out_dir / name
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------- figures

def _angle_velocity(run: _Run, out_dir: Path) -> Path:
    state = read_joint_states(run.bag, topics.JOINT_STATES)
    reference = None
    if _has(run.bag, topics.REFERENCE_JOINT_STATES):
        reference = read_joint_states(run.bag, topics.REFERENCE_JOINT_STATES)
    else:
        _warn(f"{run.bag.path}: no {topics.REFERENCE_JOINT_STATES}; angle_velocity.png drawn "
              "without the reference")
    fig, (ax_q, ax_v) = _figure(2)
    for series, style, suffix in ((state, "-", ""), (reference, "--", " reference")):
        if series is None:
            continue
        s = _stride(len(series.times_s))
        for j, joint in enumerate(series.names):
            ax_q.plot(series.times_s[::s], series.position[::s, j], style, label=joint + suffix)
            ax_v.plot(series.times_s[::s], series.velocity[::s, j], style, label=joint + suffix)
    _setup(ax_q, "Joint angle θ, reference dashed (K Fig 4.5 / 4.9c)", "θ (rad)")
    _setup(ax_v, "Joint velocity θ̇, reference dashed (K Fig 4.5 / 4.9c)", "θ̇ (rad/s)")
    return _save(fig, out_dir, "angle_velocity.png")


def field_figure(run: _Run, out_dir: Path, file: str, topic: str, field: str, title: str,
                 ylabel: str, save: Callable[[plt.Figure, Path, str], Path] | None = None) -> Path:
    """One panel, one line per entity of ``topic``'s ``field``; written by ``save`` (default
    :func:`_save`) to ``out_dir/file``."""
    fig, (ax,) = _figure(1, 3.6)
    _lines(ax, run, topic, field, title, ylabel)
    return (save or _save)(fig, out_dir, file)


def _muscle_forces(run: _Run, out_dir: Path) -> Path:
    return field_figure(run, out_dir, "muscle_forces.png", topics.MUSCLE_STATE, "force",
                        "Muscle forces, flexor and extensor (K Fig 4.7 / 4.10)", "force F (N)")


def _spindle_output(run: _Run, out_dir: Path) -> Path:
    return field_figure(run, out_dir, "spindle_output.png", topics.REFLEX_DRIVE,
                        "spindle_output",
                        "Spindle output MS = (ksp x + Bsp ẋ)·H(x) per muscle (K Fig 4.6)",
                        "MS (dimensionless)")


def _velocity_gain(run: _Run, out_dir: Path) -> Path:
    t, names, values = run.field(topics.CNS_COMMAND, "dynamic_gain")
    fig, (ax,) = _figure(1, 3.6)
    same = np.allclose(values, values[:, :1])
    ax.plot(t, values[:, 0], label="Bsp (every muscle)" if same else f"Bsp ({names[0]})")
    _setup(ax, "Programmed spindle velocity gain Bsp (dynamic γ) (K Fig 4.8)", "Bsp (s/m)")
    return _save(fig, out_dir, "velocity_gain.png")


def _delayed_spindle(run: _Run, out_dir: Path) -> Path:
    _, names, spindle = run.field(topics.REFLEX_DRIVE, "spindle_output")
    active = [i for i in range(len(names)) if np.any(spindle[:, i] != 0.0)]
    flexor = names[active[0] if active else 0]
    fig, (ax_s, ax_g) = _figure(2)
    for name, label in (("spindle_output", "spindle output"), ("delayed_output", "delayed"),
                        ("amplified_output", "delayed × amplification")):
        t, names, values = run.field(topics.REFLEX_DRIVE, name)
        ax_s.plot(t, values[:, names.index(flexor)], label=label)
    _setup(ax_s, f"{flexor} spindle signal through the conduction delay (K Fig 4.9b)",
           "MS (dimensionless)")
    _lines(ax_g, run, topics.CNS_COMMAND, "delayed_gain",
           "Programmed amplification of the delayed spindle signal (K Fig 4.9a)",
           "amplification (-)", entities=(flexor,))
    return _save(fig, out_dir, "delayed_spindle.png")


def _spinal_map(run: _Run, out_dir: Path) -> Path:
    fig, axes = _figure(3, 2.4)
    for ax, (kind, label) in zip(axes, FIBRES):
        t, segments, values = run.field(topics.SPINAL_ACTIVITY, kind)
        half = 0.5 * (float(np.median(np.diff(t))) if len(t) > 1 else 1e-3)
        image = ax.imshow(values.T, aspect="auto", origin="upper", interpolation="nearest",
                          cmap="viridis",
                          extent=(t[0] - half, t[-1] + half, len(segments) - 0.5, -0.5))
        ax.set_yticks(range(len(segments)), segments)
        fig.colorbar(image, ax=ax, label="activity (imp/s)")
        _setup(ax, f"{label} activity per spinal segment (P Fig 3.5)", "segment", grid=False)
    return _save(fig, out_dir, "spinal_map.png")


def _afferents(run: _Run, out_dir: Path) -> Path:
    fig, axes = _figure(3, 2.4)
    for ax, (kind, label) in zip(axes, FIBRES):
        _lines(ax, run, topics.AFFERENT_RATES, kind,
               f"{label} afferent ensemble rate per muscle (Prochazka, P 3.1-3.3)",
               "rate (imp/s)")
    return _save(fig, out_dir, "afferents.png")


#: figure writer -> the topics it needs (skipped with a warning when one is absent)
FIGURES: tuple[tuple[Callable[[_Run, Path], Path], tuple[str, ...]], ...] = (
    (_angle_velocity, (topics.JOINT_STATES,)),
    (_muscle_forces, (topics.MUSCLE_STATE,)),
    (_spindle_output, (topics.REFLEX_DRIVE,)),
    (_velocity_gain, (topics.CNS_COMMAND,)),
    (_delayed_spindle, (topics.REFLEX_DRIVE, topics.CNS_COMMAND)),
    (_spinal_map, (topics.SPINAL_ACTIVITY,)),
    (_afferents, (topics.AFFERENT_RATES,)),
)


def _has(bag: BagContents, topic: str) -> bool:
    return bool(bag.raw.get(topic))


def _warn(text: str) -> None:
    print(f"warning: {text}", file=sys.stderr)


def write_forearm_report(bag_path: BagSource, out_dir: Union[str, Path]) -> list[Path]:
    """Write the forearm figures of a run's bag into ``out_dir`` (created if needed).

    Args:
        bag_path: the bag (directory or bare .mcap/.db3) or an already opened
            :class:`~neuromuscular_bringup.bag_io.BagContents`.
        out_dir: the folder for the PNGs (existing files of the same names are replaced).

    Returns:
        The paths written, in the order of :data:`FIGURES`.

    Raises:
        BagError: the bag cannot be read, has no (or an empty) /joint_states, or a present
            topic lacks a field a figure needs.
    """
    bag = bag_path if isinstance(bag_path, BagContents) else open_bag(bag_path)
    bag.require(topics.JOINT_STATES)
    if not _has(bag, topics.JOINT_STATES):
        raise BagError(f"{bag.path}: topic {topics.JOINT_STATES} holds no message")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    run, written = _Run(bag), []
    for draw, needs in FIGURES:
        missing = [t for t in needs if not _has(bag, t)]
        if missing:
            _warn(f"{bag.path}: no messages on {', '.join(missing)}; "
                  f"skipping {draw.__name__.lstrip('_')}.png")
            continue
        written.append(draw(run, out))
    return written

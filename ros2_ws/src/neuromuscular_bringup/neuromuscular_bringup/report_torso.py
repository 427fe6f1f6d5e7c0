"""PNG figures of a torso run (K Figs 3.8-3.15, 5.9-5.29), read from its bag.

ROS-free, like :mod:`.report` (whose helpers, DPI and stride it shares).
:func:`write_torso_report` writes, into ``out``, one figure per group whose topics the bag holds:

=================== ========================================================= ==================
file                content                                                   seed figure
=================== ========================================================= ==================
angles.png          θ1, θ2, θ3 (rad) from /joint_states; /cns/plane_control   K 3.8, 5.9,
                    ``reference_position`` dashed when recorded               5.16-5.18
velocities.png      Euler-angle rates θ̇ (rad/s); ``reference_velocity``      K 3.9, 5.9, 5.19
                    dashed when recorded
reactions.png       /plant/reaction: vertical fy with the weight m g, and     K 3.10-3.11
                    horizontal fx, fz (N, inertial axes)
torques.png         /cns/joint_torques effort: body-axes torque N (N m)       K 3.12
lyapunov.png        /cns/lyapunov V (J) and V̇ (W)                             K 3.13
constraint.png      /plant/constraint θ2-stop torque (N m) and θ2 (rad),      K 3.14-3.15
                    in-contact spans shaded; skipped when never in contact
muscle_forces.png   /muscle/state ``force`` of the six muscles (N)            K 5.10, 5.20-5.21,
                                                                              5.24
spindle_outputs.png /reflex/drive ``spindle_output`` of the six muscles       K 5.11, 5.22-5.23
control_inputs.png  /cns/plane_control bias, feedback, command per plane;     K 5.25-5.27
                    α inputs per muscle: /muscle/state ``drive`` if present,
                    else /cns/command ``alpha_drive`` + /reflex/drive
                    ``reflex_drive`` (panel left out when neither is there)
muscle_lengths.png  /muscle/kinematics ``length`` (m): rectus, sacrospinalis, K 5.28-5.29
                    lateral flexors; transverse pair
=================== ========================================================= ==================

Plane j of /cns/plane_control (sagittal, transversal, coronal) is the plane of θj (K 5.7).
The weight line of reactions.png is m g of the default :class:`arm_dynamics.torso.TorsoParameters`
(41 kg × 9.81 m/s² = 402.2 N) unless ``weight`` is given (the bag does not carry the mass).
Lines that would hide one another (within 1 % of the panel's span, e.g. θ1 and θ3 of the
symmetric 3-D case) are drawn wide and faint under the later one, labelled "(≈ …)"; panels with
more than 3 lines get their legends outside on the right.
A figure whose topics are absent (or empty) is skipped with a warning on stderr; a bag without
/joint_states raises :class:`~neuromuscular_bringup.bag_io.BagError`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import numpy as np

from neuromuscular_common import topics

from .bag_io import (BagContents, BagError, BagSource, JointSeries, open_bag, read_arrays,
                     read_joint_states)
from .report import (_figure, _has, _lines, _Run, _save, _setup, _stride, _warn,
                     field_figure)

TRANSVERSE = "transverse"  #: entity-name part of the transverse pair (muscle_lengths.png panel 2)


def default_weight() -> float:
    """m g (N) of the default torso parameters (K Table 3.1 mass, g = 9.81)."""
    from arm_dynamics.torso import TorsoParameters

    p = TorsoParameters()
    return p.mass * p.gravity


class _TorsoRun(_Run):
    """A torso bag: the array topics of :class:`.report._Run` plus JointState topics (strided)."""

    def __init__(self, bag: BagContents, weight: float) -> None:
        super().__init__(bag)
        self.weight = weight
        self._joints: dict[str, JointSeries] = {}

    def joints(self, topic: str) -> tuple[np.ndarray, tuple[str, ...], JointSeries]:
        """(times s, names θ1.., series) of a JointState topic; its arrays via :meth:`column`."""
        if topic not in self._joints:
            self._joints[topic] = read_joint_states(self.bag, topic)
        series = self._joints[topic]
        names = tuple(n.replace("theta", "θ") for n in series.names)
        return series.times_s[::_stride(len(series.times_s))], names, series

    def fields(self, topic: str) -> tuple[str, ...]:
        """The field names of a stamped-array topic (read once, shared with :meth:`field`)."""
        if topic not in self._arrays:
            self._arrays[topic] = read_arrays(self.bag, topic)
        return self._arrays[topic].fields

    @staticmethod
    def column(series: JointSeries, attr: str) -> np.ndarray:
        """One of position/velocity/effort of a series, strided like :meth:`joints`' times."""
        return getattr(series, attr)[::_stride(len(series.times_s))]


# ----------------------------------------------------------------------------- helpers

def _joint_lines(ax, run: _TorsoRun, topic: str, attr: str, label: str = "{}") -> list:
    """One line per joint of a JointState topic's ``attr``; returns the lines (for colours)."""
    t, names, series = run.joints(topic)
    values = run.column(series, attr)
    return [ax.plot(t, values[:, j], label=label.format(name))[0] for j, name in enumerate(names)]


def _reference(ax, run: _TorsoRun, name: str, lines: Sequence) -> bool:
    """Dashed /cns/plane_control ``name`` of plane j in the colour of joint j; False if absent."""
    if not _has(run.bag, topics.CNS_PLANE_CONTROL):
        return False
    t, planes, values = run.field(topics.CNS_PLANE_CONTROL, name)
    for j, line in enumerate(lines[:len(planes)]):
        ax.plot(t, values[:, j], "--", color=line.get_color(),
                label=f"{line.get_label()} reference")
    return True


def _joint_figure(run: _TorsoRun, out: Path, attr: str, reference: str, file: str,
                  title: str, ylabel: str, label: str = "{}") -> Path:
    fig, (ax,) = _figure(1, 3.6)
    lines = _joint_lines(ax, run, topics.JOINT_STATES, attr, label)
    if _reference(ax, run, reference, lines):
        title += ", reference dashed"
    _setup(ax, title, ylabel)
    return _finish(fig, out, file)


def _shade(ax, t: np.ndarray, mask: np.ndarray, label: Optional[str] = None) -> None:
    """Shade the spans where ``mask`` is true (a span ends at the next sample)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    for i, (start, stop) in enumerate(zip(edges[::2], edges[1::2])):
        end = t[min(stop, len(t) - 1)]
        ax.axvspan(t[start], end, color="tab:orange", alpha=0.15, lw=0,
                   label=label if i == 0 else None)


def _mark_coincident(ax) -> None:
    """Make lines hidden under an earlier one visible: the earlier is drawn wide and faint, the
    later is labelled "(≈ earlier)". Coincident = same style and, at every sample, within 1 % of
    the axis' data span (a line's width on a panel of this size)."""
    lines = [line for line in ax.get_lines() if not line.get_label().startswith("_")]
    ys = [np.asarray(line.get_ydata(), dtype=float) for line in lines]
    span = max((float(np.ptp(y)) for y in ys if y.size), default=0.0)
    for i, line in enumerate(lines):
        for j in range(i):
            if (ys[j].shape == ys[i].shape and lines[j].get_linestyle() == line.get_linestyle()
                    and np.allclose(ys[i], ys[j], rtol=0.0, atol=1e-2 * span + 1e-12)):
                lines[j].set(linewidth=4.0, alpha=0.45)
                line.set_label(f"{line.get_label()} (≈ {lines[j].get_label().split(' (≈')[0]})")
                break


def _finish(fig, out: Path, name: str) -> Path:
    """Reveal coincident lines and redo the legends (outside on the right, for every panel, when
    one has more than 3 entries, so that panels stay aligned, the figure widened to keep the
    plot width); then :func:`.report._save`."""
    axes = [ax for ax in fig.axes if ax.get_legend() is not None]
    outside = any(len(ax.get_legend_handles_labels()[0]) > 3 for ax in axes)
    if outside:
        fig.set_size_inches(fig.get_figwidth() + 2.4, fig.get_figheight())
    for ax in axes:
        _mark_coincident(ax)
        place = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0)) if outside else dict(loc="best")
        ax.legend(fontsize=8, **place)
    return _save(fig, out, name)


# ----------------------------------------------------------------------------- figures

def _angles(run: _TorsoRun, out: Path) -> Path:
    return _joint_figure(run, out, "position", "reference_position", "angles.png",
                         "Euler angles θ = [φ, ψ, ϑ] (K Figs 3.8, 5.9, 5.16-5.18)", "θ (rad)")


def _velocities(run: _TorsoRun, out: Path) -> Path:
    return _joint_figure(run, out, "velocity", "reference_velocity", "velocities.png",
                         "Euler-angle rates θ̇ (K Figs 3.9, 5.19)", "θ̇ (rad/s)",
                         label="d{}/dt")


def _reactions(run: _TorsoRun, out: Path) -> Path:
    t, _, values = run.field(topics.PLANT_REACTION, "fy")
    fig, (ax_v, ax_h) = _figure(2)
    ax_v.plot(t, values[:, 0], label="fy (vertical)")
    ax_v.axhline(run.weight, color="k", ls=":", lw=1, label=f"weight m g = {run.weight:.1f} N")
    _setup(ax_v, "Vertical base reaction (K Fig 3.10)", "force (N)")
    for name in ("fx", "fz"):
        t, _, values = run.field(topics.PLANT_REACTION, name)
        ax_h.plot(t, values[:, 0], label=f"{name} (horizontal)")
    ax_h.axhline(0.0, color="k", lw=0.5)
    _setup(ax_h, "Horizontal base reactions, inertial axes (K Fig 3.11)", "force (N)")
    return _finish(fig, out, "reactions.png")


def _torques(run: _TorsoRun, out: Path) -> Path:
    fig, (ax,) = _figure(1, 3.6)
    _joint_lines(ax, run, topics.CNS_JOINT_TORQUES, "effort", label="N along {} axis")
    _setup(ax, "CNS torque N, body axes (K Fig 3.12)", "torque (N m)")
    return _finish(fig, out, "torques.png")


def _lyapunov(run: _TorsoRun, out: Path) -> Path:
    fig, (ax_v, ax_d) = _figure(2)
    panels = ((ax_v, "V", "Lyapunov function V = ½(θᵀK1θ + WᵀK2W)", "V (J)"),
              (ax_d, "V_dot", "Its derivative V̇ = −Wᵀ J0 W ≤ 0", "V̇ (W)"))
    for ax, name, title, unit in panels:
        t, _, values = run.field(topics.CNS_LYAPUNOV, name)
        ax.plot(t, values[:, 0])
        _setup(ax, f"{title} (K Fig 3.13)", unit)
    return _finish(fig, out, "lyapunov.png")


def _constraint(run: _TorsoRun, out: Path) -> Path:
    t, _, torque = run.field(topics.PLANT_CONSTRAINT, "torque")
    _, _, contact = run.field(topics.PLANT_CONSTRAINT, "in_contact")
    contact = contact[:, 0] > 0.5
    fig, (ax_c, ax_q) = _figure(2)
    ax_c.plot(t, torque[:, 0], label="stop torque τ")
    tj, names, series = run.joints(topics.JOINT_STATES)
    ax_q.plot(tj, run.column(series, "position")[:, names.index("θ2")], label="θ2")
    ax_q.axhline(0.0, color="k", lw=0.5)
    for ax in (ax_c, ax_q):
        _shade(ax, t, contact, label="in contact")
    _setup(ax_c, "Self-rotation stop θ2 ≥ 0: constraint torque (K Fig 3.14)", "τ (N m)")
    _setup(ax_q, "Self-rotation angle θ2 against the stop (K Fig 3.15)", "θ2 (rad)")
    return _finish(fig, out, "constraint.png")


def _muscle_forces(run: _TorsoRun, out: Path) -> Path:
    return field_figure(run, out, "muscle_forces.png", topics.MUSCLE_STATE, "force",
                        "Muscle forces (K Figs 5.10, 5.20-5.21, 5.24)", "force F (N)", _finish)


def _spindle_outputs(run: _TorsoRun, out: Path) -> Path:
    return field_figure(run, out, "spindle_outputs.png", topics.REFLEX_DRIVE, "spindle_output",
                        "Spindle outputs MS = Ksp θ + Bsp θ̇, stretched side "
                        "(K Figs 5.11, 5.22-5.23)", "MS (dimensionless)", _finish)


def _alpha_inputs(ax, run: _TorsoRun) -> bool:
    """α input per muscle: /muscle/state ``drive``, else α command + reflex drive.

    Returns False (nothing drawn) when neither is in the bag."""
    title = "α inputs to the muscles (K Fig 5.27)"
    if _has(run.bag, topics.MUSCLE_STATE) and "drive" in run.fields(topics.MUSCLE_STATE):
        _lines(ax, run, topics.MUSCLE_STATE, "drive", f"{title}: /muscle/state drive",
               "α (dimensionless)")
        return True
    if not (_has(run.bag, topics.CNS_COMMAND) and _has(run.bag, topics.REFLEX_DRIVE)):
        return False
    t, names, alpha = run.field(topics.CNS_COMMAND, "alpha_drive")
    _, reflex_names, reflex = run.field(topics.REFLEX_DRIVE, "reflex_drive")
    if reflex_names != names or len(reflex) != len(alpha):
        raise BagError(f"{run.bag.path}: {topics.CNS_COMMAND} and {topics.REFLEX_DRIVE} do not "
                       "line up (muscles or samples differ)")
    for i, name in enumerate(names):
        ax.plot(t, alpha[:, i] + reflex[:, i], label=name)
    _setup(ax, f"{title}: α command + reflex drive", "α (dimensionless)")
    return True


def _control_inputs(run: _TorsoRun, out: Path) -> Path:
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
    return _finish(fig, out, "control_inputs.png")


def _muscle_lengths(run: _TorsoRun, out: Path) -> Path:
    _, names, _ = run.field(topics.MUSCLE_KINEMATICS, "length")
    transverse = [n for n in names if TRANSVERSE in n]
    others = [n for n in names if n not in transverse]
    groups = [(others, "Rectus abdominis, sacrospinalis, lateral flexors (K Fig 5.28)"),
              (transverse, "Transverse pair (K Fig 5.29)")]
    groups = [g for g in groups if g[0]]
    fig, axes = _figure(len(groups))
    for ax, (entities, title) in zip(axes, groups):
        _lines(ax, run, topics.MUSCLE_KINEMATICS, "length", f"Muscle lengths: {title}",
               "length L (m)", entities=entities)
    return _finish(fig, out, "muscle_lengths.png")


def _stop_engaged(run: _TorsoRun) -> bool:
    _, _, values = run.field(topics.PLANT_CONSTRAINT, "in_contact")
    _, _, torque = run.field(topics.PLANT_CONSTRAINT, "torque")
    return bool(np.any(values > 0.5) or np.any(torque != 0.0))


#: figure writer -> the topics it needs (skipped with a warning when one is absent or empty)
FIGURES: tuple[tuple[Callable[[_TorsoRun, Path], Path], tuple[str, ...]], ...] = (
    (_angles, (topics.JOINT_STATES,)),
    (_velocities, (topics.JOINT_STATES,)),
    (_reactions, (topics.PLANT_REACTION,)),
    (_torques, (topics.CNS_JOINT_TORQUES,)),
    (_lyapunov, (topics.CNS_LYAPUNOV,)),
    (_constraint, (topics.PLANT_CONSTRAINT,)),
    (_muscle_forces, (topics.MUSCLE_STATE,)),
    (_spindle_outputs, (topics.REFLEX_DRIVE,)),
    (_control_inputs, (topics.CNS_PLANE_CONTROL,)),
    (_muscle_lengths, (topics.MUSCLE_KINEMATICS,)),
)


def write_torso_report(bag_path: BagSource, out: Union[str, Path],
                       weight: Optional[float] = None) -> list[Path]:
    """Write the torso figures of a run's bag into ``out`` (created if needed).

    Args:
        bag_path: the bag (directory or bare .mcap/.db3) or an opened
            :class:`~neuromuscular_bringup.bag_io.BagContents`.
        out: the folder for the PNGs (existing files of the same names are replaced).
        weight: m g (N) for the weight line of reactions.png; default :func:`default_weight`.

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
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    run = _TorsoRun(bag, default_weight() if weight is None else float(weight))
    written = []
    for draw, needs in FIGURES:
        name = draw.__name__.lstrip("_") + ".png"
        if any(t not in bag.msgtypes for t in needs):
            continue  # not part of this scenario's graph (e.g. no muscles in K ch. 3)
        missing = [t for t in needs if not _has(bag, t)]
        if missing:  # recorded but empty: a partial bag
            _warn(f"{bag.path}: no messages on {', '.join(missing)}; skipping {name}")
        elif draw is _constraint and not _stop_engaged(run):
            continue  # the θ2 stop never engaged: nothing to draw
        else:
            written.append(draw(run, out_dir))
    return written

"""The summary of a run, read from its bag; its sections are chosen by the topics the bag holds.

:func:`summarize` returns a :class:`Summary`: :meth:`Summary.table` is the table ``nmloop``
prints (the numbers of K Table 4.4 and of the K ch. 3/5 results), :meth:`Summary.as_dict` the
``summary.json`` of a run. Its keys (a section is left out when its topic is not in the bag or
holds no message):

=================== ======================================================================
key                 content
=================== ======================================================================
``duration``        s, the last /joint_states stamp
``joints``          /joint_states, per joint: ``final_angle``, ``min_angle``, ``max_angle``
                    (rad), ``max_abs_velocity`` (rad/s); with /reference/joint_states also
                    ``target_angle`` (the joint's last reference sample) and
                    ``overshoot_percent`` = (max θ − θp)/|θp − θ0| × 100 for a rise
                    ((θp − min θ)/… for a fall; ≤ 0: none; null when the reference does not
                    move the joint)
``muscles``         per muscle: ``max_force``, ``steady_force`` (N, last sample; /muscle/state
                    ``force``), ``max_spindle``, ``steady_spindle`` (/reflex/drive
                    ``spindle_output``), ``initial_length``, ``final_length`` (m;
                    /muscle/kinematics ``length``), each when its topic is there
``peak_activity``   /spinal/activity, per fibre ``ia``/``ii``/``ib``: ``rate`` (imp/s),
                    ``segment``, ``time`` (s) of the largest segment activity
``reaction``        /plant/reaction: ``entity`` and ``final``: field (``fx``, ``fy``, ``fz``)
                    → N of the last sample (inertial axes, y up)
``stop``            /plant/constraint: ``entity``, ``max_torque`` (N m), ``contact_fraction``
                    (of the steps), ``contact_switches`` (contact made or lost)
``lyapunov``        /cns/lyapunov: ``V_initial``, ``V_final`` (J), ``max_V_dot`` (W)
``emg_comparison``  /mocap/emg against /muscle/state ``activation`` (P 2.2, P 2.22;
                    :mod:`.emg_comparison`), per EMG channel that maps to muscles of the bag:
                    ``muscles``, ``combine``, ``peak`` (normalized peak cross-correlation),
                    ``lag_s`` (s, > 0: the activation later than the EMG), ``centred_peak``,
                    ``centred_lag_s`` (Pearson variant), ``max_lag_s`` (0.1), ``samples``
``reserve``         /cns/reserve_torques, per coordinate: ``max_abs_reserve``,
                    ``max_abs_muscle`` (N m, /muscle/joint_torques), ``ratio``,
                    ``within_limit`` (ratio ≤ 0.1, P 2.2)
``tracking``        the loop's angles (:mod:`.mocap_loop`), per joint: ``rms_`` and
                    ``max_abs_q1_minus_q0_deg`` (/joint_states − /reference/joint_states) and
                    ``…_q1tilde_minus_q1_deg`` (forward run − /joint_states), deg; only for a
                    motion-capture loop's bag
``run``             the bag's run record (metadata ``custom_data["nmloop.run"]``,
                    :mod:`.isolation`): ``run_id``, ``scenario``, ``case``, ``body``,
                    ``parameters`` (sha256 of the node parameters), ``version`` (git
                    describe), ``domain_id``, ``out``, ``pid``, ``started`` (UTC)
=================== ======================================================================

Before the single summary there were two; their keys map as: ``final_angle``,
``target_angle``, ``overshoot_percent``, ``max_velocity`` → ``joints.<joint>.*`` (the last
renamed ``max_abs_velocity``, as the former ``max_abs_rate``), ``min_angle``/``max_angle`` lists
→ ``joints.<joint>.*``, ``final_reaction`` → ``reaction.final``, ``max_stop_torque`` /
``contact_fraction`` → ``stop.*``, ``V_*`` → ``lyapunov.*``, ``muscles.<m>.final_force`` →
``steady_force``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

import numpy as np

from neuromuscular_common import topics

from .bag_io import (ArraySeries, BagContents, BagError, BagSource, JointSeries, open_bag,
                     read_arrays, read_joint_states)
from .isolation import BAG_METADATA_KEY
from .mocap_loop import emg_comparisons, is_mocap_loop, loop_angles, reserve_use, tracking

#: per-muscle statistics: (topic, field, ((summary key, statistic over time), ...))
MUSCLE_STATISTICS = (
    (topics.MUSCLE_STATE, "force", (("max_force", "max"), ("steady_force", "last"))),
    (topics.REFLEX_DRIVE, "spindle_output", (("max_spindle", "max"), ("steady_spindle", "last"))),
    (topics.MUSCLE_KINEMATICS, "length", (("initial_length", "first"), ("final_length", "last"))),
)
STATISTICS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "max": lambda v: v.max(axis=0), "first": lambda v: v[0], "last": lambda v: v[-1]}
#: table columns: (key, header, format) of the per-joint and the per-muscle tables
JOINT_COLUMNS: tuple[tuple[str, str, Callable[[float], str]], ...] = (
    ("final_angle", "θ end (rad)", "{:+.4f}".format), ("min_angle", "θ min", "{:+.4f}".format),
    ("max_angle", "θ max", "{:+.4f}".format),
    ("max_abs_velocity", "max |θ̇| (rad/s)", "{:.4f}".format),
    ("target_angle", "target", "{:+.4f}".format),
    ("overshoot_percent", "overshoot %", lambda v: f"{max(v, 0.0):.2f}"))  # ≤ 0 printed as 0
MUSCLE_COLUMNS: tuple[tuple[str, str, Callable[[float], str]], ...] = (
    ("max_force", "F max (N)", "{:.2f}".format), ("steady_force", "F ss (N)", "{:.2f}".format),
    ("max_spindle", "MS max", "{:.2e}".format), ("steady_spindle", "MS ss", "{:.2e}".format),
    ("initial_length", "L0 (m)", "{:.4f}".format), ("final_length", "L end (m)", "{:.4f}".format))


@dataclass(frozen=True)
class Summary:
    """The sections of a run's summary (see the module docstring for their keys)."""

    duration: float
    joints: dict[str, dict[str, Optional[float]]]
    muscles: dict[str, dict[str, float]] = field(default_factory=dict)
    peak_activity: dict[str, dict[str, Any]] = field(default_factory=dict)
    reaction: Optional[dict[str, Any]] = None
    stop: Optional[dict[str, Any]] = None
    lyapunov: Optional[dict[str, float]] = None
    emg_comparison: dict[str, dict[str, Any]] = field(default_factory=dict)
    reserve: dict[str, dict[str, Any]] = field(default_factory=dict)
    tracking: dict[str, dict[str, float]] = field(default_factory=dict)
    run: Optional[dict[str, Any]] = None   #: the run record of the bag's metadata (nmloop)

    def table(self) -> str:
        """The printed summary: the run, a joint table, a muscle table, then one line per
        section."""
        lines = []
        if self.run:
            r = self.run
            case = f" case {r['case']}" if r.get("case") else ""
            lines.append(f"run {r.get('run_id')}: {r.get('scenario')}{case} on body "
                         f"{r.get('body') or '?'}, parameters {str(r.get('parameters'))[:19]}, "
                         f"version {r.get('version')}, ROS domain {r.get('domain_id')}")
        lines.append(f"run {self.duration:.3f} s")
        lines += _table("joint", self.joints, JOINT_COLUMNS)
        lines += _table("muscle", self.muscles, MUSCLE_COLUMNS)
        for kind, peak in self.peak_activity.items():
            lines.append(f"peak {kind:<3} segment activity {peak['rate']:8.2f} imp/s in "
                         f"{peak['segment']} at {peak['time']:.3f} s")
        if self.reaction is not None:
            values = ", ".join(f"{k} {v:+.4f}" for k, v in self.reaction["final"].items())
            lines.append(f"final {self.reaction['entity']} reaction {values} N "
                         "(inertial axes, y up)")
        if self.stop is not None:
            s = self.stop
            lines.append(f"{s['entity']}: max stop torque {s['max_torque']:.2f} N m, in contact "
                         f"{100 * s['contact_fraction']:.0f} % of the steps, "
                         f"{s['contact_switches']} contact switches")
        if self.lyapunov is not None:
            v = self.lyapunov
            lines.append(f"V {v['V_initial']:.4f} → {v['V_final']:.3e} J, "
                         f"max V̇ {v['max_V_dot']:.3e} W")
        for joint, row in self.tracking.items():
            parts = [f"{label} rms {row[f'rms_{key}_deg']:.2f}° (max {row[f'max_abs_{key}_deg']:.2f}°)"
                     for key, label in (("q1_minus_q0", "q¹ − q⁰"),
                                        ("q1tilde_minus_q1", "q̃¹ − q¹"))
                     if f"rms_{key}_deg" in row]
            lines.append(f"tracking {joint}: " + ", ".join(parts))
        for joint, row in self.reserve.items():
            muscle = ("" if row["max_abs_muscle"] is None else
                      f" vs muscle {row['max_abs_muscle']:.3f} N m")
            ratio = "" if row["ratio"] is None else (
                f", ratio {row['ratio']:.3f} ({'within' if row['within_limit'] else 'BEYOND'} 0.1)")
            lines.append(f"reserve {joint}: max |τ| {row['max_abs_reserve']:.3f} N m{muscle}{ratio}")
        for channel, row in self.emg_comparison.items():
            lines.append(f"EMG {channel} vs {'+'.join(row['muscles'])}: peak xcorr "
                         f"{row['peak']:.3f} at lag {1e3 * row['lag_s']:+.0f} ms (centred "
                         f"{row['centred_peak']:.3f} at {1e3 * row['centred_lag_s']:+.0f} ms; P 2.22)")
        return "\n".join(lines)

    def as_dict(self) -> dict[str, Any]:
        """The summary.json: every section present, keys as in the module docstring."""
        sections = {"muscles": self.muscles, "peak_activity": self.peak_activity,
                    "reaction": self.reaction, "stop": self.stop, "lyapunov": self.lyapunov,
                    "emg_comparison": self.emg_comparison, "reserve": self.reserve,
                    "tracking": self.tracking, "run": self.run}
        return {"duration": self.duration, "joints": self.joints,
                **{k: v for k, v in sections.items() if v}}


def _table(kind: str, rows: dict[str, dict[str, Any]],
           columns: tuple[tuple[str, str, Callable[[float], str]], ...]) -> list[str]:
    """Rows of entities × the columns any of them has ("—" where a value is missing)."""
    used = [c for c in columns if any(row.get(c[0]) is not None for row in rows.values())]
    if not used:
        return []
    first = max(len(kind), *(len(name) for name in rows)) + 2
    widths = [max(len(header), 9) + 2 for _, header, _ in used]
    lines = [f"{kind:<{first}}" + "".join(f"{h:>{w}}" for (_, h, _), w in zip(used, widths))]
    for name, row in rows.items():
        cells = ("—" if row.get(key) is None else fmt(row[key]) for key, _, fmt in used)
        lines.append(f"{name:<{first}}" + "".join(f"{c:>{w}}" for c, w in zip(cells, widths)))
    return lines


def _overshoot(theta: np.ndarray, target: float) -> Optional[float]:
    """Overshoot beyond ``target`` in % of the commanded change; None if there is none."""
    span = abs(target - theta[0])
    if span == 0.0:
        return None
    beyond = np.max(theta) - target if target >= theta[0] else target - np.min(theta)
    return float(beyond / span * 100.0)


def _joints(bag: BagContents) -> tuple[float, dict[str, dict[str, Optional[float]]]]:
    state = read_joint_states(bag, topics.JOINT_STATES)
    reference = (read_joint_states(bag, topics.REFERENCE_JOINT_STATES)
                 if bag.has_messages(topics.REFERENCE_JOINT_STATES) else None)
    joints = {}
    for j, name in enumerate(state.names):
        theta = state.position[:, j]
        row: dict[str, Optional[float]] = {
            "final_angle": float(theta[-1]), "min_angle": float(theta.min()),
            "max_angle": float(theta.max()),
            "max_abs_velocity": float(np.abs(state.velocity[:, j]).max())}
        if reference is not None and name in reference.names:
            target = float(reference.position[-1, reference.names.index(name)])
            row.update(target_angle=target, overshoot_percent=_overshoot(theta, target))
        joints[name] = row
    return float(state.times_s[-1]), joints


def _read(bag: BagContents, topic: str) -> Optional[ArraySeries]:
    """A stamped-array topic of the bag; None if it is absent or holds no message."""
    return read_arrays(bag, topic) if bag.has_messages(topic) else None


def _field(bag: BagContents, series: ArraySeries, topic: str, name: str) -> np.ndarray:
    """(T, n) values of one field of ``topic``; :class:`BagError` if it has no such field."""
    if name not in series.fields:
        raise BagError(f"{bag.path}: topic {topic} has no field {name!r} "
                       f"(fields: {list(series.fields)})")
    return series.values[:, :, series.fields.index(name)]


def _muscles(bag: BagContents) -> dict[str, dict[str, float]]:
    """:data:`MUSCLE_STATISTICS` of every muscle, for the topics and fields the bag has."""
    muscles: dict[str, dict[str, float]] = {}
    for topic, name, statistics in MUSCLE_STATISTICS:
        series = _read(bag, topic)
        if series is None or name not in series.fields:
            continue
        values = _field(bag, series, topic, name)
        for key, statistic in statistics:
            for muscle, value in zip(series.entities, STATISTICS[statistic](values)):
                muscles.setdefault(muscle, {})[key] = float(value)
    return muscles


def _peak_activity(bag: BagContents) -> dict[str, dict[str, Any]]:
    spinal = _read(bag, topics.SPINAL_ACTIVITY)
    if spinal is None:
        return {}
    peaks = {}
    for kind in topics.AFFERENT_TYPES:
        activity = _field(bag, spinal, topics.SPINAL_ACTIVITY, kind)
        t, j = np.unravel_index(int(np.argmax(activity)), activity.shape)
        peaks[kind] = {"rate": float(activity[t, j]), "segment": spinal.entities[j],
                       "time": float(spinal.times_s[t])}
    return peaks


def _reaction(bag: BagContents) -> Optional[dict[str, Any]]:
    reaction = _read(bag, topics.PLANT_REACTION)
    if reaction is None:
        return None
    return {"entity": reaction.entities[0],
            "final": {f: float(v) for f, v in zip(reaction.fields, reaction.values[-1, 0])}}


def _stop(bag: BagContents) -> Optional[dict[str, Any]]:
    stop = _read(bag, topics.PLANT_CONSTRAINT)
    if stop is None:
        return None
    contact = _field(bag, stop, topics.PLANT_CONSTRAINT, "in_contact")[:, 0] > 0.5
    return {"entity": stop.entities[0],
            "max_torque": float(_field(bag, stop, topics.PLANT_CONSTRAINT, "torque").max()),
            "contact_fraction": float(contact.mean()),
            "contact_switches": int(np.count_nonzero(np.diff(contact.astype(int))))}


def _lyapunov(bag: BagContents) -> Optional[dict[str, float]]:
    lyapunov = _read(bag, topics.CNS_LYAPUNOV)
    if lyapunov is None:
        return None
    v = _field(bag, lyapunov, topics.CNS_LYAPUNOV, "V")[:, 0]
    v_dot = _field(bag, lyapunov, topics.CNS_LYAPUNOV, "V_dot")[:, 0]
    return {"V_initial": float(v[0]), "V_final": float(v[-1]), "max_V_dot": float(v_dot.max())}


def summarize(bag_path: BagSource, forward: Optional[BagSource] = None,
              emg_mapping: Optional[str] = None) -> Summary:
    """The summary of a run's bag (a path or an opened
    :class:`~neuromuscular_bringup.bag_io.BagContents`); ``forward``: the forward-dynamics
    run's bag (q̃¹), ``emg_mapping``: the EMG channel → muscles YAML (default: shipped).

    Raises:
        BagError: the bag cannot be read or has no (or an empty) /joint_states.
    """
    bag = bag_path if isinstance(bag_path, BagContents) else open_bag(bag_path)
    bag.require_messages(topics.JOINT_STATES)
    duration, joints = _joints(bag)
    q_forward: Optional[JointSeries] = None
    if forward is not None:
        fwd = forward if isinstance(forward, BagContents) else open_bag(forward)
        fwd.require_messages(topics.JOINT_STATES)
        q_forward = read_joint_states(fwd, topics.JOINT_STATES)
    loop = is_mocap_loop(bag, q_forward)
    return Summary(duration=duration, joints=joints, muscles=_muscles(bag),
                   peak_activity=_peak_activity(bag), reaction=_reaction(bag), stop=_stop(bag),
                   lyapunov=_lyapunov(bag),
                   emg_comparison={c.channel: c.as_dict()
                                   for c in emg_comparisons(bag, emg_mapping)},
                   reserve=reserve_use(bag),
                   tracking=tracking(loop_angles(bag, q_forward)) if loop else {},
                   run=run_record(bag))


def run_record(bag: BagContents) -> Optional[dict[str, Any]]:
    """The run record nmloop's recorder wrote into the bag's metadata (``custom_data``,
    :data:`.isolation.BAG_METADATA_KEY`), None for a bag without one."""
    text = bag.custom_data.get(BAG_METADATA_KEY)
    if not text:
        return None
    try:
        record = json.loads(text)
    except ValueError:
        raise BagError(f"{bag.path}: metadata custom_data[{BAG_METADATA_KEY!r}] is not JSON") from None
    return record if isinstance(record, dict) else None

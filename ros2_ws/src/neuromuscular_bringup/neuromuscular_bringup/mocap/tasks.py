"""Generated macaque tasks: Vicon-like marker data from chosen sigmoidal joint trajectories
(P Appendix C; P 2.2 "Tasks"; issue "From motion capture to spinal maps", item 2).

The seed's recordings are not public, so a task is *data*: a YAML file
(``models/macaque-arm/tasks/*.yaml``) of per-joint sigmoidal segments and named phases::

    name: centre-out
    model: macaque-arm/macaque-arm.osim     # whose coordinates and markers (find_model_file)
    rate_hz: 100                            # frame rate; frames k = 0 .. round(duration·rate)
    duration_s: 1.0
    phases:                                 # contiguous, from 0 to duration_s
      - {name: preparation, start_s: 0.0, end_s: 0.5}
      - {name: reaching, start_s: 0.5, end_s: 1.0}
    joints:                                 # every coordinate of the model, degrees
      shoulder_flexion:
        start_deg: 15                       # the angle before the first segment
        segments:                           # in time order, not overlapping
          - {end_deg: 40, onset_s: 0.5, duration_s: 0.4, phase: reaching}
      wrist_flexion: {start_deg: 0}         # no segment: held
    locked: [wrist_flexion]                 # held joints (checked: no segment)
    capture: {noise_mm: 0.5, gaps: 3, gap_frames: 5}   # defaults of the generator

A segment goes from the previous angle (``start_deg`` for the first) to ``end_deg`` along the
project's sigmoid (:class:`arm_dynamics.prescribed.Sigmoid`: a logistic covering 5 % to 95 %
of the change between ``onset_s`` and ``onset_s + duration_s``; bell-shaped velocity, P 2.3.1);
a joint's angle is ``start`` plus the sum of its segments' logistics. ``phase`` (optional)
names the phase that must contain [onset, onset + duration]. Angles must be inside the model's
joint limits (P Table A.1).

Generation (:func:`generate`), deterministic given the seed:

1. angles q(t) (T, n) rad, t = k / rate_hz;
2. the model's markers x(q) (P C.4, here the Pinocchio marker frames of
   :mod:`arm_dynamics.rigid_body`), (T, m, 3) m, model frame;
3. the inverse of P 2.12-2.13 (:meth:`.frames.FrameTransform.inverse`, the seed's matrix and
   offset): x_Vicon = 1e3 Rᵀ (x_model − offset), mm, Vicon axes;
4. Gaussian measurement noise, σ per axis (mm), every marker and frame
   (``numpy.random.default_rng(seed).normal``);
5. gaps: ``gaps`` runs of ``gap_frames`` frames set to NaN, each on a different marker, at
   starts drawn from the same generator inside [GAP_MARGIN, T − GAP_MARGIN − gap_frames];
6. written as TRC (mm, OpenSim's marker text; NaN as an empty field) or C3D (``ezc3d``,
   float32 mm; a missing point has residual −1), and the generating angles as an OpenSim
   ``.mot`` (degrees) beside it (:func:`angles_path`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .frames import FrameTransform
from .recording import MocapError

#: Default measurement noise, mm (σ per axis): Vicon reconstructions are quoted at sub-mm
#: accuracy (residuals of 0.1-1 mm); 0.5 mm is the middle of that range.
DEFAULT_NOISE_MM = 0.5
#: Default gaps: 3 runs of 5 frames (0.05 s at 100 Hz, half the importer's 0.1 s limit).
DEFAULT_GAPS = 3
DEFAULT_GAP_FRAMES = 5
#: Frames kept free of gaps at both ends (a gap there would be held, not spline-filled).
GAP_MARGIN = 5
#: Decimals of a millimetre in the TRC (1e-6 mm).
TRC_DECIMALS = 6
TASK_KEYS = ("name", "description", "model", "rate_hz", "duration_s", "phases", "joints",
             "locked", "capture")
TASKS_DIR = "macaque-arm/tasks"


@dataclass(frozen=True)
class Segment:
    """One sigmoidal change of a joint: to ``end`` rad, 5-95 % between onset and onset + duration (s)."""

    end: float
    onset_s: float
    duration_s: float
    phase: str | None = None


@dataclass(frozen=True)
class JointPlan:
    """A joint's angle before any segment (rad) and its segments in time order."""

    start: float
    segments: tuple[Segment, ...] = ()


@dataclass(frozen=True)
class Phase:
    name: str
    start_s: float
    end_s: float


@dataclass(frozen=True)
class Task:
    """A parsed task file (module docstring). ``joints`` in the model's coordinate order."""

    path: str
    name: str
    model: str
    rate_hz: float
    duration_s: float
    phases: tuple[Phase, ...]
    joints: dict[str, JointPlan]
    locked: tuple[str, ...] = ()
    noise_mm: float = DEFAULT_NOISE_MM
    gaps: int = DEFAULT_GAPS
    gap_frames: int = DEFAULT_GAP_FRAMES
    description: str = ""

    @property
    def n_frames(self) -> int:
        return int(round(self.duration_s * self.rate_hz)) + 1

    @property
    def times_s(self) -> np.ndarray:
        """(T,) s, k / rate_hz."""
        return np.arange(self.n_frames) / self.rate_hz

    def phase(self, name: str) -> Phase:
        for p in self.phases:
            if p.name == name:
                return p
        raise KeyError(f"{self.path}: no phase {name!r} (phases: {[p.name for p in self.phases]})")


def _number(value: Any, where: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MocapError(f"{where}: {value!r} is not a number")
    if positive and not value > 0:
        raise MocapError(f"{where}: {value!r} must be > 0")
    return float(value)


def _known(d: Any, keys: tuple[str, ...], where: str) -> dict:
    if not isinstance(d, dict):
        raise MocapError(f"{where}: expected a mapping, got {d!r}")
    unknown = sorted(set(d) - set(keys))
    if unknown:
        raise MocapError(f"{where}: unknown key(s) {unknown} (known: {list(keys)})")
    return d


def parse_task(data: Any, path: str, coordinates: tuple[str, ...], lower: np.ndarray,
               upper: np.ndarray) -> Task:
    """Validate a task document against the model's coordinates and limits (rad).

    Raises :class:`MocapError` naming the file and the key at fault."""
    d = _known(data, TASK_KEYS, path)
    for key in ("name", "model", "rate_hz", "duration_s", "phases", "joints"):
        if key not in d:
            raise MocapError(f"{path}: missing key {key!r}")
    rate = _number(d["rate_hz"], f"{path}: rate_hz", positive=True)
    duration = _number(d["duration_s"], f"{path}: duration_s", positive=True)
    if not isinstance(d["phases"], list) or not d["phases"]:
        raise MocapError(f"{path}: phases must be a non-empty list")
    phases = []
    t = 0.0
    for i, p in enumerate(d["phases"]):
        w = f"{path}: phases[{i}]"
        p = _known(p, ("name", "start_s", "end_s"), w)
        ph = Phase(str(p.get("name", "")), _number(p.get("start_s"), f"{w}: start_s"),
                   _number(p.get("end_s"), f"{w}: end_s"))
        if not ph.name or abs(ph.start_s - t) > 1e-9 or not ph.end_s > ph.start_s:
            raise MocapError(f"{w}: phases are named, contiguous and increasing from 0 "
                             f"(expected start_s {t:g} < end_s), got {p!r}")
        phases.append(ph)
        t = ph.end_s
    if abs(t - duration) > 1e-9:
        raise MocapError(f"{path}: the phases end at {t:g} s, duration_s is {duration:g} s")
    names = [p.name for p in phases]
    joints_d = _known(d["joints"], coordinates, f"{path}: joints")
    missing = [c for c in coordinates if c not in joints_d]
    if missing:
        raise MocapError(f"{path}: joints: no plan for {missing} (every coordinate of "
                         f"{d['model']}: {list(coordinates)})")
    joints: dict[str, JointPlan] = {}
    for j, c in enumerate(coordinates):
        w = f"{path}: joints/{c}"
        jd = _known(joints_d[c], ("start_deg", "segments"), w)
        angle = math.radians(_number(jd.get("start_deg"), f"{w}: start_deg"))
        segs = []
        free_from = 0.0
        for k, s in enumerate(jd.get("segments") or []):
            ws = f"{w}: segments[{k}]"
            s = _known(s, ("end_deg", "onset_s", "duration_s", "phase"), ws)
            seg = Segment(math.radians(_number(s.get("end_deg"), f"{ws}: end_deg")),
                          _number(s.get("onset_s"), f"{ws}: onset_s"),
                          _number(s.get("duration_s"), f"{ws}: duration_s", positive=True),
                          s.get("phase"))
            if seg.onset_s < free_from - 1e-9 or seg.onset_s + seg.duration_s > duration + 1e-9:
                raise MocapError(f"{ws}: [{seg.onset_s:g}, {seg.onset_s + seg.duration_s:g}] s "
                                 f"must start after the previous segment ({free_from:g} s) and "
                                 f"end by duration_s ({duration:g} s)")
            if seg.phase is not None:
                if seg.phase not in names:
                    raise MocapError(f"{ws}: phase {seg.phase!r} is not one of {names}")
                ph = phases[names.index(seg.phase)]
                if seg.onset_s < ph.start_s - 1e-9 or seg.onset_s + seg.duration_s > ph.end_s + 1e-9:
                    raise MocapError(f"{ws}: [{seg.onset_s:g}, {seg.onset_s + seg.duration_s:g}] s "
                                     f"is not inside phase {ph.name} [{ph.start_s:g}, {ph.end_s:g}] s")
            free_from = seg.onset_s + seg.duration_s
            segs.append(seg)
        for a in (angle, *(s.end for s in segs)):
            if not lower[j] <= a <= upper[j]:
                raise MocapError(f"{w}: {math.degrees(a):g}° is outside the joint limits "
                                 f"[{math.degrees(lower[j]):g}, {math.degrees(upper[j]):g}]° "
                                 "(P Table A.1)")
        joints[c] = JointPlan(angle, tuple(segs))
    locked = tuple(d.get("locked") or ())
    for c in locked:
        if c not in joints or joints[c].segments:
            raise MocapError(f"{path}: locked joint {c!r} must be a coordinate without segments")
    cap = _known(d.get("capture") or {}, ("noise_mm", "gaps", "gap_frames"), f"{path}: capture")
    noise = _number(cap.get("noise_mm", DEFAULT_NOISE_MM), f"{path}: capture/noise_mm")
    gaps, gap_frames = cap.get("gaps", DEFAULT_GAPS), cap.get("gap_frames", DEFAULT_GAP_FRAMES)
    for key, v in (("gaps", gaps), ("gap_frames", gap_frames)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise MocapError(f"{path}: capture/{key} = {v!r} must be an integer ≥ 0")
    if noise < 0:
        raise MocapError(f"{path}: capture/noise_mm = {noise} must be ≥ 0")
    return Task(path, str(d["name"]), str(d["model"]), rate, duration, tuple(phases), joints,
                locked, noise, gaps, gap_frames, str(d.get("description", "")).strip())


def task_file(task: str | Path) -> Path:
    """A task file by path, or by name in ``models/macaque-arm/tasks/`` (NAME.yaml)."""
    from arm_dynamics.skeleton import find_model_file

    p = Path(task)
    if p.suffix in (".yaml", ".yml") or p.exists():
        if not p.is_file():
            raise MocapError(f"{p}: no such task file")
        return p
    try:
        return find_model_file(f"{TASKS_DIR}/{task}.yaml")
    except FileNotFoundError:
        raise MocapError(f"no task {task!r} (a task file, or a name in models/{TASKS_DIR}/)") from None


def load_task(task: str | Path):
    """(Task, RigidBody of its model): read, validated against the model's coordinates/limits."""
    from arm_dynamics.inverse_kinematics import coordinate_limits
    from arm_dynamics.osim import load_osim
    from arm_dynamics.rigid_body import from_osim
    from arm_dynamics.skeleton import find_model_file

    path = task_file(task)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise MocapError(f"{path}: not valid YAML: {exc}") from None
    model = (data or {}).get("model") if isinstance(data, dict) else None
    if not isinstance(model, str):
        raise MocapError(f"{path}: 'model' must name the model file (e.g. macaque-arm/macaque-arm.osim)")
    try:
        rb = from_osim(load_osim(find_model_file(model)))
    except FileNotFoundError as exc:
        raise MocapError(f"{path}: model: {exc}") from None
    lo, hi = coordinate_limits(rb)
    return parse_task(data, str(path), rb.coordinate_names, lo, hi), rb


def joint_angles(task: Task, times_s: np.ndarray | None = None) -> np.ndarray:
    """q(t), (T, n) rad in the task's joint order: start + Σ segments' logistics (module doc)."""
    from arm_dynamics.prescribed import SIGMOID_SPAN

    t = task.times_s if times_s is None else np.asarray(times_s, dtype=np.float64)
    q = np.empty((t.size, len(task.joints)))
    for j, plan in enumerate(task.joints.values()):
        q[:, j] = plan.start
        previous = plan.start
        for s in plan.segments:
            x = (t - s.onset_s - 0.5 * s.duration_s) * (SIGMOID_SPAN / s.duration_s)
            q[:, j] += (s.end - previous) * 0.5 * (1.0 + np.tanh(0.5 * x))   # logistic σ(x)
            previous = s.end
    return q


def markers_model(rb, q: np.ndarray) -> np.ndarray:
    """(T, m, 3) m, model frame: the model's markers (``rb.markers`` order) at each q (T, n)."""
    from arm_dynamics.rigid_body import marker_positions

    return np.array([marker_positions(rb, qk) for qk in np.asarray(q, dtype=np.float64)])


def model_to_vicon_mm(x_model_m: np.ndarray, frame: FrameTransform | None = None) -> np.ndarray:
    """The inverse of P 2.12-2.13: (..., 3) m model frame → (..., 3) mm Vicon axes."""
    return 1e3 * (frame or FrameTransform.p212()).inverse(x_model_m)


def gap_plan(n_frames: int, n_markers: int, gaps: int, gap_frames: int,
             rng: np.random.Generator) -> list[tuple[int, int, int]]:
    """``gaps`` (marker, start, stop) runs of ``gap_frames`` frames, distinct markers, starts
    uniform in [GAP_MARGIN, n_frames − GAP_MARGIN − gap_frames]."""
    if gaps == 0 or gap_frames == 0:
        return []
    last = n_frames - GAP_MARGIN - gap_frames
    if gaps > n_markers or last < GAP_MARGIN:
        raise MocapError(f"{gaps} gaps of {gap_frames} frames do not fit {n_markers} markers × "
                         f"{n_frames} frames (one gap per marker, {GAP_MARGIN} frames from the ends)")
    markers = rng.choice(n_markers, size=gaps, replace=False)
    starts = rng.integers(GAP_MARGIN, last + 1, size=gaps)
    return [(int(m), int(s), int(s) + gap_frames) for m, s in zip(markers, starts)]


@dataclass(frozen=True)
class Generated:
    """A generated capture: markers (T, m, 3) mm Vicon frame with noise and NaN gaps, and truth."""

    task: Task
    marker_names: tuple[str, ...]
    times_s: np.ndarray
    angles: np.ndarray
    markers_mm: np.ndarray
    gaps: list[tuple[int, int, int]] = field(default_factory=list)
    noise_mm: float = 0.0
    seed: int = 0


def synthesize(task: Task, rb, noise_mm: float | None = None, seed: int = 0,
               gaps: int | None = None, gap_frames: int | None = None) -> Generated:
    """Steps 1-5 of the module docstring (None: the task's capture defaults)."""
    noise = task.noise_mm if noise_mm is None else float(noise_mm)
    if not noise >= 0:
        raise MocapError(f"--noise-mm {noise_mm} must be ≥ 0 (mm)")
    rng = np.random.default_rng(seed)
    q = joint_angles(task)
    x = model_to_vicon_mm(markers_model(rb, q))
    if noise > 0:
        x = x + rng.normal(0.0, noise, x.shape)
    plan = gap_plan(x.shape[0], x.shape[1], task.gaps if gaps is None else gaps,
                    task.gap_frames if gap_frames is None else gap_frames, rng)
    for m, a, b in plan:
        x[a:b, m] = np.nan
    return Generated(task, tuple(rb.markers), task.times_s, q, x, plan, noise, seed)


def angles_path(out: str | Path) -> Path:
    """Where the generating angles of capture ``out`` go: ``<out without suffix>.mot``."""
    return Path(out).with_suffix(".mot")


def write_trc(path: str | Path, names: tuple[str, ...], rate_hz: float, x_mm: np.ndarray) -> None:
    """OpenSim TRC (tab-separated, mm, frames numbered from 1, NaN as empty fields)."""
    path = Path(path)
    n_frames, n = x_mm.shape[:2]
    lines = ["\t".join(["PathFileType", "4", "(X/Y/Z)", path.name]),
             "\t".join(["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units",
                        "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"]),
             "\t".join([f"{rate_hz:g}", f"{rate_hz:g}", str(n_frames), str(n), "mm",
                        f"{rate_hz:g}", "1", str(n_frames)]),
             "\t".join(["Frame#", "Time"] + [v for name in names for v in (name, "", "")]),
             "\t".join(["", ""] + [f"{a}{i + 1}" for i in range(n) for a in "XYZ"])]
    for k in range(n_frames):
        vals = ["" if not math.isfinite(v) else f"{v:.{TRC_DECIMALS}f}" for v in x_mm[k].ravel()]
        lines.append("\t".join([str(k + 1), f"{k / rate_hz:.6f}"] + vals))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_c3d(path: str | Path, names: tuple[str, ...], rate_hz: float, x_mm: np.ndarray) -> None:
    """C3D with ``ezc3d`` (float32 mm; a missing point: NaN coordinates, residual −1)."""
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate_hz]
    c["parameters"]["POINT"]["LABELS"]["value"] = list(names)
    pts = np.ones((4, len(names), x_mm.shape[0]))
    pts[:3] = np.transpose(x_mm, (2, 1, 0))
    c["data"]["points"] = pts
    missing = ~np.all(np.isfinite(x_mm), axis=2).T                     # (m, T)
    residuals = np.where(missing, -1.0, 0.0)[None]
    c["data"]["meta_points"] = {"residuals": residuals,
                                "camera_masks": np.zeros((7, len(names), x_mm.shape[0]), dtype=bool)}
    c.add_parameter("POINT", "UNITS", ["mm"])
    c.write(str(path))


def write_angles(path: str | Path, names: tuple[str, ...], times_s: np.ndarray,
                 q_rad: np.ndarray, rotational: np.ndarray | None = None) -> None:
    """OpenSim storage (.mot): time and one column per coordinate, inDegrees=yes — a rotational
    coordinate in degrees, a translational one (``rotational`` False) in m, as OpenSim's
    storage files hold them (default: every coordinate rotational)."""
    path = Path(path)
    head = [path.stem, "version=1", f"nRows={len(times_s)}", f"nColumns={len(names) + 1}",
            "inDegrees=yes", "endheader", "\t".join(["time", *names])]
    scale = np.where(np.ones(len(names), bool) if rotational is None else np.asarray(rotational),
                     180.0 / np.pi, 1.0)
    rows = ["\t".join([f"{t:.6f}"] + [f"{v:.10f}" for v in np.asarray(q) * scale])
            for t, q in zip(times_s, q_rad)]
    path.write_text("\n".join(head + rows) + "\n", encoding="utf-8")


def read_angles(path: str | Path) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(names, times (T,) s, angles (T, n) rad) of a .mot written by :func:`write_angles`."""
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    try:
        end = lines.index("endheader")
    except ValueError:
        raise MocapError(f"{path}: not an OpenSim storage file (no 'endheader' line)") from None
    if "inDegrees=yes" not in lines[:end]:
        raise MocapError(f"{path}: angles must be in degrees (inDegrees=yes)")
    names = tuple(lines[end + 1].split("\t")[1:])
    data = np.array([[float(v) for v in line.split("\t")] for line in lines[end + 2:] if line])
    return names, data[:, 0], np.radians(data[:, 1:])


def generate(task: str | Path, out: str | Path, noise_mm: float | None = None, seed: int = 0,
             gaps: int | None = None) -> dict:
    """``nmloop generate TASK --out FILE``: write the capture (``.trc`` or ``.c3d``) and the
    generating angles (:func:`angles_path`); returns a summary. Refuses to overwrite."""
    out = Path(out)
    if out.suffix.lower() not in (".trc", ".c3d"):
        raise MocapError(f"{out}: the capture is written as .trc or .c3d")
    for p in (out, angles_path(out)):
        if p.exists():
            raise MocapError(f"{p} exists already; not overwriting (choose a new --out)")
    t, rb = load_task(task)
    g = synthesize(t, rb, noise_mm, seed, gaps)
    (write_trc if out.suffix.lower() == ".trc" else write_c3d)(out, g.marker_names, t.rate_hz,
                                                              g.markers_mm)
    write_angles(angles_path(out), tuple(t.joints), g.times_s, g.angles)
    return {"task": t.path, "out": str(out), "angles": str(angles_path(out)),
            "frames": t.n_frames, "rate_hz": t.rate_hz, "markers": len(g.marker_names),
            "noise_mm": g.noise_mm, "seed": seed,
            "gaps": [f"{g.marker_names[m]}: frames {a + 1}-{b} ({b - a} frames)" for m, a, b in g.gaps]}

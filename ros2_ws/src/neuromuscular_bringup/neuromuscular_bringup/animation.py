"""An animated GIF of an arm run: the skeleton as a stick figure, the muscles as lines through
their path points coloured by activation (ROS-free: Pinocchio, matplotlib, Pillow).

Geometry (:func:`arm_geometry`) comes from the body's own model, the one its plant runs: the
``.osim`` file of a body with plant kind ``osim_skeleton`` (``plant.parameters.model_file``),
read by :mod:`arm_dynamics.osim` and built into Pinocchio by :func:`arm_dynamics.rigid_body.from_osim`
(the URDF's links are the OpenSim bodies, frames = body frames). At each frame's q:

* the stick figure joins the origins of the bodies along each joint (parent → child, the
  shoulder at the scapula's origin, the elbow at ulna1's, the wrist at radius1's ...), and the
  hand is drawn to twice its centre of mass from its origin (≈ its length; P ch. 2 puts the
  hand CoM at ≈ 38 % of it);
* a muscle is the polyline through its path points (OpenSim ``PathPoint`` fixed on a body;
  a ``ConditionalPathPoint`` only while its coordinate is in range), placed by the body frames.
  **Wrapping surfaces are ignored in the drawing** (the lengths the muscles use are the fitted
  surrogates of the wrapped paths, :mod:`muscle_model.path_surrogate`; only the picture
  cuts corners), and so are moving path points (the reader has none);
* the colour of a muscle is its /muscle/state ``activation`` at the frame's time, on a scale
  from 0 to the run's largest activation (colour bar).

Two views side by side, in the model frame (y up): side (x, y) and front (z, y). Frames are
taken every 1/``fps`` s of sim time (the nearest recorded sample, no interpolation), drawn by
matplotlib (the static axes once, the moving artists blitted per frame) and written by Pillow
(what matplotlib's ``PillowWriter`` uses) at ``fps`` frames per wall second: real time.

The body of a bag (:func:`bag_body`): ``--body`` if given, else the ``body`` parameter in the
run's ``params/`` next to the bag (what ``nmloop run`` writes), else the one shipped body
whose joints (and muscles) are the bag's /joint_states (and /muscle/state) names.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from PIL import Image  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from neuromuscular_common import topics  # noqa: E402
from neuromuscular_common.body import Body, available_bodies, load_body  # noqa: E402

from .bag_io import BagContents, BagError, BagSource, open_bag, read_arrays, read_joint_states  # noqa: E402

DEFAULT_FPS = 20.0
VIEWS = (("side view (x, y)", 0, 1), ("front view (z, y)", 2, 1))  #: (title, horizontal, vertical axis)
CMAP = "plasma"


@dataclass
class _PathPoint:
    body: str
    location: np.ndarray
    coordinate: Optional[str] = None
    range: Optional[tuple[float, float]] = None


@dataclass
class ArmGeometry:
    """What is drawn of a body: its Pinocchio model, the stick figure's body chain and every
    muscle's path points (see the module docstring)."""

    rigid_body: Any                         #: arm_dynamics.rigid_body.RigidBody
    coordinates: tuple[str, ...]
    bones: tuple[tuple[str, str], ...]      #: (parent body, child body) per joint
    tip: Optional[tuple[str, np.ndarray]]   #: (last body, end point in its frame, m)
    muscles: dict[str, list[_PathPoint]]

    def frames(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Body name → X_G,body (4×4) at q (rad, coordinate order)."""
        import pinocchio as pin

        rb = self.rigid_body
        pin.framesForwardKinematics(rb.model, rb.data, rb.to_pin(np.asarray(q, dtype=float)))
        out = {}
        for parent, child in self.bones:
            for name in (parent, child):
                if name not in out:
                    out[name] = rb.data.oMf[rb.model.getFrameId(name, pin.FrameType.BODY)].homogeneous
        for points in self.muscles.values():
            for p in points:
                if p.body not in out:
                    out[p.body] = rb.data.oMf[rb.model.getFrameId(p.body, pin.FrameType.BODY)].homogeneous
        return out

    def pose(self, q: np.ndarray, muscles: Sequence[str]) -> tuple[np.ndarray, list[np.ndarray]]:
        """(bone segments (B, 2, 3), one (k, 3) polyline per muscle of ``muscles``), m."""
        x = self.frames(q)
        values = dict(zip(self.coordinates, q))
        bones = [(x[p][:3, 3], x[c][:3, 3]) for p, c in self.bones]
        if self.tip is not None:
            body, end = self.tip
            bones.append((x[body][:3, 3], x[body][:3, :3] @ end + x[body][:3, 3]))
        lines = []
        for name in muscles:
            pts = [x[p.body][:3, :3] @ p.location + x[p.body][:3, 3] for p in self.muscles[name]
                   if p.coordinate is None or p.range[0] <= values[p.coordinate] <= p.range[1]]
            lines.append(np.array(pts))
        return np.array(bones), lines


def arm_geometry(body: Body) -> ArmGeometry:
    """The drawing geometry of a body whose plant is an OpenSim skeleton (module docstring).

    Raises:
        BagError: the body's plant is not ``osim_skeleton`` (nothing to draw it from).
    """
    from arm_dynamics.osim import load_osim
    from arm_dynamics.rigid_body import from_osim
    from arm_dynamics.skeleton import find_model_file

    if body.plant.kind != "osim_skeleton" or "model_file" not in body.plant.parameters:
        raise BagError(f"body {body.name!r} ({body.path}): plant kind {body.plant.kind!r} has no "
                       "OpenSim model to draw; the animation needs plant kind osim_skeleton")
    model = load_osim(find_model_file(body.plant.parameters["model_file"]))
    rb = from_osim(model)
    bones = tuple((j.parent_body, j.child_body) for j in model.joints
                  if j.parent_body != model.ground)
    children = {c for _, c in bones}
    parents = {p for p, _ in bones}
    leaves = [c for c in children if c not in parents]
    tip = None
    if leaves:
        leaf = model.body(leaves[-1])
        if np.linalg.norm(leaf.mass_center) > 0.0:
            tip = (leaf.name, 2.0 * np.asarray(leaf.mass_center, dtype=float))
    by_name = {m.name: m for m in model.muscles}
    muscles = {name: [_PathPoint(p.body, np.asarray(p.location, dtype=float), p.coordinate,
                                 p.range) for p in by_name[name].path_points]
               for name in body.muscle_names if name in by_name}
    return ArmGeometry(rb, model.coordinate_names, bones, tip, muscles)


def _params_body(bag_path: Path) -> Optional[str]:
    """The ``body`` parameter in the run directory's params/*.yaml next to a bag, if any."""
    params = bag_path.resolve().parent / "params"
    for path in sorted(params.glob("*.yaml")) if params.is_dir() else ():
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError:
            continue
        for node in data.values():
            body = (node or {}).get("ros__parameters", {}).get("body")
            if body:
                return str(body)
    return None


def bag_body(bag: BagContents, body: Optional[str] = None) -> Body:
    """The body a bag was run with (module docstring: --body, params/, or the unique match)."""
    name = body or _params_body(bag.path)
    if name:
        return load_body(name)
    joints = read_joint_states(bag, topics.JOINT_STATES).names
    muscles = (read_arrays(bag, topics.MUSCLE_STATE).entities
               if bag.has_messages(topics.MUSCLE_STATE) else None)
    matches = []
    for candidate in available_bodies():
        b = load_body(candidate)
        if b.joint_names == joints and (muscles is None or b.muscle_names == muscles):
            matches.append(b)
    if len(matches) != 1:
        found = [b.name for b in matches] or "none"
        raise BagError(f"{bag.path}: cannot tell the body of the bag (bodies with its joints "
                       f"and muscles: {found}); give it with --body")
    return matches[0]


def frame_indices(times_s: np.ndarray, fps: float) -> np.ndarray:
    """Sample indices of the frames: the sample nearest to every 1/fps s from the first."""
    if fps <= 0.0:
        raise ValueError(f"fps must be > 0, got {fps}")
    t = np.asarray(times_s, dtype=float)
    wanted = np.arange(t[0], t[-1] + 1e-9, 1.0 / fps)
    return np.unique(np.clip(np.searchsorted(t, wanted - 0.5 * np.median(np.diff(t))), 0, len(t) - 1))


def render_animation(out: Union[str, Path], geometry: ArmGeometry, times_s: np.ndarray,
                     q: np.ndarray, muscles: Sequence[str] = (),
                     activation_times_s: Optional[np.ndarray] = None,
                     activation: Optional[np.ndarray] = None, fps: float = DEFAULT_FPS,
                     title: str = "") -> Path:
    """Write the GIF of a motion.

    Args:
        out: the .gif path.
        geometry: :func:`arm_geometry` of the body.
        times_s, q: (T,), (T, n) joint angles (rad) in the geometry's coordinate order.
        muscles, activation_times_s, activation: the muscles (m names, those the geometry has
            are drawn) and their activations (Ta,), (Ta, m); none: muscles grey.
        fps: frames per sim second (and per wall second in the GIF).

    Returns:
        ``out``; the GIF has ``len(frame_indices(times_s, fps))`` frames.
    """
    out = Path(out)
    drawn = [m for m in muscles if m in geometry.muscles] if muscles else list(geometry.muscles)
    idx = frame_indices(times_s, fps)
    poses = [geometry.pose(q[i], drawn) for i in idx]
    colours = None
    if activation is not None and activation_times_s is not None and drawn:
        cols = [list(muscles).index(m) for m in drawn]
        ai = np.clip(np.searchsorted(activation_times_s, times_s[idx] - 1e-9), 0,
                     len(activation_times_s) - 1)
        colours = np.asarray(activation)[np.ix_(ai, cols)]
        top = float(max(colours.max(), 1e-6))
    every = np.concatenate([np.concatenate([b.reshape(-1, 3)] + [m for m in lines if m.size])
                            for b, lines in poses])
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 4.8), constrained_layout=True)
    cmap = plt.get_cmap(CMAP)
    artists = []
    for ax, (view, h, v) in zip(axes, VIEWS):
        lo, hi = every[:, [h, v]].min(axis=0), every[:, [h, v]].max(axis=0)
        centre, half = 0.5 * (lo + hi), 0.55 * float(max(hi - lo)) + 0.01
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal")
        ax.set_xlabel(f"{'xyz'[h]} (m)")
        ax.set_ylabel(f"{'xyz'[v]} (m)")
        ax.set_title(view, fontsize=10)
        ax.grid(True, alpha=0.3)
        muscles_lc = LineCollection([], linewidths=1.2, cmap=cmap, zorder=1, animated=True)
        if colours is not None:
            muscles_lc.set_clim(0.0, top)
        else:
            muscles_lc.set_color("0.6")
        ax.add_collection(muscles_lc)
        bones_lc = LineCollection([], linewidths=4.0, colors="k", capstyle="round", zorder=2,
                                  animated=True)
        ax.add_collection(bones_lc)
        (joints,) = ax.plot([], [], "o", color="tab:cyan", markeredgecolor="k", ms=5, zorder=3,
                            animated=True)
        artists.append((muscles_lc, bones_lc, joints, h, v))
    if colours is not None:
        fig.colorbar(artists[0][0], ax=axes, shrink=0.8, label="activation a (-)")
    fig.suptitle(f"{title + ': ' if title else ''}stick figure from /joint_states, muscles "
                 "through their path points (wrapping ignored)", fontsize=10)
    clock = fig.text(0.01, 0.01, "", fontsize=10, animated=True)
    # lay out and draw the static parts once, then blit the moving artists on a copy of them
    # (a full redraw per frame costs ~10x more: ticks, labels and the layout)
    fig.canvas.draw()
    fig.set_layout_engine("none")
    background = fig.canvas.copy_from_bbox(fig.bbox)
    images = []
    for k, (bones, lines) in enumerate(poses):
        fig.canvas.restore_region(background)
        keep = [i for i, line in enumerate(lines) if len(line) >= 2]
        for muscles_lc, bones_lc, joints, h, v in artists:
            muscles_lc.set_segments([lines[i][:, [h, v]] for i in keep])
            if colours is not None:
                muscles_lc.set_array(colours[k, keep])
            bones_lc.set_segments(bones[:, :, [h, v]])
            ends = bones.reshape(-1, 3)
            joints.set_data(ends[:, h], ends[:, v])
            for artist in (muscles_lc, bones_lc, joints):
                artist.axes.draw_artist(artist)
        clock.set_text(f"t = {times_s[idx[k]]:.3f} s")
        fig.draw_artist(clock)
        rgb = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
        images.append(Image.fromarray(rgb.copy()).quantize(colors=255, method=Image.Quantize.MEDIANCUT))
    plt.close(fig)
    images[0].save(out, save_all=True, append_images=images[1:], loop=0,
                   duration=int(round(1000.0 / fps)), optimize=False, disposal=1)
    return out


def write_animation(bag_path: BagSource, out: Union[str, Path], body: Optional[str] = None,
                    fps: float = DEFAULT_FPS) -> Path:
    """The GIF of a bag's arm: /joint_states, coloured by /muscle/state ``activation``.

    Raises:
        BagError: no /joint_states, an unknown body or one without an OpenSim model.
    """
    bag = bag_path if isinstance(bag_path, BagContents) else open_bag(bag_path)
    bag.require_messages(topics.JOINT_STATES)
    b = bag_body(bag, body)
    geometry = arm_geometry(b)
    js = read_joint_states(bag, topics.JOINT_STATES)
    if tuple(js.names) != tuple(geometry.coordinates):
        raise BagError(f"{bag.path}: {topics.JOINT_STATES} joints {list(js.names)} are not the "
                       f"coordinates of body {b.name!r} {list(geometry.coordinates)}")
    names: Sequence[str] = ()
    a_times = a = None
    if bag.has_messages(topics.MUSCLE_STATE):
        state = read_arrays(bag, topics.MUSCLE_STATE)
        if "activation" in state.fields:
            names, a_times = state.entities, state.times_s
            a = state.values[:, :, state.fields.index("activation")]
    return render_animation(out, geometry, js.times_s, js.position, names, a_times, a, fps,
                            title=b.name)

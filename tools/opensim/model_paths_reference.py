"""Reference muscle lengths and moment arms of whole OpenSim models from OpenSim 4.6.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/model_paths_reference.py

For each model of :data:`MODELS` (the TSM shoulder, arm26, the limblab monkey arm), as
shipped: :data:`N_POSES` random poses, every unlocked coordinate uniform within its range
(``Coordinate.setValue(state, q, enforceConstraints=False)``), then ``Model.assemble`` (closes
the TSM's AC PointConstraint; a model without constraints keeps the coordinates as set). The
assembled coordinates are recorded. The lengths and moment arms are then taken on a second
copy of the model whose constraints are all disabled (``isEnforced`` false), with the
coordinates set to the assembled values and ``realizePosition``: ``GeometryPath.getLength``
(m) of every muscle and ``Muscle.computeMomentArm`` (m) about every coordinate. With the
constraints off, OpenSim's MomentArmSolver moves only the coordinate asked for, so each
moment arm is −∂l_MT/∂q_j with the other coordinates held (what
``muscle_model.osim_paths.ModelPaths.moment_arms`` gives); with the TSM's AC constraint on it
would also move the coordinates the constraint drags along. Every pose starts from a freshly
realized state (OpenSim's wraps keep a previous wrap; the poses are far apart, as the
reimplementation assumes none).

``arm26_variant``: arm26 edited as :func:`arm26_variant` says (written to
a temporary directory for OpenSim, not committed); ``arm26_flipped`` as :func:`arm26_flipped`
says.

``tsm_heldout``: the TSM at :data:`BULK_PICK`'s poses of the bulk stream (``pose_indices``).
``tsm_fan_surface``: the TSM at :data:`FAN_SURFACE_POSE`, as given (``--fixed`` remakes only it).

Written to ``ros2_ws/src/muscle_model/test/data/model_paths_reference.json`` (10 significant
digits), read by ``test_osim_paths.py`` with numpy only.

A bulk check's input (not committed), the TSM at the first N poses of that stream (lengths;
moment arms at the first N_ARMS, ≈ 0.1 s a pose)::

    .venv-opensim/bin/python tools/opensim/model_paths_reference.py --bulk N OUT.npz [N_ARMS]

OpenSim's ``computeMomentArm`` keeps state between calls: in one bulk run TrapeziusClavicle_S's
moment arms were NaN from a degenerate pose (611) on; compare only finite values.
"""
from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "ros2_ws/src/muscle_model/test/data/model_paths_reference.json"
MODELS = {"tsm": "models/tsm-shoulder/TSM_subject_noWeight.osim",
          "arm26": "models/opensim-arm26/arm26.osim",
          "limblab": "models/limblab-monkey-arm/monkeyArm_current.osim",
          "arm26_variant": "models/opensim-arm26/arm26.osim#variant",
          "arm26_flipped": "models/opensim-arm26/arm26.osim#flipped"}
N_POSES = 20
SEED = 20261222
#: held-out TSM poses (``tsm_heldout``): poses of the bulk stream (:func:`bulk`, seed
#: :data:`BULK_SEED`) by index. The first 12 of the stream (random draws, not chosen), then
#: the worst pose of every muscle that a bulk check found outside the acceptance (5000 poses'
#: lengths, the first 2000's moment arms, against ``ModelPaths`` of 2026-12-22): l_MT of
#: SerratusAnterior_M (2029), Infraspinatus_I (100), SerratusAnterior_I (3029),
#: Subscapularis_I (2446), Infraspinatus_S (3211), TeresMajor (3737), PectoralisMinor
#: (4299), TrapeziusScapula_I (4390), LatissimusDorsi_M (4741); moment arms of
#: SerratusAnterior_M (90), TeresMajor (342), SerratusAnterior_I (1171), Infraspinatus_S
#: (1698). ``test_osim_paths.py`` reads the known divergences from there.
BULK_SEED = 20261223
BULK_PICK: tuple[int, ...] = tuple(range(12)) + (90, 100, 342, 1171, 1698, 2029, 2446, 3029, 3211,
                                                 3737, 4299, 4390, 4741)
#: ``tsm_fan_surface``: a pose of ``nmloop model import``'s split scan of the TSM (its six
#: ground_thorax_* locked at their defaults, the others here; not assembled) where one of
#: DeltoideusClavicle_A's 298 hybrid fan samples lies on the ellipsoid's surface, its own closest
#: point: OpenSim's ``Mtx::Normalize`` leaves that blade zero (the path has a finite length)
FAN_SURFACE_POSE: dict[str, float] = {
    'clav_prot': -0.21753738792247013,
    'clav_elev': -0.9914348896189625,
    'scapula_abduction': -0.08640872044753306,
    'scapula_elevation': -0.2917378069381312,
    'scapula_upward_rot': -1.424188668,
    'scapula_winging': 0.6656255883382716,
    'plane_elv': 3.0589635330845217,
    'shoulder_elv': 0.7743386185175507,
    'axial_rot': 1.5229619634153528,
    'elbow_flexion': 1.8573446193111092,
    'pro_sup': 0.7426462751453562}


def arm26_flipped(text: str) -> str:
    """arm26 with its two constrained ellipsoids' quadrants reversed (TRIlonghh z → -z,
    BIClonghh -y → +y): their paths then wrap round the far side, OpenSim's wrong-way rule."""
    for old, new in (("<quadrant>z</quadrant>", "<quadrant>-z</quadrant>"),
                     ("<quadrant>-y</quadrant>", "<quadrant>+y</quadrant>")):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def arm26_variant(text: str) -> str:
    """arm26 with its two constrained ellipsoids made unconstrained (quadrant all) and its
    TRIlongglen cylinder inactive, TRIlat's PathWrap range 1 3: every path then has wraps the
    reimplementation supports, with PathWrap ranges (BIClong's 2 3, TRIlat's first two
    segments, away from the elbow where its cylinder wraps) and an inactive wrap object on a
    path (TRIlong's third). The test applies the same text edits (``test_osim_paths.py``)."""
    for old, new in (("<quadrant>z</quadrant>", "<quadrant>all</quadrant>"),
                     ("<quadrant>-y</quadrant>", "<quadrant>all</quadrant>")):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    start = text.index('<WrapCylinder name="TRIlongglen">')
    k = text.index("<active>true</active>", start)
    text = text[:k] + "<active>false</active>" + text[k + len("<active>true</active>"):]
    k = text.index("<range>-1 -1</range>", text.index('<Thelen2003Muscle name="TRIlat">'))
    return text[:k] + "<range>1 3</range>" + text[k + len("<range>-1 -1</range>"):]


def _r(x: float) -> float:
    return float(f"{x:.10g}")


def _model(path: str, disable: bool) -> tuple[osim.Model, object]:
    if "#" in path:
        edit = {"variant": arm26_variant, "flipped": arm26_flipped}[path.split("#")[1]]
        variant = Path(tempfile.mkdtemp()) / "arm26_edited.osim"
        variant.write_text(edit((ROOT / path.split("#")[0]).read_text(encoding="utf-8")), encoding="utf-8")
        model = osim.Model(str(variant))
    else:
        model = osim.Model(str(ROOT / path))
    if disable:
        cs = model.getConstraintSet()
        for i in range(cs.getSize()):
            cs.get(i).set_isEnforced(False)
    return model, model.initSystem()


class _Poses:
    """A model twice (constraints on to assemble, off to measure) and its random poses."""

    def __init__(self, path: str):
        self.model, _ = _model(path, disable=False)
        self.coords = [self.model.getCoordinateSet().get(i)
                       for i in range(self.model.getCoordinateSet().getSize())]
        self.names = [c.getName() for c in self.coords]
        self.free_model, _ = _model(path, disable=True)
        self.free_coords = [self.free_model.getCoordinateSet().get(n) for n in self.names]
        self.muscles = [self.free_model.getMuscles().get(i)
                        for i in range(self.free_model.getMuscles().getSize())]
        state = self.model.initializeState()
        self.locked = [c.getLocked(state) for c in self.coords]      # as every fresh state has

    def draw(self, rng: np.random.Generator) -> list[float | None]:
        """One random pose: every unlocked coordinate uniform within its range (None: locked)."""
        return [None if lock else float(rng.uniform(c.getRangeMin(), c.getRangeMax()))
                for c, lock in zip(self.coords, self.locked)]

    def measure(self, drawn: list[float | None], arms: bool = True):
        """(assembled q, lengths, moment arms or None) at a drawn pose."""
        state = self.model.initializeState()
        for c, v in zip(self.coords, drawn):
            if v is not None:
                c.setValue(state, v, False)
        self.model.assemble(state)
        q = [float(c.getValue(state)) for c in self.coords]
        s = self.free_model.initializeState()
        for c, v in zip(self.free_coords, q):
            c.setValue(s, v, False)
        self.free_model.realizePosition(s)
        lengths = [m.getGeometryPath().getLength(s) for m in self.muscles]
        r = [[m.computeMomentArm(s, c) for c in self.free_coords] for m in self.muscles] if arms else None
        return q, lengths, r


def reference(path: str, rng: np.random.Generator, pick: tuple[int, ...] | None = None) -> dict:
    """The model's reference: :data:`N_POSES` poses drawn from ``rng``, or with ``pick`` those
    poses (by index) of a stream drawn from ``rng``."""
    ps = _Poses(path)
    if pick is None:
        drawn = [ps.draw(rng) for _ in range(N_POSES)]
    else:
        stream = [ps.draw(rng) for _ in range(max(pick) + 1)]
        drawn = [stream[k] for k in pick]
    poses = []
    for d in drawn:
        q, lengths, arms = ps.measure(d)
        poses.append({"q": q, "lengths": [_r(x) for x in lengths],
                      "moment_arms": [[_r(x) for x in row] for row in arms]})
    model, names, muscles = ps.model, ps.names, ps.muscles
    out = {"model": path, "coordinates": names, "muscles": [m.getName() for m in muscles],
            "constraints": [model.getConstraintSet().get(i).getConcreteClassName()
                            for i in range(model.getConstraintSet().getSize())],
            "assembly_accuracy": float(model.get_assembly_accuracy()), "poses": poses}
    if pick is not None:
        out["pose_indices"] = list(pick)
    return out


def fixed(path: str, pose: dict[str, float]) -> dict:
    """The model at one pose as given (the other coordinates at their defaults; no assembly)."""
    ps = _Poses(path)
    s = ps.free_model.initializeState()
    for c in ps.free_coords:
        if c.getName() in pose:
            c.setValue(s, pose[c.getName()], False)
    ps.free_model.realizePosition(s)
    q = [float(c.getValue(s)) for c in ps.free_coords]
    return {"model": path, "coordinates": ps.names, "muscles": [m.getName() for m in ps.muscles],
            "poses": [{"q": q, "lengths": [_r(m.getGeometryPath().getLength(s)) for m in ps.muscles],
                       "moment_arms": [[_r(m.computeMomentArm(s, c)) for c in ps.free_coords]
                                       for m in ps.muscles]}]}


def bulk(n: int, out: str, n_arms: int) -> None:
    """The TSM's lengths at the first ``n`` poses of the bulk stream (seed :data:`BULK_SEED`)
    and its moment arms at the first ``n_arms``, to ``out`` (.npz: q, lengths, moment_arms;
    a check's input, not committed)."""
    m = _Poses(MODELS["tsm"])
    rng = np.random.default_rng(BULK_SEED)
    qs, ls, rs = [], [], []
    for k in range(n):
        q, lengths, arms = m.measure(m.draw(rng), arms=k < n_arms)
        qs.append(q)
        ls.append(lengths)
        if arms is not None:
            rs.append(arms)
        if k % 500 == 499:
            print(f"{k + 1} poses", flush=True)
    np.savez(out, q=np.array(qs), lengths=np.array(ls), moment_arms=np.array(rs),
             coordinates=np.array(m.names), muscles=np.array([x.getName() for x in m.muscles]))


def main() -> None:
    rng = np.random.default_rng(SEED)
    data = {"opensim_version": osim.GetVersion(), "generator": "tools/opensim/model_paths_reference.py",
            "seed": SEED,
            "note": "poses assembled with the model's constraints, then lengths (GeometryPath.getLength) and "
                    "moment arms (Muscle.computeMomentArm, moment_arms[muscle][coordinate]) with every constraint "
                    "disabled: -dl/dq_j with the other coordinates held",
            "models": {}}
    for key, path in MODELS.items():
        data["models"][key] = reference(path, rng)
        print(f"{key}: {len(data['models'][key]['muscles'])} muscles, "
              f"{len(data['models'][key]['coordinates'])} coordinates", flush=True)
    data["models"]["tsm_heldout"] = reference(MODELS["tsm"], np.random.default_rng(BULK_SEED), BULK_PICK)
    data["models"]["tsm_fan_surface"] = fixed(MODELS["tsm"], FAN_SURFACE_POSE)
    OUT.write_text(json.dumps(data, separators=(",", ":")) + "\n", encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    import sys
    if sys.argv[1:] == ["--fixed"]:          # only the fixed poses, the rest of OUT kept
        data = json.loads(OUT.read_text(encoding="utf-8"))
        data["models"]["tsm_fan_surface"] = fixed(MODELS["tsm"], FAN_SURFACE_POSE)
        OUT.write_text(json.dumps(data, separators=(",", ":")) + "\n", encoding="utf-8")
    elif len(sys.argv) > 1 and sys.argv[1] == "--bulk":
        bulk(int(sys.argv[2]), sys.argv[3], int(sys.argv[4]) if len(sys.argv) > 4 else 0)
    else:
        main()

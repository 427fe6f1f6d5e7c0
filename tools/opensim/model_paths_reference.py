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

Written to ``ros2_ws/src/muscle_model/test/data/model_paths_reference.json`` (10 significant
digits), read by ``test_osim_paths.py`` with numpy only.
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


def reference(path: str, rng: np.random.Generator) -> dict:
    model, state = _model(path, disable=False)
    coords = [model.getCoordinateSet().get(i) for i in range(model.getCoordinateSet().getSize())]
    names = [c.getName() for c in coords]
    free_model, free_state = _model(path, disable=True)
    free_coords = [free_model.getCoordinateSet().get(n) for n in names]
    muscles = [free_model.getMuscles().get(i) for i in range(free_model.getMuscles().getSize())]
    poses = []
    for _ in range(N_POSES):
        state = model.initializeState()
        for c in coords:
            if not c.getLocked(state):
                c.setValue(state, float(rng.uniform(c.getRangeMin(), c.getRangeMax())), False)
        model.assemble(state)
        q = [float(c.getValue(state)) for c in coords]
        s = free_model.initializeState()
        for c, v in zip(free_coords, q):
            c.setValue(s, v, False)
        free_model.realizePosition(s)
        lengths = [_r(m.getGeometryPath().getLength(s)) for m in muscles]
        arms = [[_r(m.computeMomentArm(s, c)) for c in free_coords] for m in muscles]
        poses.append({"q": q, "lengths": lengths, "moment_arms": arms})
    return {"model": path, "coordinates": names, "muscles": [m.getName() for m in muscles],
            "constraints": [model.getConstraintSet().get(i).getConcreteClassName()
                            for i in range(model.getConstraintSet().getSize())],
            "assembly_accuracy": float(model.get_assembly_accuracy()), "poses": poses}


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
    OUT.write_text(json.dumps(data, separators=(",", ":")) + "\n", encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()

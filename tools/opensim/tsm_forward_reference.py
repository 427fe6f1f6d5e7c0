"""OpenSim 4.6 forward simulation of the thoracoscapular shoulder model (TSM) at a constant
excitation: the reference that issue 17's ``body-excitation`` acceptance compares with.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/tsm_forward_reference.py [OUT.json]

What it simulates (the same model and input as ``nmloop run body-excitation --body
tsm-shoulder``):

* ``models/tsm-shoulder/TSM_subject_noWeight.osim`` as shipped, with the six
  ``ground_thorax_*`` coordinates locked (``Coordinate.setDefaultLocked``) at their defaults;
* every muscle's excitation a constant :data:`EXCITATION` (one ``PrescribedController`` with a
  ``Constant`` function per muscle; the CoordinateActuators have no controller: control 0);
* from the default pose, assembled (``Model.initSystem`` assembles the AC PointConstraint and
  the couplers to the model's assembly accuracy), the muscles then equilibrated
  (``Model.equilibrateMuscles``: each Millard2012EquilibriumMuscle's fibre length that makes
  fibre and tendon force equal at zero fibre velocity, at its default activation);
* integrated by OpenSim's ``Manager`` (its default integrator, Runge-Kutta-Merson) at
  accuracy :data:`ACCURACY` for :data:`DURATION` s.

Written to ``ros2_ws/src/neuromuscular_bringup/test/data/tsm_forward_reference.json``: the
coordinates (rad or m, the model's units) every :data:`REPORT_EVERY` s from t = 0, their
names, which are locked, the initial activation and the fibre length of every muscle after
equilibration (what OpenSim started from), the wall time of
the integration alone (``wall_s``) and of set-up plus integration (``wall_total_s``), and
OpenSim's version. Tests read it with numpy only.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
OUT = ROOT / "ros2_ws/src/neuromuscular_bringup/test/data/tsm_forward_reference.json"
LOCKED_PREFIX = "ground_thorax_"
EXCITATION = 0.2
ACCURACY = 1e-4
DURATION = 0.3
REPORT_EVERY = 0.01


def main(out_path: Path = OUT) -> None:
    osim.Logger.setLevelString("warn")
    t_setup = time.perf_counter()
    model = osim.Model(str(MODEL))
    coords = model.getCoordinateSet()
    names = [coords.get(i).getName() for i in range(coords.getSize())]
    locked = [n for n in names if n.startswith(LOCKED_PREFIX)]
    for n in locked:
        coords.get(n).setDefaultLocked(True)
    muscles = model.getMuscles()
    muscle_names = [muscles.get(i).getName() for i in range(muscles.getSize())]
    controller = osim.PrescribedController()
    controller.setName("constant_excitation")
    for m in muscle_names:
        controller.addActuator(muscles.get(m))
        controller.prescribeControlForActuator(m, osim.Constant(EXCITATION))
    model.addController(controller)
    state = model.initSystem()          # assembles the default pose (AC loop, couplers)
    model.equilibrateMuscles(state)
    muscles = model.getMuscles()
    model.realizeVelocity(state)
    initial = {
        "activation": {m: float(muscles.get(m).getActivation(state)) for m in muscle_names},
        "default_activation": {m: float(osim.Millard2012EquilibriumMuscle.safeDownCast(
            muscles.get(m)).getDefaultActivation()) if osim.Millard2012EquilibriumMuscle
            .safeDownCast(muscles.get(m)) else None for m in muscle_names},
        "fiber_length": {m: float(muscles.get(m).getFiberLength(state)) for m in muscle_names},
        "ignore_tendon_compliance": {m: bool(muscles.get(m).get_ignore_tendon_compliance())
                                     for m in muscle_names},
        "ignore_activation_dynamics": {m: bool(muscles.get(m).get_ignore_activation_dynamics())
                                       for m in muscle_names},
    }
    coords = model.getCoordinateSet()

    def q_now(s: osim.State) -> list[float]:
        return [float(coords.get(n).getValue(s)) for n in names]

    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(ACCURACY)
    state.setTime(0.0)
    manager.initialize(state)
    times, q = [0.0], [q_now(state)]
    n_reports = int(round(DURATION / REPORT_EVERY))
    t0 = time.perf_counter()
    for k in range(1, n_reports + 1):
        state = manager.integrate(k * REPORT_EVERY)
        times.append(float(state.getTime()))
        q.append(q_now(state))
    wall = time.perf_counter() - t0
    wall_total = time.perf_counter() - t_setup
    out = {
        "source": "tools/opensim/tsm_forward_reference.py",
        "opensim_version": osim.GetVersionAndDate(),
        "model": str(MODEL.relative_to(ROOT)),
        "excitation": EXCITATION, "accuracy": ACCURACY, "duration_s": DURATION,
        "integrator": "OpenSim Manager default (RungeKuttaMerson)",
        "wall_s": wall, "wall_total_s": wall_total,
        "coordinates": names, "locked": locked, "muscles": muscle_names,
        "initial": initial,
        "times_s": times, "q": q,
    }
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(json.dumps(out, indent=1) + "\n")
    moved = {n: q[-1][i] - q[0][i] for i, n in enumerate(names)}
    print(f"wrote {out_path}: {len(times)} reports, {wall:.2f} s wall (integration), "
          f"{wall_total:.2f} s with set-up")
    print("change over the run:", {n: round(v, 4) for n, v in moved.items()})


if __name__ == "__main__":
    import sys
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else OUT)   # another file: benchmarks/tsm_forward.py

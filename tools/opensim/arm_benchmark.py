"""OpenSim 4.6 on the arm-bench conditions, for the ratio in benchmarks/README.md (issue 7).

Run with the OpenSim venv (``make opensim-env``), never at test time:

    .venv-opensim/bin/python tools/opensim/arm_benchmark.py [--muscle thelen|millard-rigid]

The limblab arm (``models/limblab-monkey-arm/monkeyArm_current.osim``) with each of its 39
Schutte1993 muscles replaced by a ``Thelen2003Muscle`` (elastic tendon) or a
``Millard2012EquilibriumMuscle`` with ``ignore_tendon_compliance`` (rigid), same F_max, l_opt,
l_s, pennation and path; every muscle's excitation constant 0.2 (``PrescribedController``),
activation 0.2 at the start, muscles equilibrated at the default pose; 1 s integrated by the
``Manager`` (its default integrator, accuracy 1e-4). Prints one JSON object: wall and CPU
seconds of ``integrate`` and the final coordinate values.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import opensim as osim

MODEL = Path(__file__).resolve().parents[2] / "models" / "limblab-monkey-arm" / "monkeyArm_current.osim"


def build(kind: str) -> osim.Model:
    model = osim.Model(str(MODEL))
    forces = model.updForceSet()
    muscles = model.getMuscles()
    names = [muscles.get(i).getName() for i in range(muscles.getSize())]
    for name in names:
        old = osim.Muscle.safeDownCast(forces.get(name))
        args = (name, old.getMaxIsometricForce(), old.getOptimalFiberLength(),
                old.getTendonSlackLength(), old.getPennationAngleAtOptimalFiberLength())
        if kind == "thelen":
            new = osim.Thelen2003Muscle(*args)
        else:
            new = osim.Millard2012EquilibriumMuscle(*args)
            new.set_ignore_tendon_compliance(True)
        new.set_path(old.get_path())
        forces.remove(forces.getIndex(name))
        model.addForce(new)
    controller = osim.PrescribedController()
    for name in names:
        controller.addActuator(osim.Muscle.safeDownCast(model.getForceSet().get(name)))
        controller.prescribeControlForActuator(name, osim.Constant(0.2))
    model.addController(controller)
    model.finalizeConnections()
    return model, names


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--muscle", choices=("thelen", "millard-rigid"), default="thelen")
    parser.add_argument("--duration", type=float, default=1.0)
    args = parser.parse_args()
    model, names = build(args.muscle)
    state = model.initSystem()
    for name in names:
        osim.Muscle.safeDownCast(model.getForceSet().get(name)).setActivation(state, 0.2)
    model.equilibrateMuscles(state)
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-4)
    state.setTime(0.0)
    manager.initialize(state)
    wall, cpu = time.perf_counter(), time.process_time()
    final = manager.integrate(args.duration)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    coords = model.getCoordinateSet()
    print(json.dumps({"muscle": args.muscle, "duration_s": args.duration, "wall_s": wall,
                      "cpu_s": cpu, "load_average": os.getloadavg(),
                      "opensim": osim.__version__, "final_time": final.getTime(),
                      "q": {coords.get(i).getName(): coords.get(i).getValue(final)
                            for i in range(coords.getSize())}}))


if __name__ == "__main__":
    main()

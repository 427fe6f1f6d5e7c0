"""Linear analysis of the forearm loop: K Table 4.2, eigenvalues vs the recruitment gain F0.

The closed loop (plant K 4.1 + muscles K 4.3/4.7-4.8 + spindles K 4.4) is linearized
numerically about the target θp, from the same model objects the nodes run: x = [θ, θ̇],
ẋ = f(x), A = ∂f/∂x by central differences. K does not print the gains behind Table 4.2
(SPEC §1); the ones used here (:data:`TABLE_4_2_GAINS`) are chosen to show its pattern,
with the force clipping off (both muscles in their linear range at θp):
overdamped with a very small time constant at F0 = 80000, overdamped at 8000, damped
oscillatory at 4000 and 1000, unstable at 100.
"""
from __future__ import annotations

import numpy as np

from arm_dynamics.forearm import ForearmParameters, ForearmPlant
from cns_controller.gain_programming import program_gains
from muscle_model.muscles import LinearHillForearmMuscles, MUSCLE_PARAMETERS
from neuromuscular_common.parameters import resolve
from spindle_reflex.sensors import SENSOR_PARAMETERS, SpinalSensors

#: Fixed gains of the Table 4.2 analysis (K's are not printed): spindle position gain
#: ksp (1/m), spindle velocity gain Bsp (s/m), viscosity B (N s/m); the muscle stiffness is
#: K 4.15's programmed value at θp.
TABLE_4_2_GAINS = {"spindle_position_gain": 2.0, "spindle_velocity_gain": 0.2, "viscosity": 80.0}
TABLE_4_2_RECRUITMENT_GAINS = (80000.0, 8000.0, 4000.0, 1000.0, 100.0)


def closed_loop_field(recruitment_gain: float, target: float = 0.2,
                      gains: dict[str, float] = TABLE_4_2_GAINS):
    """f(x) = [θ̇, θ̈] of the forearm loop with fixed gains and no force clipping."""
    plant = ForearmPlant(ForearmParameters())
    values = resolve(MUSCLE_PARAMETERS["forearm"], {"recruitment_gain": recruitment_gain,
                                                    "viscosity": gains["viscosity"],
                                                    "clip_negative_force": False})
    muscles = LinearHillForearmMuscles(values)
    sensors = SpinalSensors(resolve(SENSOR_PARAMETERS))
    programmed = program_gains(target)
    n = len(muscles.muscle_names)
    extensor = muscles.muscle_names.index("triceps")
    alpha = np.zeros(n)
    alpha[extensor] = programmed.extensor_command * 8000.0 / recruitment_gain

    def field(x: np.ndarray) -> np.ndarray:
        q, qd = x[:1], x[1:]
        kin = muscles.kinematics(q, qd)
        drive = sensors.reflex(kin[:, 2], kin[:, 3], np.full(n, gains["spindle_position_gain"]),
                               np.full(n, gains["spindle_velocity_gain"]), np.ones(n))
        out = muscles.forces(alpha, np.full(n, programmed.muscle_stiffness), drive[:, 3])
        return np.concatenate([qd, plant.acceleration(q, qd, out.joint_torque)])

    return field


def jacobian(f, x0: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian ∂f/∂x at x0 (relative step ``step``)."""
    from neuromuscular_common.numerics import numerical_jacobian

    return numerical_jacobian(f, x0, step)


def eigenvalues_vs_recruitment(target: float = 0.2,
                               recruitment_gains=TABLE_4_2_RECRUITMENT_GAINS) -> dict[float, np.ndarray]:
    """F0 → eigenvalues (sorted by real part) of the loop linearized at θp."""
    out = {}
    for f0 in recruitment_gains:
        a = jacobian(closed_loop_field(f0, target), np.array([target, 0.0]))
        out[f0] = np.sort_complex(np.linalg.eigvals(a))
    return out

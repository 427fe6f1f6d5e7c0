"""Linear analysis of the forearm loop: K Table 4.2, eigenvalues vs the recruitment gain F0.

The closed loop (plant K 4.1 + muscles K 4.3/4.7-4.8 + spindles K 4.4) is linearized
numerically about the target θp, from the same model objects the nodes run: x = [θ, θ̇],
ẋ = f(x), A = ∂f/∂x by central differences. K does not print the gains behind Table 4.2
(K ch. 4); the ones used here (:data:`TABLE_4_2_GAINS`) are chosen to show its pattern,
with the force clipping off (both muscles in their linear range at θp):
overdamped with a very small time constant at F0 = 80000, overdamped at 8000, damped
oscillatory at 4000 and 1000, unstable at 100.
"""
from __future__ import annotations

import numpy as np

from arm_dynamics.plants import build_plant, plant_parameters
from cns_controller.controllers import GainProgramming
from cns_controller.gain_programming import program_gains
from muscle_model.muscles import build_muscles, muscle_parameters
from neuromuscular_common.body import Body, BodyError, load_body
from neuromuscular_common.parameters import resolve
from spindle_reflex.sensors import SENSOR_PARAMETERS, SpinalSensors

#: Fixed gains of the Table 4.2 analysis (K's are not printed): spindle position gain
#: ksp (1/m), spindle velocity gain Bsp (s/m), viscosity B (N s/m); the muscle stiffness is
#: K 4.15's programmed value at θp.
TABLE_4_2_GAINS = {"spindle_position_gain": 2.0, "spindle_velocity_gain": 0.2, "viscosity": 80.0}
TABLE_4_2_RECRUITMENT_GAINS = (80000.0, 8000.0, 4000.0, 1000.0, 100.0)


def analysis_lines(body: Body, target: float = 0.2) -> list[str]:
    """``nmloop analyze`` of a one-joint flexor/extensor body: Table 4.2 (eigenvalues vs F0)."""
    lines = ["Linearized loop at the target vs F0 (K Table 4.2); gains: "
             + ", ".join(f"{k} = {v}" for k, v in TABLE_4_2_GAINS.items())]
    for f0, eig in eigenvalues_vs_recruitment(target, body=body).items():
        lines.append(f"  F0 = {f0:>8.0f}: " + ", ".join(f"{complex(e):.3f}" for e in eig))
    return lines + delayed_hold_lines()


def closed_loop_field(recruitment_gain: float, target: float = 0.2,
                      gains: dict[str, float] = TABLE_4_2_GAINS, body: Body | None = None):
    """f(x) = [θ̇, θ̈] of the loop of a one-joint flexor/extensor body (default: the body
    file ``forearm``, K ch. 4) with fixed gains and no force clipping, built from the body's
    plant, muscle and sensor models."""
    body = body or load_body("forearm")
    if len(body.joints) != 1:
        raise BodyError(f"{body.path}: the Table 4.2 analysis is for one joint, the body has "
                        f"{list(body.joint_names)}")
    plant = build_plant(body, resolve(plant_parameters(body)))
    values = resolve(muscle_parameters(body), {"recruitment_gain": recruitment_gain,
                                               "viscosity": gains["viscosity"],
                                               "clip_negative_force": False})
    muscles = build_muscles(body, values)
    sensors = SpinalSensors(body, resolve(SENSOR_PARAMETERS, {"body": str(body.path)}))
    programmed = program_gains(target)
    n = len(muscles.muscle_names)
    _, extensor = GainProgramming._pair(body, body.joint_names[0])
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


def eigenvalues_vs_recruitment(target: float = 0.2, recruitment_gains=TABLE_4_2_RECRUITMENT_GAINS,
                               body: Body | None = None) -> dict[float, np.ndarray]:
    """F0 → eigenvalues (sorted by real part) of the loop linearized at θp."""
    out = {}
    for f0 in recruitment_gains:
        a = jacobian(closed_loop_field(f0, target, body=body), np.array([target, 0.0]))
        out[f0] = np.sort_complex(np.linalg.eigvals(a))
    return out


def delayed_hold_lines(case: str = "4", scenario: str = "forearm") -> list[str]:
    """The stability margin of the case-4 hold (K 4.4 case 4), one printable line each.

    The CNS's hold gains (cns_controller.delayed_loop.design_hold, designed for its
    ``spindle_delay``) in the loop linearized at the target with the spindle node's actual
    ``conduction_delay``: rightmost characteristic roots of I s² + c_v s + k +
    (k_d + b_d s) e^{−s d} with the hold gains and with the movement schedule's Bsp cap, the
    Nyquist crossover, phase margin and delay margin, the gain margins of the spindle path
    (a change of the amplification A), the stable Bsp interval, and the
    one-sided loop of an extensor gone slack. Parameters are those of the scenario's case.
    """
    import math

    from cns_controller.controllers import build_controller
    from cns_controller.delayed_loop import (count_roots_right_of, delay_margin, design_hold,
                                             gain_margins, linearize_hold, rightmost_roots)

    from .inprocess import resolved_parameters
    from .scenarios import load_scenario

    s = load_scenario(scenario, case)
    p = resolved_parameters(s)
    cp = p["cns_controller"]
    cns = build_controller(s.body, cp["controller"], cp).cns
    target, model = float(cp["target_position"][0]), cns.joints[0].model
    delay = float(p["spindle_reflex"]["conduction_delay"])
    modelled = cns.hold.spindle_delay

    def roots(loop, n: int = 3) -> str:
        return ", ".join(f"{complex(r):.3f}" for r in rightmost_roots(loop)[:n])

    lines = [f"Case {case} hold (K 4.4 case 4): θp = {target} rad, spindle delay d = {delay} s "
             f"(CNS model: {modelled} s); loop I s² + c_v s + k + (k_d + b_d s) e^(-s d), "
             "both muscles active (reciprocal arc: every muscle term twice)"]
    if not cns.programs_hold:
        return lines + ["  no hold gains programmed (spindle_delay = 0 or no amplification)"]
    design = design_hold(target, modelled, model, cns.velocity_gain.maximum)
    bsp_max = cns.velocity_gain.maximum
    moving = linearize_hold(target, bsp_max, delay, model)
    hold = linearize_hold(target, design.dynamic_gain, delay, model, design.amplification)
    margin = delay_margin(hold)
    g_lo, g_hi = gain_margins(hold) if count_roots_right_of(hold, 0.0) == 0 else (math.nan,) * 2
    stability = "stable" if count_roots_right_of(hold, 0.0) == 0 else "UNSTABLE"
    lines += [
        f"  movement Bsp cap {bsp_max} s/m, A = 1: rightmost roots {roots(moving, 2)} 1/s "
        f"({count_roots_right_of(moving, 0.0)} in Re s > 0: unstable at rest)",
        f"  hold Bsp = {design.dynamic_gain:.4f} s/m, A = {design.amplification:g}: rightmost "
        f"roots {roots(hold)} 1/s ({stability}); without the delay: {roots(hold.without_delay(), 2)}",
        f"  margin: crossover {margin.crossover:.3f} rad/s, phase margin "
        f"{math.degrees(margin.phase_margin):.1f} deg, delay margin {margin.margin * 1e3:.1f} ms "
        f"(roots reach the jω axis at d = {margin.critical_delay * 1e3:.1f} ms)",
        f"  gain margins of the spindle path: x{g_lo:.3f} .. x{g_hi:.3f} "
        f"({20 * math.log10(g_hi):.1f} dB up); stable for Bsp in "
        f"({design.stable_range[0]:.4f}, {design.stable_range[1]:.4f}) s/m",
        f"  extensor slack (one-sided loop): rightmost roots "
        f"{roots(linearize_hold(target, design.dynamic_gain, delay, model, design.amplification, sides=1), 2)}"
        " 1/s (0: the flexor alone balances the weight at every angle, K 4.14-4.15)",
    ]
    return lines

"""Event-driven reference simulation of the torso on the hard stop θ2 ≥ 0 (tests only).

:func:`simulate_with_stop` integrates :class:`arm_dynamics.torso.TorsoPlant` with solve_ivp
and locates every impact on the stop and every release with events; the tests use it as the
reference for the fixed-step :meth:`TorsoPlant.step` (K 3.82-3.91, K 3.8 case 3). On the test
path through ``pythonpath`` in pytest.ini: ``from torso_stop_simulation import simulate_with_stop``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from arm_dynamics.torso import TorsoPlant

TorqueFunction = Callable[[float, np.ndarray], np.ndarray]


@dataclass
class StopSimulation:
    """Result of :func:`simulate_with_stop`.

    t (n,) s; x (n, 6) states; stop_torque (n,) N m applied; in_contact (n,) bool;
    contact_intervals: [(t_on, t_off)] s (t_off = t_end if still in contact);
    impact_times: s, arrivals on the stop with θ̇2 < 0.
    """

    t: np.ndarray
    x: np.ndarray
    stop_torque: np.ndarray
    in_contact: np.ndarray
    contact_intervals: list[tuple[float, float]] = field(default_factory=list)
    impact_times: list[float] = field(default_factory=list)


def simulate_with_stop(plant: TorsoPlant, x0: np.ndarray, torque: TorqueFunction,
                       t_end: float, sample_dt: float = 0.005, rtol: float = 1e-9,
                       atol: float = 1e-11, max_step: float = 0.01,
                       max_switches: int = 1000) -> StopSimulation:
    """Integrate the torso with the hard stop θ2 ≥ 0, locating every impact and release.

    ``torque(t, x)`` returns the body torque N (3,) (state feedback allowed). Free flight: an
    event θ2 = 0 (falling) ends the segment, the impact impulse is applied and contact begins if
    τ* ≥ 0. In contact the constrained dynamics (τ = τ*) is integrated until the event τ* = 0
    (falling), where contact is lost. Output: t = 0, every ``sample_dt``, and each switch (the
state just after it).
    """
    if not plant.self_rotation_stop:
        raise ValueError("plant has no self-rotation stop")
    x = np.array(x0, dtype=np.float64)
    if x[1] < -plant.contact_tolerance:
        raise ValueError("initial state violates the stop θ2 ≥ 0")
    t = 0.0
    ts, xs, taus, contacts = [], [], [], []
    intervals: list[tuple[float, float]] = []
    impacts: list[float] = []

    def tau_star(tt: float, state: np.ndarray) -> float:
        return plant.stop_torque_unclipped(state, torque(tt, state))

    def enter_stop(tt: float, state: np.ndarray) -> tuple[np.ndarray, bool]:
        if plant.theta2_rate(state) < 0.0:
            impacts.append(tt)
        state = plant.project_onto_stop(state)
        if abs(plant.theta2_rate(state)) <= plant.contact_tolerance and tau_star(tt, state) >= 0.0:
            return plant.project_onto_stop(state, resting=True), True
        return state, False

    contact = False
    if x[1] <= plant.contact_tolerance and plant.theta2_rate(x) <= plant.contact_tolerance:
        x, contact = enter_stop(t, x)
    contact_since = t if contact else None
    ts.append(t)
    xs.append(x.copy())
    taus.append(max(0.0, tau_star(t, x)) if contact else 0.0)
    contacts.append(contact)
    switches = 0
    while t < t_end - 1e-12:
        if contact:
            def rhs(tt, state):
                return plant._derivative(state, torque(tt, state), True)

            def release(tt, state):
                return tau_star(tt, state)
            release.terminal, release.direction = True, -1.0
            events = [release]
        else:
            def rhs(tt, state):
                return plant._derivative(state, torque(tt, state), False)

            def arrive(tt, state):
                return state[1]
            arrive.terminal, arrive.direction = True, -1.0
            events = [arrive]
        n_samples = int(np.floor((t_end - t) / sample_dt + 1e-9))
        t_eval = t + sample_dt * np.arange(1, n_samples + 1)
        t_eval = t_eval[t_eval < t_end - 1e-12]
        t_eval = np.append(t_eval, t_end)
        sol = solve_ivp(rhs, (t, t_end), x, method="DOP853", t_eval=t_eval, events=events,
                        rtol=rtol, atol=atol, max_step=max_step)
        if not sol.success:
            raise RuntimeError(sol.message)
        for tt, state in zip(sol.t, np.asarray(sol.y, dtype=np.float64).reshape(6, -1).T):
            ts.append(tt)
            xs.append(state)
            tau_now = max(0.0, tau_star(tt, state)) if contact else 0.0
            taus.append(tau_now)
            contacts.append(contact)
        if sol.status == 1 and sol.t_events[0].size:        # switch
            t = float(sol.t_events[0][0])
            x = np.array(sol.y_events[0][0], dtype=np.float64)
            switches += 1
            if switches > max_switches:
                raise RuntimeError("too many contact switches (chattering?)")
            if contact:
                intervals.append((contact_since, t))
                contact, contact_since = False, None
            else:
                x, contact = enter_stop(t, x)
                if contact:
                    contact_since = t
            ts.append(t)
            xs.append(x.copy())
            taus.append(max(0.0, tau_star(t, x)) if contact else 0.0)
            contacts.append(contact)
        else:
            t = t_end
    if contact:
        intervals.append((contact_since, t_end))
    order = np.argsort(np.asarray(ts), kind="stable")
    return StopSimulation(t=np.asarray(ts)[order], x=np.asarray(xs)[order],
                          stop_torque=np.asarray(taus)[order],
                          in_contact=np.asarray(contacts)[order],
                          contact_intervals=intervals, impact_times=impacts)

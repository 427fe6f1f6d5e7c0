"""CMC acceptance on the generated macaque tasks (issue "From motion capture to spinal maps").

Acceptance "Generated macaque markers. … CMC's forward-simulated angles stay within 2° RMS of
the IK angles. Reserve torques stay < 10 % of the muscle torques (RMS per joint), and
activations stay in [0.01, 1]." Here in process: the shipped marker bags
(bags/mocap/macaque-centre-out, bags/mocap/macaque-reach-grasp-return) → IK (P 2.14) per
frame = q⁰ → :func:`cns_controller.computed_muscle_control.simulate_cmc` on q⁰ (low-passed at
6 Hz, P 2.3.3, as the chain does), the plant and the 39 Hill MTUs of macaque-arm, with the
reserve_optimal_torque of the scenario mocap-replay-macaque (0.001 N m), at the 5 ms step it
names for the generated tasks (the figures at its own 1 ms: cns_controller README).
The run starts from the static optimization's activations at the first pose (so step 0 needs
no start reserve).

Tolerances (the acceptance's, nothing looser): q¹ − q⁰ (q⁰ interpolated onto the steps)
< 2° RMS per joint; RMS reserve < 0.10 × RMS muscle torque per joint, over every step from
step 0; activations in [0.01, 1] (±1e-12). Measured figures: cns_controller README, "CMC on
the generated macaque tasks" (at 5 ms the centre-out task takes ≈ 7 s, reach–grasp–return
≈ 26 s on a 2-core machine).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from arm_dynamics.inverse_kinematics import solve_ik
from cns_controller.computed_muscle_control import simulate_cmc
from cns_controller.inverse_dynamics import JointTrajectory
from neuromuscular_bringup import bag_io
from neuromuscular_common import topics
from neuromuscular_common.body import load_body

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "ros2_ws" / "src" / "neuromuscular_bringup" / "scenarios" / "mocap-replay-macaque.yaml"
TASKS = ("macaque-centre-out", "macaque-reach-grasp-return")
#: the exchange step: not the scenario's own (1 ms, chosen for the pyomeca recording) but the
#: 5 ms it names for the generated tasks ("--set arm_dynamics.step_size=0.005 for them"), the
#: step issue 20's replay uses (1/5 the steps: the suite's time)
TASK_STEP = {"macaque-centre-out": 0.005, "macaque-reach-grasp-return": 0.005}


def reserve_optimal_torque() -> float:
    """The scenario's CMC reserve optimal torque, N m (the figure the replay runs with)."""
    s = yaml.safe_load(SCENARIO.read_text(encoding="utf-8"))
    return float(s["parameters"]["cns_controller"]["reserve_optimal_torque"])


def step_size() -> float:
    """The scenario's exchange step = the CMC's control interval, s (the replay's)."""
    return float(yaml.safe_load(SCENARIO.read_text(encoding="utf-8"))["step_size"])


def rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(np.asarray(x) ** 2, axis=0))


def acceptance_figures(name: str, step: float | None = None) -> dict[str, np.ndarray]:
    """q¹ − q⁰ RMS (deg), reserve and muscle torque RMS (N m), activation range per joint, at
    the exchange step ``step`` s (None: the scenario's)."""
    body = load_body("macaque-arm")
    markers = bag_io.read_arrays(ROOT / "bags" / "mocap" / name, topics.MOCAP_MARKERS)
    ik = solve_ik(body_rigid(body), markers.entities, markers.values)
    assert ik.success.all()
    t = markers.times_s - markers.times_s[0]
    run = simulate_cmc(body, JointTrajectory.from_samples(t, ik.position), float(t[-1]),
                       step or step_size(), reserve_optimal_torque=reserve_optimal_torque())
    q0 = np.column_stack([np.interp(run.time, t, ik.position[:, j])
                          for j in range(ik.position.shape[1])])
    return {"joints": np.array(body.joint_names),
            "tracking_deg": np.rad2deg(rms(run.position - q0)),
            "reserve": rms(run.reserve_torque), "muscle": rms(run.muscle_torque),
            "activation": np.array([run.activation.min(), run.activation.max()])}


def body_rigid(body):
    from arm_dynamics.plants import build_plant, plant_parameters
    from neuromuscular_common.parameters import resolve
    return build_plant(body, resolve(plant_parameters(body), {}, "plant")).rigid_body


@pytest.mark.parametrize("name", TASKS)
def test_cmc_meets_the_acceptance_on_the_generated_task(name: str) -> None:
    f = acceptance_figures(name, TASK_STEP[name])
    assert np.all(f["tracking_deg"] < 2.0), dict(zip(f["joints"], f["tracking_deg"]))
    ratio = f["reserve"] / f["muscle"]
    assert np.all(ratio < 0.10), dict(zip(f["joints"], ratio))
    lo, hi = f["activation"]
    assert lo >= 0.01 - 1e-12 and hi <= 1.0 + 1e-12, (lo, hi)


def test_the_replay_starts_both_nodes_at_the_static_optimization_per_muscle() -> None:
    """``initial_activation: static_optimization`` → one a(0) per muscle, the same list for the
    CMC and the muscle node (the scenario check compares them), inside [a_min, 1]."""
    from neuromuscular_bringup.scenarios import load_scenario
    s = load_scenario("mocap-replay-macaque", markers_bag=ROOT / "bags" / "mocap" / TASKS[0])
    a = s.parameters["cns_controller"]["initial_activation"]
    assert a == s.parameters["muscle_model"]["initial_activation"]
    assert len(a) == 39 and min(a) >= 0.01 and max(a) <= 1.0 and max(a) > 0.1


def test_initial_activation_takes_one_value_or_one_per_muscle() -> None:
    from muscle_model.activation import check_initial_activation, initial_activations
    from neuromuscular_common.parameters import ParameterError
    assert np.array_equal(initial_activations(0.0, 3), [0.01] * 3)   # clamped to a_min
    assert np.array_equal(initial_activations(check_initial_activation("a", [0.2, 1, 2]), 3),
                          [0.2, 1.0, 1.0])
    with pytest.raises(ValueError, match="2 values, expected 3"):
        initial_activations([0.2, 0.3], 3)
    for bad in ("static_optimization", [], [0.1, -1.0], -0.5, True):
        with pytest.raises(ParameterError, match="initial_activation"):
            check_initial_activation("initial_activation", bad)


if __name__ == "__main__":   # the figures of the README: python tests/test_cmc_macaque_tasks.py
    import sys
    np.set_printoptions(precision=3, suppress=True, linewidth=200)
    for task in sys.argv[1:] or TASKS:
        fig = acceptance_figures(task, TASK_STEP.get(task))
        print(task, "joints", list(fig["joints"]))
        print("  q1 - q0 RMS (deg)", fig["tracking_deg"])
        g = {"float_kind": lambda v: f"{v:.2g}"}
        print("  reserve RMS (N m)", np.array2string(fig["reserve"], formatter=g),
              "\n  muscle RMS (N m) ", fig["muscle"])
        print("  reserve / muscle ", np.array2string(fig["reserve"] / fig["muscle"], formatter=g))
        print(f"  activations in [{fig['activation'][0]:.4f}, {fig['activation'][1]:.4f}]")

"""The CNS's internal model of the torso muscles (K 5.8-5.9): by hand, and the same numbers as
the graph's spindle and muscle nodes."""
import numpy as np
import pytest

from cns_controller.torso_muscle_model import TORSO_REFLEX_ARC, torso_muscle_forces
from muscle_model.muscles import build_muscles, muscle_parameters
from neuromuscular_common.body import load_body
from muscle_model.torso_geometry import MUSCLE_NAMES
from muscle_model.torso_muscles import TABLE_5_1, TorsoMuscleParameters, reciprocal_commands
from neuromuscular_common.parameters import resolve
from spindle_reflex.sensors import SENSOR_PARAMETERS, SpinalSensors
from spindle_reflex.spindle import spindle_output_stretched_side


def test_forces_by_hand():
    """K 5.8 with Table 5.1: F = K0 (U + MS − MS') + K s + B ṡ, clipped at 0."""
    p = TorsoMuscleParameters()
    commands = np.array([0.01, 0.0, 0.0, 0.002, 0.0, 0.0])
    spindle = np.array([0.0, 0.004, 0.0, 0.001, 0.0, 0.0])
    stretch = np.array([-0.1, 0.1, 0.0, 0.05, 0.0, 0.0])
    rate = np.array([-0.2, 0.2, 0.0, 0.0, 0.0, 0.0])
    f = torso_muscle_forces(commands, spindle, stretch, rate, p)
    rectus = 8000 * (0.01 + 0.0 - 0.004) + 38.26 * -0.1 + 80 * -0.2
    sacro = 8000 * (0.0 + 0.004 - 0.0) + 38.26 * 0.1 + 80 * 0.2
    left_flexor = 8000 * (0.002 + 0.001) + 38.26 * 0.05
    np.testing.assert_allclose(f, [rectus, sacro, 0.0, left_flexor, 0.0, 0.0])
    f_lin = torso_muscle_forces(commands, spindle, stretch, rate,
                                TorsoMuscleParameters(clip_negative_force=False))
    assert f_lin[2] == pytest.approx(8000 * -0.001)                 # inhibited below zero
    assert torso_muscle_forces(np.zeros((5, 6)), np.zeros((5, 6)), np.zeros((5, 6)),
                               np.zeros((5, 6))).shape == (5, 6)



def test_reflex_arc_inhibits_the_antagonist_of_each_pair():
    ms = np.array([0.1, 0.0, 0.0, 0.2, 0.3, 0.0])
    np.testing.assert_array_equal(TORSO_REFLEX_ARC.drive(ms), [0.1, -0.1, -0.2, 0.2, 0.3, -0.3])
    assert TORSO_REFLEX_ARC.muscle_names == MUSCLE_NAMES


def test_internal_model_forces_equal_the_graph_nodes():
    """Spindle node (K 5.9 law + reciprocal arc) then muscle node (linear Hill force) give the
    internal model's forces to the bit."""
    body = load_body("torso")
    sensors = SpinalSensors(body, resolve(SENSOR_PARAMETERS, {"body": "torso"}))
    muscles = build_muscles(body, resolve(muscle_parameters(body)))
    rng = np.random.default_rng(1)
    n = len(MUSCLE_NAMES)
    for k in range(50):
        theta, theta_dot = rng.uniform(-0.3, 0.3, 3), rng.normal(size=3)
        theta[k % 3] = 0.0
        kin = muscles.kinematics(theta, theta_dot)
        s, s_dot = kin[:, 2], kin[:, 3]
        alpha = reciprocal_commands(rng.uniform(-0.02, 0.02, 3))
        drive = sensors.reflex(s, s_dot, np.full(n, TABLE_5_1.spindle_position_gain),
                               np.full(n, TABLE_5_1.spindle_velocity_gain), np.ones(n))
        graph = muscles.forces(alpha, np.full(n, TABLE_5_1.stiffness), drive[:, 3]).force
        spindle = spindle_output_stretched_side(s, s_dot, TABLE_5_1.spindle_position_gain,
                                                TABLE_5_1.spindle_velocity_gain)
        np.testing.assert_array_equal(torso_muscle_forces(alpha, spindle, s, s_dot), graph)

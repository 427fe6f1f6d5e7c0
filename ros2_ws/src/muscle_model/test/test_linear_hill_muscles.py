"""Linear Hill muscle (K 4.3) and the constant-moment-arm geometry (K 4.1-4.3)."""
from pathlib import Path

import numpy as np
import pytest

from muscle_model.linear_hill import (LinearHillParameters, contractile_force, elastic_force,
                                      linear_hill_force, viscous_force)
from muscle_model.moment_arm_geometry import ConstantMomentArmGeometry
from muscle_model.muscles import build_muscles, muscle_parameters
from neuromuscular_common.body import BodyError, load_body, parse_body
from neuromuscular_common.parameters import resolve


def test_k_4_3_elements_and_sum():
    assert contractile_force(0.002, 8000.0) == pytest.approx(16.0)
    assert elastic_force(35.0, 0.01) == pytest.approx(0.35)
    assert viscous_force(80.0, 0.02) == pytest.approx(1.6)
    f = linear_hill_force(np.array([0.002]), np.array([35.0]), np.array([0.01]), np.array([0.02]))
    assert f[0] == pytest.approx(16.0 + 0.35 + 1.6)


def test_muscles_only_pull_unless_clipping_is_off():
    args = (np.array([-0.01]), np.array([35.0]), np.array([0.0]), np.array([0.0]))
    assert linear_hill_force(*args)[0] == 0.0
    off = LinearHillParameters(clip_negative_force=False)
    assert linear_hill_force(*args, off)[0] == pytest.approx(-80.0)


def test_geometry_signs_flexor_stretches_on_extension_and_torque_is_a_fe_minus_a_ff():
    g = ConstantMomentArmGeometry(["biceps", "triceps"], ["elbow"], [0, 0], [-0.05, 0.05], [0.12, 0.13])
    k = g.kinematics(np.array([0.2]), np.array([0.5]))
    assert k.stretch[0] == pytest.approx(0.05 * np.sin(0.2))      # x_f = a sin θ
    assert k.stretch[1] == pytest.approx(-0.05 * np.sin(0.2))     # x_e = −x_f
    assert k.stretch_velocity[0] == pytest.approx(0.05 * np.cos(0.2) * 0.5)
    assert k.length[0] == pytest.approx(0.12 + 0.05 * np.sin(0.2))
    tau = g.joint_torques(np.array([0.2]), np.array([18.0, 3.0]))  # Ff, Fe
    assert tau[0] == pytest.approx(0.05 * 3.0 - 0.05 * 18.0)


def test_forearm_muscles_combine_alpha_and_reflex_drive():
    body = load_body("forearm")
    m = build_muscles(body, resolve(muscle_parameters(body)))
    m.kinematics(np.array([0.1]), np.array([0.0]))
    out = m.forces(np.array([0.0, 0.003]), np.array([40.0, 40.0]), np.array([0.001, -0.001]))
    x = 0.05 * np.sin(0.1)
    assert out.force[0] == pytest.approx(8000 * 0.001 + 40 * x)
    assert out.force[1] == pytest.approx(8000 * 0.002 - 40 * x)
    assert out.activation.tolist() == pytest.approx([0.001, 0.002])
    assert out.joint_torque[0] == pytest.approx(0.05 * (out.force[1] - out.force[0]))


def test_muscles_on_two_joints_each_pull_on_their_own():
    g = ConstantMomentArmGeometry(["a", "b", "c"], ["j0", "j1"], [0, 1, 1], [-0.05, 0.02, -0.03],
                                  [0.1, 0.1, 0.1])
    k = g.kinematics(np.array([0.2, -0.1]), np.array([0.0, 1.0]))
    assert k.stretch.tolist() == pytest.approx([0.05 * np.sin(0.2), -0.02 * np.sin(-0.1),
                                                0.03 * np.sin(-0.1)])
    assert k.stretch_velocity[0] == 0.0
    tau = g.joint_torques(np.zeros(2), np.array([10.0, 20.0, 30.0]))
    assert tau.tolist() == pytest.approx([-0.5, 0.02 * 20 - 0.03 * 30])


def test_a_body_muscle_without_its_moment_arm_is_named():
    body = parse_body({"joints": [{"name": "elbow"}], "plant": {"kind": "pendulum"},
                       "muscles": {"kind": "linear_hill",
                                   "list": [{"name": "m1", "joint": "elbow", "resting_length": 0.1}]}},
                      Path("two.yaml"))
    with pytest.raises(BodyError, match=r"two.yaml: muscles \['m1'\] have no 'moment_arm'"):
        build_muscles(body, resolve(muscle_parameters(body)))

"""CNS gain programming (K 4.11, 4.14, 4.15) and the on-line schedules."""
import math

import numpy as np
import pytest

from cns_controller.gain_programming import InternalModel
from cns_controller.programmed_cns import ProgrammedCNS, ProgrammedJoint
from cns_controller.gain_programming import (DelayAmplification, InternalModel,
                                             VelocityGainSchedule, program_gains)


@pytest.mark.parametrize("target, ksp, stiffness, force", [(0.2, 0.2223, 34.98, 18.01),
                                                           (0.4, 0.2183, 66.70, 35.30)])
def test_checked_values_of_spec_1(target, ksp, stiffness, force):
    g = program_gains(target)
    assert g.spindle_position_gain == pytest.approx(ksp, rel=1e-3)
    assert g.muscle_stiffness == pytest.approx(stiffness, rel=1e-3)
    # at θp the flexor alone holds the weight: Ff = F0 ksp x + K x = m g l sin θp / a
    x = 0.05 * math.sin(target)
    assert 8000 * g.spindle_position_gain * x + g.muscle_stiffness * x == pytest.approx(force, rel=1e-3)
    assert g.flexor_command == 0.0


def test_extensor_command_k_4_11_and_anticipated_load():
    assert program_gains(0.2).extensor_command == pytest.approx(0.00225, rel=1e-2)
    loaded = program_gains(0.2, InternalModel(external_force=2.0))
    assert 8000 * loaded.extensor_command == pytest.approx(18.01 + 0.30 * 2.0 / 0.05, rel=1e-3)


def test_velocity_gain_rises_and_brakes_to_stop_at_target():
    law = VelocityGainSchedule()
    model = InternalModel()
    assert law.floor(0.0) == pytest.approx(0.01) and law.floor(10.0) == 1.4
    # braking: damping 2 a² (B + F0 Bsp) = I |θ̇| / |θp − θ|
    bsp = law.braking_gain(0.05, 0.5, model)
    assert 2 * 0.05 ** 2 * (80 + 8000 * bsp) == pytest.approx(0.2 * 0.5 / 0.05)
    assert law.braking_gain(-0.01, 0.5, model) == 0.0      # moving away: no braking demand
    assert law.braking_gain(1e-5, 0.5, model) == 1.4       # arrived
    assert law(0.0, 0.2, 0.0, previous=0.8, model=model) == 0.8  # never decreases


def test_amplification_decays_from_initial_to_one():
    amp = DelayAmplification(initial=2.0, time_constant=0.2)
    assert amp(0.0) == pytest.approx(2.0) and amp(0.2) == pytest.approx(1 + math.exp(-1))
    assert amp(5.0) == pytest.approx(1.0, abs=1e-9)


def test_cns_outputs_per_muscle_and_restarts_schedules_on_a_new_target():
    cns = ProgrammedCNS(["biceps", "triceps"], [ProgrammedJoint("elbow", 0, 1)])
    out = cns.step(0.0, [0.2], [0.0], [0.0])
    assert out.alpha_drive[0] == 0.0 and out.alpha_drive[1] > 0
    np.testing.assert_allclose(out.static_gain, program_gains(0.2).spindle_position_gain)
    late = cns.step(1.9, [0.2], [0.2], [0.0])
    assert late.dynamic_gain[0] == 1.4
    assert cns.step(2.0, [0.3], [0.2], [0.0]).dynamic_gain[0] < 0.02  # new onset
    with pytest.raises(ValueError, match="elbow: target angle -0.1 rad.*extension targets"):
        cns.step(2.1, [-0.1], [0.2], [0.0])


def test_each_joint_is_programmed_from_its_own_internal_model_and_pair():
    light = InternalModel(inertia=0.05, mass=0.5, weight_lever_arm=0.1)
    cns = ProgrammedCNS(["f0", "e0", "f1", "e1"],
                        [ProgrammedJoint("j0", 0, 1), ProgrammedJoint("j1", 2, 3, light)])
    out = cns.step(0.0, [0.2, 0.3], [0.0, 0.0], [0.0, 0.0])
    np.testing.assert_array_equal(out.static_gain[:2], program_gains(0.2).spindle_position_gain)
    np.testing.assert_array_equal(out.static_gain[2:], program_gains(0.3, light).spindle_position_gain)
    assert out.alpha_drive[3] == program_gains(0.3, light).extensor_command
    assert out.alpha_drive[0] == out.alpha_drive[2] == 0.0

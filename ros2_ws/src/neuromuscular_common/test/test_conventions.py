"""The shared conventions: stamped arrays, joint states, delay lines, step assembly, barrier."""
import math

import numpy as np
import pytest

from neuromuscular_common.delay_line import DelayLine, delay_steps
from neuromuscular_common.joint_state import from_joint_state, to_joint_state
from neuromuscular_common.lockstep import LockstepBarrier, Participant
from neuromuscular_common.parameters import Param, ParameterError, check_positive, resolve
from neuromuscular_common.stamped_array import from_message, to_message
from neuromuscular_common.step_sync import StepAssembler


def test_stamped_array_round_trip_is_exact_and_self_describing():
    values = np.array([[1.5, -2.0, 3.25], [np.pi, 1e-300, -0.0]])
    msg = to_message(1_234_000_000, ["biceps", "triceps"], ["force", "activation", "drive"], values)
    assert msg.layout.data_offset == 1 and msg.data[0] == pytest.approx(1.234, abs=0)
    assert msg.layout.dim[0].label == "biceps,triceps" and msg.layout.dim[0].stride == 6
    assert msg.layout.dim[1].label == "force,activation,drive" and msg.layout.dim[1].size == 3
    back = from_message(msg, "/muscle/state")
    assert back.stamp_ns == 1_234_000_000
    assert back.entities == ("biceps", "triceps")
    np.testing.assert_array_equal(back.values, values)
    np.testing.assert_array_equal(back.column("activation"), [-2.0, 1e-300])
    np.testing.assert_array_equal(back.row("triceps"), values[1])


def test_stamp_survives_float_seconds_for_long_runs():
    for k in (0, 1, 999, 1_000_001, 3_600_000):  # up to an hour at 1 ms
        stamp = k * 1_000_000
        assert from_message(to_message(stamp, ["a"], ["x"], [[0.0]])).stamp_ns == stamp


def test_stamped_array_errors_name_topic_and_shapes():
    with pytest.raises(ValueError, match=r"shape \(2,\), expected \(1, 2\)"):
        to_message(0, ["a"], ["x", "y"], np.zeros(2))
    with pytest.raises(ValueError, match="comma"):
        to_message(0, ["a,b"], ["x"], [[1.0]])
    msg = to_message(0, ["a"], ["x"], [[1.0]])
    msg.layout.data_offset = 0
    with pytest.raises(ValueError, match="/afferents/ia.*data_offset=1"):
        from_message(msg, "/afferents/ia")
    with pytest.raises(KeyError, match="field 'rate' not in"):
        from_message(to_message(0, ["a"], ["x"], [[1.0]])).column("rate")


def test_joint_state_round_trip_and_length_check():
    msg = to_joint_state(2_000_000_001, ["elbow"], [0.2], [0.5], [-1.0])
    s = from_joint_state(msg, "/joint_states")
    assert s.stamp_ns == 2_000_000_001 and s.names == ("elbow",)
    assert (s.position[0], s.velocity[0], s.effort[0]) == (0.2, 0.5, -1.0)
    assert from_joint_state(to_joint_state(0, ["a", "b"], [1.0, 2.0])).effort.tolist() == [0, 0]
    with pytest.raises(ValueError, match="/x: JointState has 2 names but 1 position"):
        from_joint_state(to_joint_state(0, ["a", "b"], [1.0]), "/x")


def test_delay_line_is_exact_to_the_step_and_holds_the_initial_value():
    line = DelayLine(3)
    out = [float(line.push(np.array([k]))[0]) for k in range(1, 8)]
    assert out == [1, 1, 1, 1, 2, 3, 4]
    assert DelayLine(0).push(np.array([5.0]))[0] == 5.0
    assert delay_steps(0.05, 0.001) == 50
    with pytest.raises(ValueError, match="conduction_delay = 0.0505 s is not a whole number"):
        delay_steps(0.0505, 0.001, "conduction_delay")
    with pytest.raises(ValueError, match="negative"):
        delay_steps(-0.01, 0.001)


def test_step_assembler_completes_each_stamp_once_in_any_arrival_order():
    done = []
    a = StepAssembler(["/x", "/y"], lambda stamp, inputs: done.append((stamp, dict(inputs))))
    a.add("/y", 1, "y1")
    a.add("/x", 0, "x0")
    assert done == []
    a.add("/x", 1, "x1")
    assert done == [(1, {"/x": "x1", "/y": "y1"})]
    a.add("/y", 0, "late")  # older than a completed step: dropped, never completes
    a.add("/x", 1, "duplicate")
    assert len(done) == 1 and a.waiting_for() == {}
    with pytest.raises(KeyError):
        a.add("/z", 2, None)


def test_barrier_waits_for_loop_topics_and_allows_bounded_lag_for_sinks():
    b = LockstepBarrier([Participant.parse("muscle_model:/muscle/joint_torques"),
                         Participant.parse("afferent_mapper:/spinal/ib:2")], 0, 1_000_000)
    assert [p.node for p in b.lagging(0)] == ["muscle_model"]
    b.record("/muscle/joint_torques", 0)
    assert b.lagging(0) == [] and b.lagging(1) == [Participant("muscle_model", "/muscle/joint_torques")]
    b.record("/muscle/joint_torques", 3_000_000)
    assert b.lagging(3) == [Participant("afferent_mapper", "/spinal/ib", 2)]
    b.record("/spinal/ib", 1_000_000)
    assert b.lagging(3) == [] and [p.node for p in b.lagging(3, final=True)] == ["afferent_mapper"]
    with pytest.raises(ValueError, match="node:/topic"):
        Participant.parse("muscle_model")


def test_parameter_tables_validate_and_reject_unknown_names():
    table = {"step_size": Param(0.001, check_positive), "names": Param(["a"])}
    assert resolve(table, {"step_size": 1}) == {"step_size": 1.0, "names": ["a"]}
    with pytest.raises(ParameterError, match=r"unknown parameter\(s\) \['step_sise'\]"):
        resolve(table, {"step_sise": 0.01}, where="node arm_dynamics")
    with pytest.raises(ParameterError, match="'step_size' = -1.0 must be > 0"):
        resolve(table, {"step_size": -1.0})
    with pytest.raises(ParameterError, match="finite"):
        resolve(table, {"step_size": math.nan})

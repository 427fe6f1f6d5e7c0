"""bag_io and resample: ROS-free bag writing/reading (rclpy only serializes test messages)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from neuromuscular_bringup import bag_io
from neuromuscular_bringup.bag_io import BagError, BagNotFoundError, BagWriter
from neuromuscular_bringup.resample import check_samples, interpolate, resample
from neuromuscular_common.joint_state import set_time, to_joint_state
from neuromuscular_common.stamped_array import to_message

JS, ARR = "sensor_msgs/msg/JointState", "std_msgs/msg/Float64MultiArray"
CLK = "rosgraph_msgs/msg/Clock"
TOPICS = {"/joint_states": JS, "/muscle/state": ARR, "/clock": CLK}
JOINTS = ("shoulder", "elbow", "wrist")
MUSCLES, FIELDS = ("biceps", "triceps"), ("force", "activation", "fibre_length")
STEP_NS = 1_000_000


def clock_bytes(t_ns: int) -> bytes:
    msg = Clock()
    set_time(msg.clock, t_ns)
    return serialize_message(msg)


def sample(k: int) -> tuple[int, np.ndarray, np.ndarray]:
    """Step k: stamp (ns), joint values (3, n_joints), muscle values (n_muscles, n_fields)."""
    rng = np.random.default_rng(k)
    return k * STEP_NS, rng.normal(size=(3, len(JOINTS))), rng.normal(size=(2, 3))


def write_graph_bag(path: Path, storage: str, steps: int = 20) -> None:
    """Interleaved as over DDS: the array of step k arrives after the joints of step k+1."""
    with BagWriter(path, TOPICS, storage) as writer:
        pending = None
        for k in range(steps):
            t, q, m = sample(k)
            writer.write("/clock", t, clock_bytes(t))
            writer.write("/joint_states", t, serialize_message(to_joint_state(t, JOINTS, *q)))
            if pending:
                writer.write("/muscle/state", *pending)
            pending = (t, serialize_message(to_message(t, MUSCLES, FIELDS, m)))
        writer.write("/muscle/state", *pending)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_round_trip_is_exact(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "graph"
    write_graph_bag(path, storage)
    assert (path / "metadata.yaml").exists()
    assert "version: 9" in (path / "metadata.yaml").read_text()
    assert bag_io.topics(path) == {t: (m, 20) for t, m in TOPICS.items()}

    bag = bag_io.open_bag(path)
    joints = bag_io.read_joint_states(bag, "/joint_states")
    arrays = bag_io.read_arrays(bag, "/muscle/state")
    expected = [sample(k) for k in range(20)]
    stamps = np.array([t for t, _, _ in expected])
    assert joints.names == JOINTS
    np.testing.assert_array_equal(joints.stamps_ns, stamps)
    np.testing.assert_array_equal(joints.times_s, stamps * 1e-9)
    for i, what in enumerate(("position", "velocity", "effort")):
        np.testing.assert_array_equal(getattr(joints, what), [q[i] for _, q, _ in expected])
    assert joints.position.shape == (20, 3)
    assert (arrays.entities, arrays.fields) == (MUSCLES, FIELDS)
    np.testing.assert_array_equal(arrays.stamps_ns, stamps)
    np.testing.assert_array_equal(arrays.values, [m for _, _, m in expected])
    assert arrays.values.shape == (20, 2, 3)
    # bag time = sim time, and the clock reads back through read_messages
    for topic in TOPICS:
        assert [t for t, _ in bag.raw[topic]] == stamps.tolist()
    clocks = bag_io.read_messages(path, "/clock")
    assert [c.clock.sec * 10**9 + c.clock.nanosec for _, c in clocks] == stamps.tolist()


def test_missing_topic_names_topic_and_lists_present(tmp_path: Path) -> None:
    write_graph_bag(tmp_path / "b", "mcap", steps=2)
    with pytest.raises(BagError) as err:
        bag_io.read_joint_states(tmp_path / "b", "/reference/joint_states")
    text = str(err.value)
    assert "/reference/joint_states" in text and str(tmp_path / "b") in text
    assert all(t in text for t in TOPICS)


def test_wrong_type_is_an_error(tmp_path: Path) -> None:
    write_graph_bag(tmp_path / "b", "mcap", steps=2)
    with pytest.raises(BagError, match="/joint_states is sensor_msgs/msg/JointState"):
        bag_io.read_arrays(tmp_path / "b", "/joint_states")


def test_refuses_to_overwrite(tmp_path: Path) -> None:
    path = tmp_path / "b"
    write_graph_bag(path, "mcap", steps=2)
    before = sorted(p.name for p in path.iterdir())
    with pytest.raises(BagError, match="exists already") as err:
        BagWriter(path, TOPICS)
    assert str(path) in str(err.value)
    assert sorted(p.name for p in path.iterdir()) == before
    assert bag_io.topics(path)["/clock"] == (CLK, 2)


def test_bad_arguments(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="storage"):
        BagWriter(tmp_path / "a", TOPICS, storage="rosbag1")
    with pytest.raises(BagError, match="unknown message type"):
        BagWriter(tmp_path / "b", {"/x": "nope_msgs/msg/Nope"})
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_missing_path(tmp_path: Path) -> None:
    with pytest.raises(BagNotFoundError) as err:
        bag_io.open_bag(tmp_path / "nothing")
    assert isinstance(err.value, FileNotFoundError) and isinstance(err.value, ValueError)
    assert str(tmp_path / "nothing") in str(err.value)


def test_directory_without_metadata(tmp_path: Path) -> None:
    (tmp_path / "d").mkdir()
    with pytest.raises(BagError, match="no metadata.yaml") as err:
        bag_io.open_bag(tmp_path / "d")
    assert str(tmp_path / "d") in str(err.value)


def test_garbage_metadata(tmp_path: Path) -> None:
    path = tmp_path / "b"
    write_graph_bag(path, "mcap", steps=2)
    (path / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n  : : {")
    with pytest.raises(BagError) as err:
        bag_io.open_bag(path)
    assert str(path) in str(err.value)
    (path / "metadata.yaml").write_text("just a string\n")
    with pytest.raises(BagError, match=str(path)):
        bag_io.open_bag(path)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_truncated_storage_file(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "b"
    write_graph_bag(path, storage, steps=50)
    (data_file,) = [p for p in path.iterdir() if p.name != "metadata.yaml"]
    data_file.write_bytes(data_file.read_bytes()[: data_file.stat().st_size // 2])
    with pytest.raises(BagError, match="not a readable rosbag2 bag") as err:
        bag_io.open_bag(path)
    assert str(path) in str(err.value)


def test_interrupted_writer_leaves_a_readable_partial_bag(tmp_path: Path) -> None:
    path = tmp_path / "partial"
    with pytest.raises(KeyboardInterrupt):
        with BagWriter(path, {"/clock": CLK}) as writer:
            for k in range(10):
                writer.write("/clock", k * STEP_NS, clock_bytes(k * STEP_NS))
            raise KeyboardInterrupt
    assert bag_io.topics(path) == {"/clock": (CLK, 10)}
    writer.close()  # idempotent
    with pytest.raises(BagError, match="closed"):
        writer.write("/clock", 0, clock_bytes(0))


def test_empty_bag_opens(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "e", {"/joint_states": JS}, "sqlite3"):
        pass
    assert bag_io.topics(tmp_path / "e") == {"/joint_states": (JS, 0)}
    assert bag_io.read_joint_states(tmp_path / "e", "/joint_states").position.shape == (0, 0)


def test_changing_joint_names_is_an_error(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "b", {"/j": JS}) as writer:
        writer.write("/j", 0, serialize_message(to_joint_state(0, ["a"], [1.0])))
        writer.write("/j", 1, serialize_message(to_joint_state(1, ["b"], [1.0])))
    with pytest.raises(BagError, match="message 1 has joint names"):
        bag_io.read_joint_states(tmp_path / "b", "/j")


@pytest.mark.parametrize("entities,fields", [((), ()), (("a",), ("x",)),
                                             (("m1", "muscle_22"), ("f", "act", "len")),
                                             (("abc",), ()), (("abcd", "e"), ("fgh",))])
def test_cdr_array_stamp(entities: tuple, fields: tuple) -> None:
    for t in (0, 1, 1_234_567_000, 987_654_321_000):
        msg = to_message(t, entities, fields, np.ones((len(entities), len(fields))))
        assert bag_io.cdr_array_stamp_ns(serialize_message(msg)) == t


def test_cdr_array_stamp_rejects_unstamped() -> None:
    from std_msgs.msg import Float64MultiArray

    with pytest.raises(ValueError, match="not stamped"):
        bag_io.cdr_array_stamp_ns(serialize_message(Float64MultiArray(data=[1.0, 2.0])))


def test_cdr_time() -> None:
    t = 12 * 10**9 + 345
    assert bag_io.cdr_time_ns(serialize_message(to_joint_state(t, ["a"], [0.0]))) == t
    assert bag_io.cdr_time_ns(clock_bytes(t)) == t
    with pytest.raises(ValueError):
        bag_io.cdr_time_ns(b"\x00\x01")


def test_interpolate_exact_at_samples_linear_between_held_outside() -> None:
    times = np.array([10, 20, 40]) * STEP_NS
    values = np.array([[0.1, -1.0], [0.7, 3.0], [0.3, 5.0]])
    for i, t in enumerate(times):
        np.testing.assert_array_equal(interpolate(times, values, int(t)), values[i])
    np.testing.assert_allclose(interpolate(times, values, 15 * STEP_NS), [0.4, 1.0])
    np.testing.assert_allclose(interpolate(times, values, 30 * STEP_NS), [0.5, 4.0])
    np.testing.assert_array_equal(interpolate(times, values, 0), values[0])
    np.testing.assert_array_equal(interpolate(times, values, 10**12), values[-1])
    out = resample(times, values, np.array([0, 15, 50]) * STEP_NS)
    assert out.shape == (3, 2)
    np.testing.assert_allclose(out, [values[0], [0.4, 1.0], values[-1]])


def test_check_samples_names_first_bad_index() -> None:
    times = np.array([0, 1, 2, 3])
    check_samples(times, {"position": np.zeros((4, 2))})
    with pytest.raises(ValueError, match="no samples"):
        check_samples(np.array([], dtype=np.int64), {})
    with pytest.raises(ValueError, match="index 2"):
        check_samples(np.array([0, 1, 1, 0]), {})
    bad = np.zeros((4, 2))
    bad[3, 1], bad[2, 0] = np.inf, np.nan
    with pytest.raises(ValueError, match="non-finite position at index 2"):
        check_samples(times, {"position": bad})


def test_joint_states_with_empty_fields_read_as_zeros(tmp_path: Path) -> None:
    """rclpy pads empty float64 sequences with extra bytes that strict rosbags rejects."""
    with BagWriter(tmp_path / "b", {"/muscle/joint_torques": JS}) as writer:
        for k in range(3):
            msg = to_joint_state(k * STEP_NS, JOINTS, effort=[k, -k, 0.5])
            writer.write("/muscle/joint_torques", k * STEP_NS, serialize_message(msg))
    series = bag_io.read_joint_states(tmp_path / "b", "/muscle/joint_torques")
    np.testing.assert_array_equal(series.effort[:, 0], [0, 1, 2])
    np.testing.assert_array_equal(series.position, np.zeros((3, 3)))

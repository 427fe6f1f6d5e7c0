"""Excitation time courses from OpenSim Storage files, CSV files and bags
(cns_controller.excitation_courses) and the excitation_pattern controller that adds them."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import yaml

from cns_controller import excitation_courses as ec
from cns_controller.controllers import EXCITATION_PATTERN
from neuromuscular_common import topics
from neuromuscular_common.body import load_body
from neuromuscular_common.parameters import resolve, with_defaults

REPO = Path(__file__).resolve().parents[4]
MUSCLES = ("TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA")   # arm26's, in order
GOOD_STO = """arm26 controls
version=1
nRows=3
nColumns=7
inDegrees=no
endheader
time\tBRA\tBICshort\tBIClong\tTRImed\tTRIlat\t/forceset/TRIlong
0.0\t0.1\t0.2\t0.3\t0.4\t0.5\t0.6
0.5\t0.2\t0.2\t0.3\t0.4\t0.5\t0.0
1.0\t1.0\t0.2\t0.3\t0.4\t0.5\t0.0
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_storage_file_is_read_matched_by_name_and_interpolated_linearly(tmp_path):
    course = ec.read_excitation_course(write(tmp_path, "c.sto", GOOD_STO)).for_muscles(MUSCLES)
    assert course.muscles == MUSCLES
    np.testing.assert_array_equal(course.times, [0.0, 0.5, 1.0])
    bra, tri_long = MUSCLES.index("BRA"), MUSCLES.index("TRIlong")   # the path label matched
    assert course.at(0.25)[bra] == pytest.approx(0.15, abs=1e-15)      # halfway 0.1 → 0.2
    assert course.at(0.75)[bra] == pytest.approx(0.6, abs=1e-15)       # halfway 0.2 → 1.0
    assert course.at(0.1)[tri_long] == pytest.approx(0.6 * 0.8, abs=1e-15)
    assert course.at(0.5)[bra] == 0.2                                  # at a sample: exact
    assert course.at(-1.0)[bra] == 0.1 and course.at(3.0)[bra] == 1.0  # held outside the file


def test_a_csv_file_reads_like_the_storage_file(tmp_path):
    sto = ec.read_excitation_course(write(tmp_path, "c.sto", GOOD_STO)).for_muscles(MUSCLES)
    rows = [line.split("\t") for line in GOOD_STO.splitlines()[6:]]
    text = "# a comment line\n" + "\n".join(",".join(r) for r in rows) + "\n"
    csv = ec.read_excitation_course(write(tmp_path, "c.csv", text)).for_muscles(MUSCLES)
    np.testing.assert_array_equal(csv.values, sto.values)
    np.testing.assert_array_equal(csv.times, sto.times)


def bad_sto(header: str = "nRows=2\nnColumns=3\n", labels: str = "time\tBRA\tBIClong",
            rows: str = "0.0\t0.1\t0.1\n0.1\t0.2\t0.2") -> str:
    return f"name\nversion=1\n{header}endheader\n{labels}\n{rows}\n"


@pytest.mark.parametrize("text, message", [
    ("name\nversion=1\ntime\tBRA\n0\t0\n", "no 'endheader' line"),
    (bad_sto(labels="t\tBRA\tBIClong"), "the first column must be 'time', got 't'"),
    (bad_sto(labels="time\tBRA\tBRA"), "column(s) ['BRA'] appear more than once"),
    (bad_sto(rows="0.0\t0.1\t0.1\n0.1\tnan\t0.2"), "line 8 (time 0.1): column 'BRA' = nan"),
    (bad_sto(rows="0.0\t0.1\t0.1\n0.1\t1.5\t0.2"), "column 'BRA' = 1.5 is not an excitation"),
    (bad_sto(rows="0.0\t0.1\t0.1\n0.1\t-0.1\t0.2"), "column 'BRA' = -0.1"),
    (bad_sto(rows="0.0\t0.1\t0.1\n0.0\t0.2\t0.2"), "line 8: time 0.0 is not after"),
    (bad_sto(rows="0.2\t0.1\t0.1\n0.1\t0.2\t0.2"), "line 8: time 0.1 is not after"),
    (bad_sto(rows="0.0\t0.1\t0.1\n0.1\tx\t0.2"), "line 8: column 'BRA' = 'x' is not a number"),
    (bad_sto(rows="0.0\t0.1\t0.1\n0.1\t0.2"), "line 8 has 2 values, the header has 3 columns"),
    (bad_sto(header="nRows=3\n"), "header says nRows=3, the table has 2"),
    (bad_sto(header="nColumns=4\n"), "header says nColumns=4, the table has 3"),
    (bad_sto(header="", rows=""), "no data rows"),
    (bad_sto(header="", labels="time", rows="0.0\n0.1"), "no muscle column"),
])
def test_each_bad_storage_file_is_an_error_naming_the_file_and_the_fault(tmp_path, text, message):
    path = write(tmp_path, "bad.sto", text)
    with pytest.raises(ec.ExcitationFileError) as err:
        ec.read_excitation_course(path)
    assert str(path) in str(err.value) and message in str(err.value)


def test_unknown_columns_and_muscles_without_a_column_are_errors_naming_them(tmp_path):
    path = write(tmp_path, "c.sto", bad_sto(labels="time\tBRA\tdeltoid_ant"))
    with pytest.raises(ec.ExcitationFileError, match=r"column\(s\) \['deltoid_ant'\] name no "
                                                     "muscle of the body") as err:
        ec.read_excitation_course(path).for_muscles(MUSCLES)
    assert str(path) in str(err.value)
    path = write(tmp_path, "d.sto", bad_sto(labels="time\tBRA\tBIClong"))
    with pytest.raises(ec.ExcitationFileError, match=r"no column for muscle\(s\) \['TRIlong', "
                                                     r"'TRIlat', 'TRImed', 'BICshort'\]"):
        ec.read_excitation_course(path).for_muscles(MUSCLES)


def test_unknown_file_types_and_missing_files_are_errors(tmp_path):
    with pytest.raises(ec.ExcitationFileError, match="unknown excitation file type '.txt'"):
        ec.read_excitation_course(write(tmp_path, "c.txt", GOOD_STO))
    with pytest.raises(ec.ExcitationFileError, match="does not exist"):
        ec.read_excitation_course(tmp_path / "none.sto")
    with pytest.raises(ec.ExcitationFileError, match="parameter 'excitation_file' = 'no/such.sto'"):
        ec.find_excitation_file("no/such.sto")


def write_command_bag(path: Path, times_s, u: np.ndarray, muscles=MUSCLES) -> Path:
    """A bag whose /cns/command carries ``u`` (T × muscles) as alpha_drive, as the CNS node
    publishes it."""
    from rclpy.serialization import serialize_message

    from neuromuscular_bringup.bag_io import BagWriter
    from neuromuscular_common.stamped_array import seconds_to_ns, to_message
    from cns_controller.programmed_cns import COMMAND_FIELDS

    with BagWriter(path, {topics.CNS_COMMAND: topics.ARRAY_TYPE}) as writer:
        for t, row in zip(times_s, u):
            values = np.zeros((len(muscles), len(COMMAND_FIELDS)))
            values[:, 0], values[:, 4] = row, 1.0
            stamp = seconds_to_ns(t)
            writer.write(topics.CNS_COMMAND, stamp,
                         serialize_message(to_message(stamp, muscles, COMMAND_FIELDS, values)))
    return path


def test_a_bag_topic_is_a_course_of_its_field(tmp_path):
    u = np.array([[0.1, 0.2, 0.3, 0.4, 0.5, 0.6], [0.3, 0.2, 0.1, 0.0, 0.5, 1.0]])
    bag = write_command_bag(tmp_path / "bag", [0.0, 0.002], u)
    course = ec.read_excitation_course(bag).for_muscles(MUSCLES)
    np.testing.assert_array_equal(course.values, u)
    np.testing.assert_allclose(course.at(0.001), u.mean(axis=0), rtol=0, atol=1e-15)
    with pytest.raises(ec.ExcitationFileError, match="no field 'excitation'; its fields are"):
        ec.read_excitation_course(bag, field="excitation")
    with pytest.raises(ec.ExcitationFileError, match="/muscle/state"):
        ec.read_excitation_course(bag, topic="/muscle/state")
    bad = write_command_bag(tmp_path / "bad", [0.0, 0.001], np.array([u[0], u[0] * 2]))
    with pytest.raises(ec.ExcitationFileError, match=r"message 1 \(time 0.001\): column 'BRA' = 1.2"):
        ec.read_excitation_course(bad)


def controller(body: str, **values):
    b = load_body(body)
    table = with_defaults(EXCITATION_PATTERN.parameters, b.controller_defaults("excitation_pattern"),
                          body)
    return EXCITATION_PATTERN.build(b, resolve(table, values), "generator")


def test_the_controller_adds_the_course_to_the_constant_and_the_pulse_and_clips(tmp_path):
    path = write(tmp_path, "c.sto", GOOD_STO)
    c = controller("arm26", excitation_file=str(path), excitation=[0.5] * 6,
                   pulse_excitation=[0.0, 0.0, 0.0, 0.0, 0.0, 0.1], pulse_start=0.0, pulse_end=0.5)
    course = ec.read_excitation_course(path).for_muscles(MUSCLES)
    for t in (0.0, 0.25, 0.75):
        alpha = c.step(t, None, None)[topics.CNS_COMMAND][:, 0]
        expected = np.clip(0.5 + course.at(t) + (np.arange(6) == 5) * 0.1 * (t < 0.5), 0.0, 1.0)
        np.testing.assert_array_equal(alpha, expected)
    with pytest.raises(ec.ExcitationFileError, match="name no muscle of the body"):
        controller("limblab-arm", excitation_file=str(path))


def load_tool():
    spec = importlib.util.spec_from_file_location(
        "reach_pattern", REPO / "tools" / "excitations" / "reach_pattern.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool


@pytest.mark.parametrize("name", ["centre-out-reach", "arm26-reach"])
def test_the_built_in_reach_files_are_the_tools_output_for_their_specs(name):
    spec_path = REPO / "models" / "excitations" / f"{name}.yaml"
    spec = yaml.safe_load(spec_path.read_text())
    made = load_tool().reach_course(spec, str(spec_path))
    committed = ec.read_excitation_course(spec_path.with_suffix(".sto"))
    assert committed.muscles == load_body(spec["body"]).muscle_names == made.muscles
    np.testing.assert_allclose(committed.values, made.values, rtol=0, atol=5e-7)  # %.6f
    np.testing.assert_allclose(committed.times, made.times, rtol=0, atol=5e-7)
    # triphasic: the agonists' first burst peaks before the antagonists', and they hold after
    ag, ant = (load_body(spec["body"]).muscle_names.index(spec["groups"][g][0])
               for g in ("agonist", "antagonist"))
    t = committed.times
    assert t[np.argmax(committed.values[:, ag])] < t[np.argmax(committed.values[:, ant])]
    assert committed.values[-1, ag] > committed.values[-1, ant] == spec["background"]

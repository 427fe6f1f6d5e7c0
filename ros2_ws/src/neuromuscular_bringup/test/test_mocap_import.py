"""nmloop import: C3D, TRC and mocap4r2 bags into the /mocap/markers bag (issue items 1, 3, 4).

The capture files of the round trips are written here with ezc3d (C3D), a plain text writer
(TRC) and rosbags (mocap4r2_msgs/msg/Markers), not with the importer. Tolerances:
C3D stores float32 millimetres (≤ 6e-5 mm at 1 m): C3D vs TRC/bag 1e-7 m; TRC (written with
10 decimals of a mm) vs bag (float64 m) 1e-9 m; the real C3D vs ezc3d's own values 1e-12 m.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from neuromuscular_bringup import bag_io
from neuromuscular_bringup.cli import main
from neuromuscular_bringup.mocap.frames import FrameTransform, vicon_to_model
from neuromuscular_bringup.mocap.gaps import GapError, fill_gaps
from neuromuscular_bringup.mocap.importer import import_capture
from neuromuscular_bringup.mocap.mapping import load_mapping, parse_mapping
from neuromuscular_bringup.mocap.mocap4r2 import MARKERS_TYPE, mocap4r2_typestore
from neuromuscular_bringup.mocap.readers import read_recording
from neuromuscular_bringup.mocap.recording import MocapError
from neuromuscular_common import topics

ROOT = Path(__file__).resolve().parents[4]
REAL_C3D = ROOT / "data" / "vicon-pyomeca" / "markers_analogs.c3d"
REAL_MAPPING = ROOT / "data" / "vicon-pyomeca" / "macaque-arm.mapping.yaml"

# ----------------------------------------------------------------- a synthetic capture

RATE, T, LABELS = 100.0, 60, ("RSHO", "RELB", "RWRA", "RFIN")
EMG_RATE, EMG_LABELS = 1000.0, ("Biceps", "Triceps")
GAPS = {"RELB": (10, 13), "RWRA": (40, 42)}          # [start, stop) frames missing: 3 and 2


def synthetic_mm() -> np.ndarray:
    """(T, 4, 3) smooth Vicon-frame positions, mm, with the GAPS as NaN."""
    t = np.arange(T) / RATE
    base = np.array([[0, 0, 1400], [0, -280, 1250], [250, -300, 1200], [330, -310, 1190.0]])
    x = base[None] + 80.0 * np.stack([np.sin(2 * t + k)[:, None] * np.array([1, 0.5, -0.3])
                                      for k in range(4)], axis=1)
    for name, (a, b) in GAPS.items():
        x[a:b, LABELS.index(name)] = np.nan
    return x


def synthetic_emg() -> np.ndarray:
    s = np.arange(int(T * EMG_RATE / RATE)) / EMG_RATE
    return np.stack([1e-3 * np.sin(60 * s), 5e-4 * np.cos(45 * s)], axis=1)


MAPPING = {"markers": {"shoulder": "RSHO", "elbow": "RELB", "wrist": ["RWRA", "RFIN"]},
           "frame": {"matrix": [[1, 0, 0], [0, 0, 1], [0, -1, 0]], "offset": [0.17, 0.25, 0.05]},
           "gaps": {"max_gap_s": 0.05}}


def write_c3d(path: Path, x_mm: np.ndarray, emg: np.ndarray | None) -> None:
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [RATE]
    c["parameters"]["POINT"]["LABELS"]["value"] = LABELS
    pts = np.ones((4, len(LABELS), T))
    pts[:3] = np.transpose(x_mm, (2, 1, 0))
    c["data"]["points"] = pts
    c.add_parameter("POINT", "UNITS", ["mm"])
    if emg is not None:
        c["parameters"]["ANALOG"]["RATE"]["value"] = [EMG_RATE]
        c["parameters"]["ANALOG"]["LABELS"]["value"] = EMG_LABELS
        c["data"]["analogs"] = emg.T[None]
    c.write(str(path))


def write_trc(path: Path, x_mm: np.ndarray, delimiter: str = "\t") -> None:
    d = delimiter
    lines = [d.join(["PathFileType", "4", "(X/Y/Z)", path.name]),
             d.join(["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate",
                     "OrigDataStartFrame", "OrigNumFrames"]),
             d.join([f"{RATE:g}", f"{RATE:g}", str(T), str(len(LABELS)), "mm", f"{RATE:g}", "1", str(T)]),
             d.join(["Frame#", "Time"] + [f for n in LABELS for f in (n, "", "")]),
             d.join(["", ""] + [f"{a}{i + 1}" for i in range(len(LABELS)) for a in "XYZ"]), ""]
    for k in range(T):
        vals = ["" if math.isnan(v) else f"{v:.10f}" for v in x_mm[k].ravel()]
        lines.append(d.join([str(k + 1), f"{k / RATE:.6f}"] + vals))
    path.write_text("\n".join(lines) + "\n")


def write_mocap4r2_bag(path: Path, x_m: np.ndarray, drop_frame: int | None = None) -> None:
    """Markers messages with rosbags; a NaN marker is left out of its message (as the driver
    does for an occluded marker); ``drop_frame``: a message not recorded at all."""
    from rosbags.rosbag2 import Writer

    store = mocap4r2_typestore()
    Markers, Marker = store.types[MARKERS_TYPE], store.types["mocap4r2_msgs/msg/Marker"]
    Header, Time = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]
    Point = store.types["geometry_msgs/msg/Point"]
    t0 = 1_700_000_000 * 10**9
    with Writer(path, version=9) as w:
        conn = w.add_connection("/markers", MARKERS_TYPE, typestore=store)
        for k in range(T):
            if k == drop_frame:
                continue
            stamp = t0 + k * 10_000_000
            mks = [Marker(id_type=0, marker_index=j, marker_name=n,
                          translation=Point(x=float(x_m[k, j, 0]), y=float(x_m[k, j, 1]), z=float(x_m[k, j, 2])))
                   for j, n in enumerate(LABELS) if not np.isnan(x_m[k, j]).any()]
            msg = Markers(header=Header(stamp=Time(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id="vicon"),
                          frame_number=1000 + k, markers=mks)
            w.write(conn, stamp, store.serialize_cdr(msg, MARKERS_TYPE))


def expected_model(x_mm: np.ndarray) -> np.ndarray:
    """The mapping's markers in the model frame by P 2.12 written out (NaN at gaps)."""
    x = x_mm * 1e-3
    cols = [x[:, 0], x[:, 1], 0.5 * (x[:, 2] + x[:, 3])]
    r = np.array(MAPPING["frame"]["matrix"], float)
    return np.stack(cols, axis=1) @ r.T + np.array(MAPPING["frame"]["offset"])


@pytest.fixture()
def mapping_file(tmp_path: Path) -> Path:
    import yaml

    p = tmp_path / "map.yaml"
    p.write_text(yaml.safe_dump(MAPPING, sort_keys=False))
    return p


def markers_of(bag: Path) -> bag_io.ArraySeries:
    return bag_io.read_arrays(bag, topics.MOCAP_MARKERS)


# ----------------------------------------------------------------- round trips

def test_c3d_trc_and_mocap4r2_bag_import_to_the_same_marker_bag(tmp_path: Path, mapping_file: Path) -> None:
    x = synthetic_mm()
    write_c3d(tmp_path / "cap.c3d", x, synthetic_emg())
    write_trc(tmp_path / "cap.trc", x)
    write_trc(tmp_path / "cap_comma.trc", x, delimiter=",")
    write_mocap4r2_bag(tmp_path / "cap_bag", x * 1e-3)
    series = {}
    for name in ("cap.c3d", "cap.trc", "cap_comma.trc", "cap_bag"):
        out = tmp_path / f"out_{name.replace('.', '_')}"
        summary = import_capture(tmp_path / name, mapping_file, out)
        assert len(summary["gaps_filled"]) == 2, summary["gaps_filled"]   # elbow 3, wrist 2 frames
        series[name] = markers_of(out)
    ref = series["cap.trc"]
    assert ref.entities == ("shoulder", "elbow", "wrist") and ref.fields == ("x", "y", "z")
    assert ref.values.shape == (T, 3, 3) and np.all(np.isfinite(ref.values))
    np.testing.assert_array_equal(ref.stamps_ns, np.arange(T) * 10_000_000)
    for name, s in series.items():
        np.testing.assert_array_equal(s.stamps_ns, ref.stamps_ns, err_msg=name)
        tol = 1e-7 if name == "cap.c3d" else 1e-9
        np.testing.assert_allclose(s.values, ref.values, rtol=0, atol=tol, err_msg=name)
    expected = expected_model(x)
    valid = np.isfinite(expected)
    np.testing.assert_allclose(ref.values[valid], expected[valid], rtol=0, atol=1e-12)
    # the filled frames lie on the smooth trajectory (a 3-frame gap of a 80 mm, 2 rad/s sine)
    truth = expected_model(synthetic_mm_without_gaps())
    assert np.abs(ref.values - truth).max() < 2e-6


def synthetic_mm_without_gaps() -> np.ndarray:
    global GAPS
    saved, GAPS = GAPS, {}
    try:
        return synthetic_mm()
    finally:
        GAPS = saved


def test_c3d_analog_channels_become_the_emg_topic(tmp_path: Path) -> None:
    write_c3d(tmp_path / "cap.c3d", synthetic_mm(), synthetic_emg())
    m = parse_mapping({**MAPPING, "emg": {"biceps": "Biceps", "triceps": "Triceps"}})
    import_capture(tmp_path / "cap.c3d", m, tmp_path / "out")
    emg = bag_io.read_arrays(tmp_path / "out", topics.MOCAP_EMG)
    assert emg.entities == ("biceps", "triceps") and emg.fields == ("emg",)
    np.testing.assert_array_equal(emg.stamps_ns, np.arange(T * 10) * 1_000_000)
    np.testing.assert_allclose(emg.values[:, :, 0], synthetic_emg(), rtol=0, atol=1e-9)  # float32 V


def test_a_dropped_bag_frame_is_a_gap_filled_like_the_others(tmp_path: Path, mapping_file: Path) -> None:
    x = synthetic_mm_without_gaps()
    write_mocap4r2_bag(tmp_path / "b", x * 1e-3, drop_frame=25)
    rec = read_recording(tmp_path / "b")
    assert rec.rate_hz == RATE and rec.n_frames == T and np.isnan(rec.positions_m[25]).all()
    assert rec.frame_numbers[25] == 1025
    summary = import_capture(tmp_path / "b", mapping_file, tmp_path / "out")
    assert len(summary["gaps_filled"]) == 3 and all("frames 1025-1025" in g for g in summary["gaps_filled"])
    np.testing.assert_allclose(markers_of(tmp_path / "out").values, expected_model(x), rtol=0, atol=1e-6)


# ----------------------------------------------------------------- the real recording

def test_real_c3d_imports_with_its_short_gaps_filled(tmp_path: Path) -> None:
    import ezc3d

    summary = import_capture(REAL_C3D, REAL_MAPPING, tmp_path / "real")
    assert summary["frames"] == 580 and summary["rate_hz"] == 100.0
    # Daphnee:LASTC (Marker_3) is the only mapped marker with gaps: 8 of 1-4 frames
    assert len(summary["gaps_filled"]) == 8
    assert all("Marker_3 (recorded Daphnee:LASTC)" in g for g in summary["gaps_filled"])
    assert "4 frames missing, frames 119-122" in summary["gaps_filled"][0]
    s = markers_of(tmp_path / "real")
    assert s.values.shape == (580, 10, 3) and np.all(np.isfinite(s.values))
    c = ezc3d.c3d(str(REAL_C3D))
    labels = list(c["parameters"]["POINT"]["LABELS"]["value"])
    raw = c["data"]["points"][:3] * 1e-3                      # (3, n, T), m
    m = load_mapping(REAL_MAPPING)
    elbow = 0.5 * (raw[:, labels.index("Daphnee:EPICl")] + raw[:, labels.index("Daphnee:EPICm")]).T
    np.testing.assert_allclose(s.values[:, s.entities.index("Elbow_JC")], m.frame.apply(elbow),
                               rtol=0, atol=1e-12)
    emg = bag_io.read_arrays(tmp_path / "real", topics.MOCAP_EMG)
    assert emg.values.shape == (11600, 10, 1)
    biceps = c["data"]["analogs"][0, list(c["parameters"]["ANALOG"]["LABELS"]["value"]).index("Biceps.EMG4")]
    np.testing.assert_array_equal(emg.values[:, emg.entities.index("bicep_lh"), 0], biceps)


def test_real_c3d_long_gaps_are_refused_naming_marker_and_frames(tmp_path: Path, capsys) -> None:
    import yaml

    m = yaml.safe_load(REAL_MAPPING.read_text())
    m["markers"]["Marker_7"] = "Daphnee:LARMl"     # 4- and 45-frame gaps
    m["markers"]["Marker_5"] = "Daphnee:STYLu"     # 14-, 3- and 12-frame gaps
    p = tmp_path / "m.yaml"
    p.write_text(yaml.safe_dump(m, sort_keys=False))
    with pytest.raises(GapError) as err:
        import_capture(REAL_C3D, p, tmp_path / "out")
    text = str(err.value)
    assert str(REAL_C3D) in text
    assert "Daphnee:LARMl): 45 frames missing, frames 131-175 (t = 1.300-1.740 s)" in text
    assert "Daphnee:STYLu): 14 frames missing, frames 138-151" in text
    assert "Daphnee:STYLu): 12 frames missing, frames 158-169" in text
    assert len(err.value.gaps) == 3 and not (tmp_path / "out").exists()
    # a limit of 0.5 s fills them all
    assert len(import_capture(REAL_C3D, p, tmp_path / "out2", max_gap_s=0.5)["gaps_filled"]) == 13
    # the command: exit 2, the message, no traceback
    assert main(["import", str(REAL_C3D), "--mapping", str(p), "--out", str(tmp_path / "o3")]) == 2
    errout = capsys.readouterr().err
    assert "45 frames missing" in errout and "Traceback" not in errout


# ----------------------------------------------------------------- malformed input

def _bad_files(tmp: Path) -> dict[str, Path]:
    write_c3d(tmp / "good.c3d", synthetic_mm(), None)
    data = (tmp / "good.c3d").read_bytes()
    files = {"garbage.c3d": b"not a c3d file at all" * 20, "truncated.c3d": data[: len(data) // 3]}
    for name, content in files.items():
        (tmp / name).write_bytes(content)
    write_trc(tmp / "good.trc", synthetic_mm())
    lines = (tmp / "good.trc").read_text().splitlines()
    bad = lines.copy()
    bad[10] = bad[10].replace(bad[10].split("\t")[3], "12.5x", 1)
    (tmp / "badnumber.trc").write_text("\n".join(bad) + "\n")
    (tmp / "noheader.trc").write_text("\n".join(lines[5:]) + "\n")
    (tmp / "short.trc").write_text("\n".join(lines[:3]) + "\n")
    hdr = lines.copy()
    hdr[2] = hdr[2].replace("mm", "furlong")
    (tmp / "units.trc").write_text("\n".join(hdr) + "\n")
    bag_io_path = tmp / "nomarkers_bag"
    with bag_io.BagWriter(bag_io_path, {topics.MOCAP_MARKERS: topics.ARRAY_TYPE}):
        pass
    (tmp / "notabag").mkdir()
    return {"garbage.c3d": tmp / "garbage.c3d", "truncated.c3d": tmp / "truncated.c3d",
            "badnumber.trc": tmp / "badnumber.trc", "noheader.trc": tmp / "noheader.trc",
            "short.trc": tmp / "short.trc", "units.trc": tmp / "units.trc",
            "nomarkers_bag": bag_io_path, "notabag": tmp / "notabag",
            "missing.c3d": tmp / "missing.c3d", "file.txt": tmp / "good.trc.txt"}


def test_malformed_files_give_a_clear_error_naming_the_file(tmp_path: Path, mapping_file: Path, capsys) -> None:
    files = _bad_files(tmp_path)
    (tmp_path / "good.trc.txt").write_text("x")
    expect = {"garbage.c3d": "not a C3D file", "truncated.c3d": "truncated C3D",
              "badnumber.trc": "line 11: not a number", "noheader.trc": "not a TRC file",
              "short.trc": "5 header lines", "units.trc": "unknown length units 'furlong'",
              "nomarkers_bag": "expected one mocap4r2_msgs/msg/Markers topic",
              "notabag": "not a rosbag2 bag", "missing.c3d": "no such capture file",
              "file.txt": "unknown capture format"}
    for name, path in files.items():
        with pytest.raises(MocapError) as err:
            import_capture(path, mapping_file, tmp_path / f"out_{name}")
        assert str(path) in str(err.value) and expect[name] in str(err.value), (name, str(err.value))
        assert main(["import", str(path), "--mapping", str(mapping_file), "--out",
                     str(tmp_path / f"cli_{name}")]) == 2
        errout = capsys.readouterr().err
        assert str(path) in errout and "Traceback" not in errout, name


def test_bad_mappings_name_the_file_and_key(tmp_path: Path) -> None:
    write_trc(tmp_path / "cap.trc", synthetic_mm())
    cases = {"unknown key(s) ['marker']": "marker: {a: RSHO}\n",
             "no marker 'NOPE' in the recording": "markers: {a: NOPE}\n",
             "not orthonormal": "markers: {a: RSHO}\nframe: {matrix: [[2, 0, 0], [0, 1, 0], [0, 0, 1]]}\n",
             "must be a non-empty name without commas": "markers: {'a,b': RSHO}\n",
             "not valid YAML": "markers: [\n",
             "names EMG channels": "markers: {a: RSHO}\nemg: {biceps: Biceps}\n"}
    for i, (message, text) in enumerate(cases.items()):
        p = tmp_path / f"m{i}.yaml"
        p.write_text(text)
        with pytest.raises(MocapError, match=message.replace("(", r"\(").replace(")", r"\)")
                           .replace("[", r"\[").replace("]", r"\]")):
            import_capture(tmp_path / "cap.trc", p, tmp_path / f"o{i}")


def test_an_existing_output_bag_is_not_overwritten(tmp_path: Path, mapping_file: Path) -> None:
    write_trc(tmp_path / "cap.trc", synthetic_mm())
    (tmp_path / "out").mkdir()
    assert main(["import", str(tmp_path / "cap.trc"), "--mapping", str(mapping_file),
                 "--out", str(tmp_path / "out")]) == 2


# ----------------------------------------------------------------- frames and gaps

def test_p212_vicon_to_model() -> None:
    # x_model = 1e-3 [[1,0,0],[0,0,1],[0,-1,0]] x_vicon + (0.17, 0.25, 0.05)
    np.testing.assert_allclose(vicon_to_model(np.array([1000.0, 2000.0, 3000.0])),
                               [1.17, 3.25, -1.95], rtol=0, atol=1e-15)
    f = FrameTransform.p212()
    x = np.random.default_rng(1).normal(size=(7, 3))
    np.testing.assert_allclose(f.inverse(f.apply(x)), x, rtol=0, atol=1e-15)


def test_gaps_cubic_fill_is_exact_on_a_cubic_and_edges_hold() -> None:
    t = np.arange(30.0)
    cubic = np.stack([1e-4 * t**3 - 2e-3 * t**2 + t, -t, 0.5 * t**2], axis=1)[:, None]
    x = cubic.copy()
    x[8:11] = np.nan
    x[:2] = np.nan
    x[28:, 0, 1] = np.nan                                     # one coordinate missing: the sample is
    out, gaps = fill_gaps(x, ["m"], 3, np.arange(1, 31), 100.0)
    assert [(g.start, g.stop) for g in gaps] == [(0, 2), (8, 11), (28, 30)]
    np.testing.assert_allclose(out[8:11], cubic[8:11], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(out[:2], np.repeat(cubic[2:3], 2, axis=0))
    np.testing.assert_array_equal(out[28:], np.repeat(cubic[27:28], 2, axis=0))
    with pytest.raises(GapError, match=r"marker m: 3 frames missing, frames 9-11 \(t = 0.080-0.100 s\)"):
        fill_gaps(x, ["m"], 2, np.arange(1, 31), 100.0, "src")


def test_the_shipped_example_bag_is_the_import_of_the_real_c3d(tmp_path: Path) -> None:
    import_capture(REAL_C3D, REAL_MAPPING, tmp_path / "fresh")
    for topic in (topics.MOCAP_MARKERS, topics.MOCAP_EMG):
        shipped = bag_io.read_arrays(ROOT / "bags" / "mocap" / "pyomeca-arm", topic)
        fresh = bag_io.read_arrays(tmp_path / "fresh", topic)
        assert shipped.entities == fresh.entities
        np.testing.assert_array_equal(shipped.stamps_ns, fresh.stamps_ns)
        np.testing.assert_array_equal(shipped.values, fresh.values)


# ----------------------------------------------------------------- registration

def test_registration_undoes_a_rigid_motion_of_the_segment_exactly() -> None:
    """A cloud moved rigidly frame by frame, registered on its first frame's segment markers
    (both methods), is the first frame again (1e-12 m); the residual is 0 (1e-12)."""
    from neuromuscular_bringup.mocap.frames import register_frames
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(4)
    names = ("ij", "px", "c7", "t8", "elbow")
    base = np.array([[0.0, 0.0, 0.0], [0.04, -0.17, -0.01], [-0.09, 0.05, 0.0],
                     [-0.15, -0.13, -0.02], [-0.1, -0.3, 0.25]])
    rot = Rotation.from_rotvec(rng.normal(scale=0.2, size=(6, 3))).as_matrix()
    moved = np.einsum("kij,mj->kmi", rot, base) + rng.normal(scale=0.05, size=(6, 1, 3))
    targets = {n: base[i] for i, n in enumerate(names[:4])}
    for method in ("points", "isb_thorax"):
        out, rms = register_frames(moved, names, targets, method)
        np.testing.assert_allclose(out, np.broadcast_to(base, out.shape), rtol=0, atol=1e-12)
        assert rms.max() < 1e-12, method


def test_the_isb_thorax_frame_is_right_handed_with_y_up_and_z_right() -> None:
    from neuromuscular_bringup.mocap.frames import isb_thorax_frame

    r, o = isb_thorax_frame(np.zeros(3), np.array([0.04, -0.17, 0.0]),
                            np.array([-0.09, 0.05, 0.0]), np.array([-0.15, -0.13, 0.0]))
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)
    assert r[1, 1] > 0.9 and r[2, 2] == pytest.approx(1.0) and r[0, 0] > 0.9   # the model's axes
    assert np.array_equal(o, np.zeros(3))


def test_bad_registration_blocks_name_the_file_and_key(tmp_path: Path) -> None:
    write_trc(tmp_path / "cap.trc", synthetic_mm())
    head = "markers: {a: RSHO, b: RELB, c: RWRA, d: RSHO}\nframe:\n  register:\n"
    cases = {"is not one of ['points', 'isb_thorax']":
                 "    method: best\n    markers: {a: [0, 0, 0], b: [1, 0, 0], c: [0, 1, 0]}\n",
             "isb_thorax takes exactly ['ij', 'px', 'c7', 't8']":
                 "    method: isb_thorax\n    markers: {a: [0, 0, 0], b: [1, 0, 0], c: [0, 1, 0]}\n",
             "are collinear": "    markers: {a: [0, 0, 0], b: [1, 0, 0], c: [2, 0, 0]}\n",
             "frame/register/e: not a marker of 'markers'":
                 "    markers: {a: [0, 0, 0], b: [1, 0, 0], e: [0, 1, 0]}\n",
             "must be 3 finite numbers": "    markers: {a: [0, 0], b: [1, 0, 0], c: [0, 1, 0]}\n",
             "at least 3 model markers": "    markers: {a: [0, 0, 0], b: [1, 0, 0]}\n"}
    for i, (message, text) in enumerate(cases.items()):
        p = tmp_path / f"r{i}.yaml"
        p.write_text(head + text)
        with pytest.raises(MocapError) as err:
            import_capture(tmp_path / "cap.trc", p, tmp_path / f"o{i}")
        assert str(p) in str(err.value) and message in str(err.value), (message, str(err.value))
        assert not (tmp_path / f"o{i}").exists()

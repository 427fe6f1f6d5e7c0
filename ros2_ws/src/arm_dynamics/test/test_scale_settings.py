"""arm_dynamics.scale_settings: segment factors from marker pairs (OpenSim's Scale tool).

Reference: ``test/data/scale_tool_reference_macaque-arm.json``, what OpenSim 4.6's ScaleTool
(ModelScaler with the limblab ``scaleSettings.xml``: measurements, then the manual scales;
preserve mass distribution, 11.2 kg) computes for ``macaque-arm.osim`` from
``test/data/scale_tool_subject.trc`` (``tools/opensim/scale_tool_reference.py``; the TRC is
written by :func:`write_subject_trc`). Tolerances: experimental distances 1e-12 relative (the
same TRC numbers); model distances and factors 5e-6 relative (OpenSim reads the OpenSim 3.0
file's joint locations at 6 significant digits, test_osim_scaling.py: ≤ 5e-7 m on ≈ 0.1 m;
measured 2.2e-6 on the humerus pair, which spans the shoulder and elbow joints); the scale
file's per-body factors (6 digits) 1e-5; masses 1e-9 relative; scaled marker locations 5e-6
relative.
"""
from __future__ import annotations

import dataclasses

import json
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics import scale_settings as ss
from arm_dynamics.osim import OsimError, load_osim, parse_osim
from arm_dynamics.skeleton import find_model_file

DATA = Path(__file__).resolve().parent / "data"
TRC = DATA / "scale_tool_subject.trc"
REF = DATA / "scale_tool_reference_macaque-arm.json"
MODEL = "macaque-arm/macaque-arm.osim"
SETTINGS = "limblab-monkey-arm/scaleSettings.xml"
SPREAD, JITTER_MM, FRAMES = 1.3, 1.0, 11


def subject_markers() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Times (11,) and marker → (11, 3) m: the model's default-pose markers spread by 1.3
    about Shoulder_JC, with a seeded uniform ±1 mm jitter per frame."""
    model = load_osim(find_model_file(MODEL))
    mm = ss.model_marker_positions(model)
    centre = mm["Shoulder_JC"]
    rng = np.random.default_rng(5)
    times = np.linspace(0.0, 1.0, FRAMES)
    return times, {n: centre + SPREAD * (p - centre) + rng.uniform(-1e-3, 1e-3, (FRAMES, 3)) * JITTER_MM
                   for n, p in mm.items()}


def write_subject_trc(path: Path = TRC) -> None:
    """The committed TRC (mm, 10 decimals), the input of the OpenSim reference."""
    times, markers = subject_markers()
    names = list(markers)
    lines = ["PathFileType\t4\t(X/Y/Z)\tscale_tool_subject.trc",
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
             f"10\t10\t{FRAMES}\t{len(names)}\tmm\t10\t1\t{FRAMES}",
             "Frame#\tTime\t" + "\t".join(f"{n}\t\t" for n in names),
             "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(names))), ""]
    for k, t in enumerate(times):
        vals = [f"{1e3 * v:.10f}" for n in names for v in markers[n][k]]
        lines.append(f"{k + 1}\t{t:.6f}\t" + "\t".join(vals))
    path.write_text("\n".join(lines) + "\n")


def trc_markers() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    rows = [l.split("\t") for l in TRC.read_text().splitlines()]
    names = [rows[3][2 + 3 * i] for i in range((len(rows[3]) - 2) // 3) if rows[3][2 + 3 * i]]
    data = np.array([[float(v) for v in r] for r in rows[6:] if r and r[0]])
    return data[:, 1], {n: 1e-3 * data[:, 2 + 3 * i: 5 + 3 * i] for i, n in enumerate(names)}


@pytest.fixture(scope="module")
def ref() -> dict:
    return json.loads(REF.read_text())


def test_the_committed_trc_is_write_subject_trc(tmp_path: Path) -> None:
    write_subject_trc(tmp_path / "s.trc")
    assert (tmp_path / "s.trc").read_text() == TRC.read_text()


def test_settings_parse() -> None:
    s = ss.load_scale_settings(find_model_file(SETTINGS))
    assert s.mass == 11.2 and s.preserve_mass_distribution and s.scaling_order == ("measurements", "manualScale")
    assert [(m.name, m.marker_pairs) for m in s.measurements] == [
        ("humerus", (("Shoulder_JC", "Pronation_Pt1"),)), ("radius", (("Pronation_Pt1", "Marker_4"),)),
        ("ulna", (("Marker_6", "Marker_5"),))]
    assert s.measurements[1].bodies == {"radius_jcc": (0, 1, 2), "radius": (0, 1, 2), "radius1": (0, 1, 2)}
    assert s.manual == {b: (1.25, 1.25, 1.25) for b in ("ground", "sternum", "clavicle", "scapula", "hand")}
    assert s.time_range == (0.0, 1.0)


def test_factors_match_opensim_scale_tool(ref: dict) -> None:
    settings = ss.load_scale_settings(find_model_file(SETTINGS))
    times, markers = trc_markers()
    model = load_osim(find_model_file(MODEL))
    mm = ss.model_marker_positions(model)
    factors, measured = ss.body_scale_factors(settings, model, markers, times)
    assert set(measured) == set(ref["measurements"])
    for name, r in ref["measurements"].items():
        (pair,) = r["pairs"]
        a, b = pair["markers"]
        d_exp = float(np.mean(np.linalg.norm(markers[a] - markers[b], axis=1)))
        assert d_exp == pytest.approx(pair["experimental"], rel=1e-12), name
        assert float(np.linalg.norm(mm[a] - mm[b])) == pytest.approx(pair["model"], rel=5e-6), name
        assert measured[name] == pytest.approx(r["factor"], rel=5e-6), name
    opensim = {b: f for b, f in ref["body_factors_6_digits"].items() if f != [1.0, 1.0, 1.0]}
    assert set(factors) == set(opensim)
    for body, f in factors.items():
        np.testing.assert_allclose(f, opensim[body], rtol=1e-5, err_msg=body)
    # the spread is 1.3 on every pair, give or take the jitter
    for name, s in measured.items():
        assert abs(s - SPREAD) < 0.03, (name, s)


def test_scaled_model_matches_opensim(ref: dict) -> None:
    # the MarkerPlacer off, as the reference ran OpenSim's ScaleTool (its time range, 2-3 s,
    # holds none of the 0-1 s frames; marker placement: test_osim_markers.py)
    settings = dataclasses.replace(ss.load_scale_settings(find_model_file(SETTINGS)), placement=None)
    times, markers = trc_markers()
    text, summary = ss.scale_model_to_subject(find_model_file(MODEL), settings, markers, times)
    scaled = parse_osim(text, "scaled")
    masses = {b.name: b.mass for b in scaled.bodies}
    for body, m in ref["masses"].items():
        assert abs(masses[body] - m) <= 1e-9 * max(m, 1e-12), body
    assert abs(sum(masses.values()) - 11.2) < 1e-9
    for mk in scaled.markers:
        np.testing.assert_allclose(mk.location, ref["markers"][mk.name], rtol=5e-6, atol=1e-12, err_msg=mk.name)
    assert all(0.5 < r < 2.0 for r in summary["length_ratios"].values())


def test_fmax_rule_and_mtu_parameters() -> None:
    assert ss.scaled_max_isometric_force(100.0, 1.5) == pytest.approx(225.0, rel=1e-15)
    assert ss.scaled_max_isometric_force(100.0, 1.5, "none") == 100.0
    with pytest.raises(ValueError, match="F_max rule"):
        ss.scaled_max_isometric_force(100.0, 1.5, "cubic")
    out = ss.scale_mtu_parameters([{"name": "b", "optimal_fibre_length": 0.04, "tendon_slack_length": 0.08,
                                    "max_isometric_force": 100.0}], {"b": 2.0})
    assert out[0]["optimal_fibre_length"] == 0.08 and out[0]["tendon_slack_length"] == 0.16
    assert out[0]["max_isometric_force"] == 400.0


def test_missing_experimental_marker_is_named() -> None:
    settings = ss.load_scale_settings(find_model_file(SETTINGS))
    times, markers = trc_markers()
    del markers["Pronation_Pt1"]
    with pytest.raises(OsimError, match="no experimental marker 'Pronation_Pt1'"):
        ss.body_scale_factors(settings, load_osim(find_model_file(MODEL)), markers, times)

"""What OpenSim 4.6's ScaleTool (ModelScaler, measurement-based) computes for macaque-arm.

Run with the OpenSim venv, never at run or test time:

    .venv-opensim/bin/python tools/opensim/scale_tool_reference.py

Input: ``ros2_ws/src/arm_dynamics/test/data/scale_tool_subject.trc`` (committed; written by
``arm_dynamics/test/test_scale_settings.py::write_subject_trc`` — the macaque-arm markers at
the default pose, spread by 1.3 about the shoulder centre with a seeded ±1 mm jitter, 11
frames over 0–1 s). Settings: ``models/limblab-monkey-arm/scaleSettings.xml`` with the model
file, the marker file and the MarkerPlacer off (``apply`` false), as is otherwise (measurements
then manual scales; preserve mass distribution, 11.2 kg). Writes
``ros2_ws/src/arm_dynamics/test/data/scale_tool_reference_macaque-arm.json``: the scale set
OpenSim computed (per measurement the marker-pair distances and the factor, from its log;
per body factors at the scale file's 6 digits), the scaled body masses, and the scaled markers' locations.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import opensim as osim

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models/macaque-arm/macaque-arm.osim"
SETTINGS = ROOT / "models/limblab-monkey-arm/scaleSettings.xml"
DATA = ROOT / "ros2_ws/src/arm_dynamics/test/data"
TRC = DATA / "scale_tool_subject.trc"
OUT = DATA / "scale_tool_reference_macaque-arm.json"


def parse_log(text: str) -> dict:
    """Per measurement, its pairs' model and experimental distances and the overall factor,
    at full precision from OpenSim's log (the scale file keeps 6 significant digits)."""
    out: dict = {}
    current = None
    for line in text.splitlines():
        line = line.split("] ", 1)[-1].strip()
        if line.startswith("Measurement '"):
            current = line.split("'")[1]
            out[current] = {"pairs": []}
        elif current and line.startswith("pair "):
            names = line.split("(")[1].split(")")[0].split(", ")
            model = float(line.split("model = ")[1].split(",")[0])
            exp = float(line.split("experimental = ")[1])
            out[current]["pairs"].append({"markers": names, "model": model, "experimental": exp})
        elif current and line.startswith("overall scale factor = "):
            out[current]["factor"] = float(line.split("= ")[1])
    return out


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        scale_file = Path(tmp) / "scales.xml"
        tool = osim.ScaleTool(str(SETTINGS))
        tool.getGenericModelMaker().setModelFileName(str(MODEL))
        scaler = tool.getModelScaler()
        scaler.setMarkerFileName(str(TRC))
        scaler.setOutputScaleFileName(str(scale_file))
        scaler.setOutputModelFileName(str(Path(tmp) / "scaled.osim"))
        tool.getMarkerPlacer().setApply(False)
        model = tool.createModel()
        model.initSystem()
        log = Path(tmp) / "scale.log"
        sys.stdout.flush()
        saved = os.dup(1)
        with open(log, "w") as f:                 # OpenSim's logger writes to the C stdout
            os.dup2(f.fileno(), 1)
            try:
                ok = scaler.processModel(model, "", tool.getSubjectMass())
            finally:
                os.dup2(saved, 1)
        if not ok:
            raise SystemExit("ModelScaler.processModel failed")
        measurements = parse_log(log.read_text())
        factors = {}
        for s in ET.parse(scale_file).getroot().iter("Scale"):
            factors[s.findtext("segment").strip()] = [float(x) for x in s.findtext("scales").split()]
        bodies = model.getBodySet()
        masses = {bodies.get(i).getName(): bodies.get(i).getMass() for i in range(bodies.getSize())}
        markers = model.getMarkerSet()
        locs = {}
        for i in range(markers.getSize()):
            v = markers.get(i).get_location()
            locs[markers.get(i).getName()] = [v.get(0), v.get(1), v.get(2)]
    OUT.write_text(json.dumps({"opensim_version": osim.GetVersionAndDate(),
                               "model": str(MODEL.relative_to(ROOT)), "trc": str(TRC.relative_to(ROOT)),
                               "subject_mass_kg": tool.getSubjectMass(),
                               "measurements": measurements,
                               "body_factors_6_digits": factors, "masses": masses, "markers": locs},
                              indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()

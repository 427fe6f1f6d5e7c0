"""What OpenSim 4.6's ScaleTool (ModelScaler + MarkerPlacer) makes of the TSM on the recording.

Run with the OpenSim venv (``make opensim-env``), never at run or test time:

    .venv-opensim/bin/python tools/opensim/marker_placer_reference.py

Input: the shipped ``tsm-shoulder`` body's .osim (the thorax locked), the settings
``data/vicon-pyomeca/tsm-shoulder.scale.xml`` as they are (their marker set
``tsm-shoulder.markers.xml`` added by the GenericModelMaker), and
``ros2_ws/src/neuromuscular_bringup/test/data/tsm_static_pose.trc`` (committed; written by
``test_tsm_recording.py::write_static_trc``: the first 0.1 s of ``bags/mocap/pyomeca-tsm``, 11
frames, model frame, mm) as both the ModelScaler's and the MarkerPlacer's marker file. Writes
``ros2_ws/src/neuromuscular_bringup/test/data/tsm_marker_placer_reference.json``: the
measurements' factors (from OpenSim's log, full precision), the static pose OpenSim's IK found
(rad), and every marker's location in its body's frame in the placed model (m; OpenSim's
MarkerPlacer deletes the model's markers that the static pose lacks).
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path

import opensim as osim

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scale_tool_reference import parse_log  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "ros2_ws/src/neuromuscular_common/neuromuscular_common/bodies/tsm-shoulder/tsm-shoulder.osim"
SETTINGS = ROOT / "data/vicon-pyomeca/tsm-shoulder.scale.xml"
DATA = ROOT / "ros2_ws/src/neuromuscular_bringup/test/data"
TRC = DATA / "tsm_static_pose.trc"
OUT = DATA / "tsm_marker_placer_reference.json"


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tool = osim.ScaleTool(str(SETTINGS))
        maker = tool.getGenericModelMaker()
        maker.setModelFileName(str(MODEL))
        maker.setMarkerSetFileName(str(SETTINGS.parent / maker.getMarkerSetFileName()))
        scaler = tool.getModelScaler()
        scaler.setMarkerFileName(str(TRC))
        scaler.setOutputModelFileName(str(Path(tmp) / "scaled.osim"))
        placer = tool.getMarkerPlacer()
        placer.setMarkerFileName(str(TRC))
        placer.setOutputModelFileName(str(Path(tmp) / "placed.osim"))
        placer.setOutputMotionFileName(str(Path(tmp) / "static.mot"))
        log = Path(tmp) / "scale.log"
        sys.stdout.flush()
        saved = os.dup(1)
        with open(log, "w") as f:                 # OpenSim's logger writes to the C stdout
            os.dup2(f.fileno(), 1)
            try:
                model = tool.createModel()
                model.initSystem()
                ok = scaler.processModel(model, "", tool.getSubjectMass())
                ok = ok and placer.processModel(model, "")
            finally:
                os.dup2(saved, 1)
        if not ok:
            raise SystemExit(f"ScaleTool failed; its log:\n{log.read_text()}")
        measurements = parse_log(log.read_text())
        state = model.initSystem()
        motion = osim.Storage(str(Path(tmp) / "static.mot"))
        labels = motion.getColumnLabels()
        row = motion.getStateVector(0).getData()
        in_degrees = motion.isInDegrees()
        pose = {}
        coords = model.getCoordinateSet()
        for i in range(1, labels.getSize()):
            name = labels.get(i)
            if name.endswith("/value"):                     # /jointset/<joint>/<coord>/value
                name = name.split("/")[-2]
            if coords.contains(name):
                c = coords.get(name)
                v = row.get(i - 1)
                if in_degrees and c.getMotionType() == 1:      # rotational
                    v = v * 3.141592653589793 / 180.0
                pose[name] = v
        markers = model.getMarkerSet()
        locs = {}
        for i in range(markers.getSize()):
            v = markers.get(i).get_location()
            locs[markers.get(i).getName()] = [v.get(0), v.get(1), v.get(2)]
        del state
    OUT.write_text(json.dumps({
        "opensim_version": osim.GetVersionAndDate(), "model": str(MODEL.relative_to(ROOT)),
        "settings": str(SETTINGS.relative_to(ROOT)), "trc": str(TRC.relative_to(ROOT)),
        "measurements": measurements, "static_pose": pose, "markers": locs}, indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()

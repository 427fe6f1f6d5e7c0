"""The shipped body ``tsm-shoulder`` is what ``nmloop model import`` makes of the
thoracoscapular shoulder model (models/tsm-shoulder, CC BY 4.0), its six ground_thorax_*
coordinates locked at their default values, with the exact paths (``--paths exact``: the
polynomial surrogate misses the acceptance on 29 of its 33 muscles over the .osim's ranges):

    nmloop model import models/tsm-shoulder/TSM_subject_noWeight.osim --name tsm-shoulder \\
        --out .../bodies/tsm-shoulder --paths exact --lock ground_thorax_rot_x=<default> ...

The body directory is shipped without the mesh copies (``Geometry/``: the repository has them
in models/tsm-shoulder/, and no part of the loop reads them)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from arm_dynamics.osim import load_osim
from neuromuscular_bringup import model_import as mi
from neuromuscular_common.body import available_bodies, load_body

ROOT = Path(__file__).resolve().parents[4]
TSM = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
SHIPPED = ROOT / "ros2_ws/src/neuromuscular_common/neuromuscular_common/bodies/tsm-shoulder"


def thorax_locks() -> list[str]:
    model = load_osim(TSM, urdf_skeleton=False)
    return [f"{c.name}={c.default_value!r}" for c in model.coordinates
            if c.name.startswith("ground_thorax_")]


def test_the_shipped_body_is_the_commands_output(tmp_path):
    out = tmp_path / "tsm-shoulder"
    mi.import_model(TSM, "tsm-shoulder", out, locks=thorax_locks(), paths="exact")
    made = {p.relative_to(out) for p in out.rglob("*") if p.is_file()}
    shipped = {p.relative_to(SHIPPED) for p in SHIPPED.rglob("*") if p.is_file()}
    assert shipped == {p for p in made if p.parts[0] != "Geometry"}
    for rel in shipped:
        assert (out / rel).read_bytes() == (SHIPPED / rel).read_bytes(), rel
    for rel in made - shipped:         # the meshes, as the repository has them
        assert (out / rel).read_bytes() == (TSM.parent / rel).read_bytes()


def test_the_body_is_found_by_name_and_is_the_opensim_model():
    assert available_bodies()["tsm-shoulder"] == SHIPPED / "tsm-shoulder.yaml"
    body = load_body("tsm-shoulder")
    model = load_osim(TSM, urdf_skeleton=False)
    assert body.joint_names == tuple(n for n in model.coordinate_names
                                     if not n.startswith("ground_thorax_"))
    assert body.muscle_names == tuple(m.name for m in model.muscles)
    params = body.muscle_model.parameters
    assert params["paths"] == str(SHIPPED / "tsm-shoulder.osim")
    assert params["activation_model"] == "opensim"
    # Millard's OpenSim default fibre damping (the file sets none), its rigid tendons
    assert [m.parameters["fiber_damping"] for m in body.muscles] == [0.1] * 33
    rigid = [m.name for m in model.muscles if m.properties.ignore_tendon_compliance]
    assert [m.name for m in body.muscles if m.parameters.get("tendon") == "rigid"] == rigid
    assert body.plant.parameters["ligaments"] is False and body.plant.parameters["dampers"] is False
    locked = load_osim(SHIPPED / "tsm-shoulder.osim", urdf_skeleton=False)
    for c, source in zip(locked.coordinates, model.coordinates):
        assert c.locked == c.name.startswith("ground_thorax_")
        assert np.isclose(c.default_value, source.default_value, rtol=0, atol=0)

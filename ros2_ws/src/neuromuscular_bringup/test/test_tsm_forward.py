"""Issue 17's acceptance on the TSM: ``body-excitation`` on the thoracoscapular shoulder, its
six thorax coordinates locked, every muscle at excitation 0.2 from the default pose, keeps
every joint angle within 3° of OpenSim 4.6's forward simulation of the same model and input
(accuracy 1e-4) over the first 0.3 s; OpenSim's wall time is reported beside ours.

The reference is ``test/data/tsm_forward_reference.json`` (tools/opensim/tsm_forward_reference.py,
side venv). The body is the shipped ``tsm-shoulder`` (``nmloop model import`` of
models/tsm-shoulder/TSM_subject_noWeight.osim with the six ``ground_thorax_*`` locked at their
defaults and ``--paths exact``: test_tsm_body.py keeps it equal to the command's output). What
the match rests on, each measured by this comparison: OpenSim's assembly of the default pose
(the plant's initial state), its Millard fibre damping (β = 0.1: without it the elbow and
forearm drift 15-35° from OpenSim by 0.3 s), no seed ligaments or dampers, OpenSim's
activation model and its force-based moment arms.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from neuromuscular_common import topics

REFERENCE = Path(__file__).parent / "data" / "tsm_forward_reference.json"
TOLERANCE_DEG = 3.0      # issue 17's acceptance
BODY = "tsm-shoulder"


def test_the_reference_is_opensims_run_of_the_acceptance():
    """What the reference holds is the acceptance's run: thorax locked (constant to float
    rounding over the run), 0.2 on every muscle, accuracy 1e-4, 0.3 s every 10 ms."""
    ref = json.loads(REFERENCE.read_text())
    assert (ref["excitation"], ref["accuracy"], ref["duration_s"]) == (0.2, 1e-4, 0.3)
    assert ref["locked"] == [c for c in ref["coordinates"] if c.startswith("ground_thorax_")]
    assert len(ref["locked"]) == 6
    t, q = np.array(ref["times_s"]), np.array(ref["q"])
    np.testing.assert_allclose(t, np.arange(31) * 0.01, atol=1e-12)
    locked = [ref["coordinates"].index(c) for c in ref["locked"]]
    assert np.ptp(q[:, locked], axis=0).max() < 1e-12
    free = [i for i in range(len(ref["coordinates"])) if i not in locked]
    assert np.ptp(q[:, free], axis=0).min() > 0.01   # every free coordinate moves (> 0.6°)


def test_body_excitation_on_the_tsm_follows_opensims_forward_simulation():
    from neuromuscular_bringup.inprocess import run_inprocess
    from neuromuscular_bringup.scenarios import load_scenario
    ref = json.loads(REFERENCE.read_text())
    s = load_scenario("body-excitation", body=BODY)
    t0 = time.perf_counter()
    run = run_inprocess(s)
    wall = time.perf_counter() - t0
    js = run.joints(topics.JOINT_STATES)
    t_ref, q_ref = np.array(ref["times_s"]), np.array(ref["q"])
    times = np.asarray(js.stamps_ns) * 1e-9
    worst = {}
    for j, name in enumerate(js.names):
        if name in ref["locked"]:
            continue
        ours = np.interp(t_ref, times, js.position[:, j])
        worst[name] = float(np.rad2deg(np.abs(ours - q_ref[:, ref["coordinates"].index(name)]).max()))
    print(f"TSM body-excitation 0.3 s: ours {wall:.2f} s in process, OpenSim 4.6 "
          f"{ref['wall_s']:.2f} s; worst angle error {max(worst.values()):.2f}° ({worst})")
    assert max(worst.values()) < TOLERANCE_DEG, worst

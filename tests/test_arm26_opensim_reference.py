"""The chain markers → IK → ID → SO → CMC on arm26 against OpenSim's own results.

Inputs: `models/opensim-arm26/arm26_elbow_flex.trc` and OpenSim's results in `reference/`
with their setup files (IK: the three markers, weight 1; ID and SO: coordinates low-passed at
6 Hz; SO: min Σ a², use_muscle_physiology, no reserve actuators). The project's code runs the
same steps: `arm_dynamics.inverse_kinematics`, `cns_controller.inverse_dynamics` (OpenSim's
padding + 3rd-order Butterworth forward-backward + quintic spline) and
`cns_controller.static_optimization` with OpenSim's SO muscle model (`OPENSIM_SO`).

Bounds (the issue's acceptance): IK ≤ 1° RMS per coordinate; ID ≤ 5 % of each coordinate's
peak, RMS; SO ≤ 0.03 RMS per muscle. CMC (P 2.16-2.19) on the IK angles: forward-simulated
angles within 2° RMS of the reference, reserves < 10 % of the muscle torques (RMS per joint),
activations in [0.01, 1]. The measured figures are in cns_controller/README.md; print them with

    .venv/bin/python tests/test_arm26_opensim_reference.py
"""
from __future__ import annotations

import functools
import sys
from pathlib import Path

if __name__ == "__main__":     # run as a script: the packages' sources, as pytest's conftest
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    import conftest  # noqa: F401

import numpy as np
import pytest

from opensim_results import ARM26, read_storage, read_trc
from arm_dynamics import rigid_body as rbm
from arm_dynamics.inverse_kinematics import solve_ik
from arm_dynamics.osim import load_osim
from cns_controller.computed_muscle_control import simulate_cmc
from cns_controller.inverse_dynamics import (JointTrajectory, filtered_kinematics,
                                             inverse_dynamics_torques)
from cns_controller.static_optimization import OPENSIM_SO, MuscleSet, static_optimization
from neuromuscular_common.body import load_body

REFERENCE = ARM26 / "reference"


def rms(x, axis=0):
    return np.sqrt(np.mean(np.asarray(x) ** 2, axis=axis))


@functools.lru_cache(maxsize=None)
def chain():
    """Every figure of the comparison (computed once)."""
    rb = rbm.from_osim(load_osim(ARM26 / "arm26.osim"))
    t, names, markers = read_trc(ARM26 / "arm26_elbow_flex.trc")
    t_ik, coords, q_osim = read_storage(REFERENCE / "arm26_InverseKinematics.mot")
    _, id_labels, tau_osim = read_storage(REFERENCE / "arm26_InverseDynamics.sto")
    _, muscles, a_osim = read_storage(REFERENCE / "arm26_StaticOptimization_activation.sto")
    assert coords == list(rb.coordinate_names)
    assert id_labels == [f"{c}_moment" for c in coords]
    ik = solve_ik(rb, names, markers)
    out = {"coordinates": coords, "muscles": muscles,
           "ik_rms_deg": np.rad2deg(rms(ik.position - q_osim)),
           "ik_marker_rms_mm": 1e3 * float(np.max(ik.rms_error))}
    ms = MuscleSet.from_body(load_body("arm26"))
    assert list(ms.muscle_names) == muscles
    peak = np.max(np.abs(tau_osim), axis=0)
    for source, q_in in (("ours", ik.position), ("opensim", q_osim)):
        q, qd, qdd = filtered_kinematics(t_ik, q_in)
        tau = inverse_dynamics_torques(rb, q, qd, qdd)
        out[f"id_{source}_pct"] = 100 * rms(tau - tau_osim) / peak
        so = static_optimization(ms, q, qd, tau, **OPENSIM_SO)
        out[f"so_{source}_rms"] = rms(so.activation - a_osim)
    run = simulate_cmc("arm26", JointTrajectory.from_samples(t_ik, ik.position), 1.0)
    out["cmc_rms_deg"] = np.rad2deg(rms(run.position - run.reference_position))
    out["cmc_reserve_ratio"] = rms(run.reserve_torque) / rms(run.muscle_torque)
    out["cmc_activation_range"] = (float(run.activation.min()), float(run.activation.max()))
    return out


def test_inverse_kinematics_matches_opensim_within_one_degree():
    c = chain()
    assert np.all(c["ik_rms_deg"] < 1.0), c["ik_rms_deg"]


@pytest.mark.parametrize("source", ["ours", "opensim"])
def test_inverse_dynamics_matches_opensim_within_five_percent_of_peak(source):
    c = chain()
    assert np.all(c[f"id_{source}_pct"] < 5.0), c[f"id_{source}_pct"]


@pytest.mark.parametrize("source", ["ours", "opensim"])
def test_static_optimization_matches_opensim_within_0_03(source):
    c = chain()
    assert np.all(c[f"so_{source}_rms"] < 0.03), c[f"so_{source}_rms"]


def test_cmc_tracks_the_ik_angles_with_small_reserves():
    c = chain()
    assert np.all(c["cmc_rms_deg"] < 2.0), c["cmc_rms_deg"]
    assert np.all(c["cmc_reserve_ratio"] < 0.1), c["cmc_reserve_ratio"]
    lo, hi = c["cmc_activation_range"]
    assert lo >= 0.01 - 1e-12 and hi <= 1.0


if __name__ == "__main__":
    c = chain()
    np.set_printoptions(precision=4, suppress=False)
    print("coordinates", c["coordinates"])
    print(f"IK RMS vs OpenSim (deg)       {c['ik_rms_deg']}  (marker fit RMS ≤ {c['ik_marker_rms_mm']:.3f} mm)")
    print(f"ID RMS / peak, our IK (%)     {c['id_ours_pct']}")
    print(f"ID RMS / peak, OpenSim IK (%) {c['id_opensim_pct']}")
    print("muscles", c["muscles"])
    print(f"SO RMS, our IK                {c['so_ours_rms']}")
    print(f"SO RMS, OpenSim IK            {c['so_opensim_rms']}")
    print(f"CMC tracking RMS (deg)        {c['cmc_rms_deg']}")
    print(f"CMC reserve / muscle RMS      {c['cmc_reserve_ratio']}")
    print(f"CMC activation range          {c['cmc_activation_range']}")

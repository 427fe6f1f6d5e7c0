"""The two-link closed forms P 2.20–2.21 (arm_dynamics.two_link_closed_form).

Bounds: the closed forms and Pinocchio's RNEA are both exact rigid-body mechanics for two links
on parallel axes in the horizontal plane, so they agree to round-off: 1e-12 N·m on torques of
≈ 0.1–1 N·m (measured ~1e-16). P's printed form (CoM at mid-length) is the general one with
c = l/2, to round-off as well.
"""
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics import rigid_body as rb
from arm_dynamics.osim import load_osim
from arm_dynamics.two_link_closed_form import (TwoLinkArm, seed_two_link,
                                               shoulder_elbow_torques, two_link_from_rigid_body)

ROOT = Path(__file__).resolve().parents[4]
MODEL = ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim"
HORIZONTAL = np.array([-np.pi / 2, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0])  # shoulder abducted 90°


def p_2_20_21_as_printed(mU, lU, IU, mL, lL, IL, vs, acs, qe, ve, ace):
    """P 2.20–2.21 term by term as the seed prints them (its θ_S θ_E read θ̇_S θ̇_E)."""
    tau_s = (acs * (IU + IL + mL * lU * lL * np.cos(qe) + (mL * lL ** 2 + mU * lU ** 2) / 4
                    + mL * lU ** 2)
             + ace * (IL + mL * lL ** 2 / 4 + mL * lU * lL / 2 * np.cos(qe))
             - mL * lU * lL / 2 * ve ** 2 * np.sin(qe) - mL * lU * lL * vs * ve * np.sin(qe))
    tau_e = acs * (IL + mL * lU * lL / 2 * np.cos(qe) + mL * lL ** 2 / 4) + ace * (IL + mL * lL ** 2 / 4)
    return tau_s, tau_e


def test_seed_form_is_the_general_form_with_mid_length_centres():
    rng = np.random.default_rng(3)
    p = (0.22, 0.105, 2e-4, 0.21, 0.12, 3e-4)
    arm = seed_two_link(*p)
    for _ in range(20):
        vs, acs, qe, ve, ace = rng.uniform(-5, 5, 5)
        got = shoulder_elbow_torques(arm, (0.0, vs, acs), (qe, ve, ace))
        want = p_2_20_21_as_printed(*p, vs, acs, qe, ve, ace)
        assert abs(got[0] - want[0]) < 1e-12
        # P 2.21 omits the centripetal term m_L l_U c_L θ̇_S² sin θ_E (its shoulder is at rest)
        centripetal = p[3] * p[1] * p[4] / 2 * vs ** 2 * np.sin(qe)
        assert abs(got[1] - want[1] - centripetal) < 1e-12


@pytest.fixture(scope="module")
def body():
    return rb.from_osim(load_osim(MODEL))


def test_closed_forms_equal_rnea_of_the_skeleton_in_the_horizontal_plane(body):
    """Parameters from the model (Pinocchio's inertias distal to each joint); shoulder and
    elbow flexion moving together, the other joints held: RNEA's shoulder and elbow flexion
    torques are the closed forms."""
    arm = two_link_from_rigid_body(body, HORIZONTAL)
    assert arm.lower_mass > 0 and arm.upper_length > 0 and arm.lower_com > 0
    rng = np.random.default_rng(5)
    for _ in range(20):
        qs, qe = rng.uniform(-0.5, 0.5), rng.uniform(0.4, 2.4)
        vs, ve, acs, ace = rng.uniform(-8, 8, 4)
        q, v, a = HORIZONTAL.copy(), np.zeros(7), np.zeros(7)
        q[2:4], v[2:4], a[2:4] = (qs, qe), (vs, ve), (acs, ace)
        tau = rb.inverse_dynamics(body, q, v, a)
        ts, te = shoulder_elbow_torques(arm, (qs, vs, acs), (qe, ve, ace))
        assert abs(tau[2] - ts) < 1e-12 and abs(tau[3] - te) < 1e-12


def test_parameters_do_not_depend_on_the_pose_they_are_taken_at(body):
    q = HORIZONTAL.copy()
    q[2:4] = (0.3, 1.7)
    a, b = two_link_from_rigid_body(body, HORIZONTAL), two_link_from_rigid_body(body, q)
    np.testing.assert_allclose([getattr(a, f) for f in TwoLinkArm.__dataclass_fields__],
                               [getattr(b, f) for f in TwoLinkArm.__dataclass_fields__],
                               rtol=0, atol=1e-12)


def test_a_vertical_plane_or_an_unknown_joint_is_refused(body):
    with pytest.raises(ValueError, match="off gravity"):
        two_link_from_rigid_body(body, np.zeros(7))
    with pytest.raises(ValueError, match="no joint 'elbow'"):
        two_link_from_rigid_body(body, HORIZONTAL, elbow="elbow")
    with pytest.raises(ValueError, match="axes .* apart"):
        two_link_from_rigid_body(body, HORIZONTAL, shoulder="shoulder_adduction")

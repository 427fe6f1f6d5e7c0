"""Rosbag-based test of arm-stretch-reflex: K ch. 4's stretch reflex on P's arm, as the graph.

An elbow extension is imposed from t0 = 0.1 s on a minimum-jerk profile (q̇ = 0 exactly up to
t0); the biceps heads' Ia excites their own α after the loop delay d = d_Ia + d_c = 4 ms of
Ia conduction + 16 ms central = 20 ms (spindle_reflex/README.md). The reflex part of the biceps force is isolated as the force of
the graph's bag minus the force of the same run with the reflex gain 0 (case 2, in process:
the graph equals the in-process run bit for bit, test_graph_equals_inprocess).

Margins, from the model (the scenario's step, 2 ms; P 2.3-2.4 activation by explicit Euler):
* before: both runs compute the same numbers until the reflex drive first differs from 0, so
  the reflex force is exactly 0 (no tolerance) through step k0 + d;
* the first step with a reflex force is d_c + 1 steps after the first step at which the Ia
  arriving at the cord exceeds its rest rate (the central delay, then one step of activation:
  the force of step k uses a_k, the excitation of step k sets a_{k+1}), and at least k0 + d + 2 (q̇(t0) = 0: the fibre
  velocity leaves 0 at k0 + 1, d steps of conduction, one of activation). On macaque-arm at
  90° of elbow flexion both heads are long (l̃M 1.13, 1.10: Table 2.5's l_opt with the fitted
  l_s), so their Ia fires at rest and rises as soon as the fibres lengthen;
* "rises": the biceps' reflex force (both heads: one muscle, Table 3.3) reaches 1 % of their
  F_max within 20 ms of t0 + d. Measured at 2 ms: first reflex force 4 ms after t0 + d and 1 %
  of F_max at 6 ms (benchmarks/arm_exchange_step.py); at 1 ms: first force 2 ms after t0 + d (both heads,
  the earliest the model allows), 1 % of F_max at 5 ms, peak reflex force 29.8 N (long head)
  and 10.6 N (short head) against 24.4 N and 3.8 N of passive force; the activation rises
  with τ_act(0.5 + 1.5 â) ≈ 5-6 ms (P 2.4). (On limblab-arm, whose heads are short at 90°
  with Ia = 0 at rest, the first force came 10 and 17 ms after t0 + d: the bound holds for
  either.)
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest

from muscle_model.muscles import STATE_FIELDS
from neuromuscular_bringup.bag_io import open_bag, read_arrays
from neuromuscular_bringup.inprocess import build_models, run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics
from spindle_reflex.afferents import afferent_rates


class Loop(NamedTuple):
    step: float
    onset: int
    delays: dict[str, int]
    muscles: list[str]
    gain: float


pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

NAME = "arm-stretch-reflex"


@pytest.fixture(scope="module")
def bag(runs):
    # the same run as test_graph_equals_inprocess's (key = the scenario's name)
    return open_bag(runs.get(NAME, scenario=NAME) / "bag")


@pytest.fixture(scope="module")
def loop():
    """The scenario's numbers: step, stretch onset, the delays (steps), loop muscles, gain."""
    p = load_scenario(NAME).parameters
    plant, spindle = p["arm_dynamics"], p["spindle_reflex"]
    dt = plant["step_size"]
    elbow = plant["prescribed_joints"].index("elbow_flexion")
    onset = round(plant["prescribed_start_time"][elbow] / dt)
    delays = {name: round(spindle[name] / dt)
              for name in ("ia_conduction_delay", "ii_conduction_delay", "ib_conduction_delay",
                           "stretch_reflex_central_delay")}
    assert onset > 0 and delays["ia_conduction_delay"] > 0
    return Loop(dt, onset, delays, list(spindle["stretch_reflex_muscles"]),
                spindle["stretch_reflex_gain"])


def test_biceps_force_rises_after_the_delay_and_within_the_delay_plus_20_ms(bag, loop):
    dt, k0, muscles = loop.step, loop.onset, loop.muscles
    d_c = loop.delays["stretch_reflex_central_delay"]
    d = loop.delays["ia_conduction_delay"] + d_c
    state = read_arrays(bag, topics.MUSCLE_STATE)
    rates = read_arrays(bag, topics.AFFERENT_RATES)
    heads = [state.entities.index(m) for m in muscles]
    force = state.values[:, heads, STATE_FIELDS.index("force")]
    f_max = state.values[0, heads, STATE_FIELDS.index("max_isometric_force")]
    ia = rates.values[:, heads, rates.fields.index("ia")]          # arriving at the cord
    passive = run_inprocess(load_scenario(NAME, "2")).field(topics.MUSCLE_STATE, "force")[:, heads]
    reflex = force - passive
    assert np.all(passive[k0 + round(0.05 / dt)] > passive[k0]), "the imposed extension stretches both heads"
    # not before the delay: exactly the gain-0 run's numbers through step k0 + d + 1
    np.testing.assert_array_equal(reflex[:k0 + d + 2], 0.0)
    for j, muscle in enumerate(muscles):
        first = int(np.argmax(reflex[:, j] > 0.0))
        # the force follows the arriving Ia by the one step of activation (explicit Euler)
        assert first == int(np.argmax(ia[:, j] > ia[0, j])) + d_c + 1, muscle
        assert first >= k0 + d + 2, muscle
    # the biceps (both heads, Table 3.3's one muscle) rises within the delay plus 20 ms
    biceps = reflex.sum(axis=1)
    crossing = int(np.argmax(biceps >= 0.01 * f_max.sum()))
    assert k0 + d < crossing <= k0 + d + round(0.020 / dt), (
        f"the biceps' reflex force reaches 1 % F_max {(crossing - k0 - d) * dt * 1e3:.0f} ms "
        "after t0 + d")


def test_each_afferent_pathway_is_delayed_by_its_own_steps(bag, loop):
    """/afferents/rates(k) = P 3.1-3.4 of /muscle/state(k − d_p) (the step-0 rates before the
    line fills), per fibre type, exactly (the same function on the same numbers)."""
    state = read_arrays(bag, topics.MUSCLE_STATE)
    rates = read_arrays(bag, topics.AFFERENT_RATES)
    col = {f: state.values[:, :, STATE_FIELDS.index(f)] for f in STATE_FIELDS}
    coefficients = build_models(load_scenario(NAME)).sensors.coefficients
    produced = afferent_rates(col["fibre_velocity"], col["fibre_length"], col["optimal_length"],
                              col["activation"], col["force"], col["max_isometric_force"],
                              coefficients)
    n = len(rates.stamps_ns)
    for p in ("ia", "ii", "ib"):
        d = loop.delays[f"{p}_conduction_delay"]
        source = np.maximum(np.arange(n) - d, 0)
        np.testing.assert_array_equal(rates.values[:, :, rates.fields.index(p)],
                                      produced[p][source], err_msg=p)


def test_reflex_drive_is_the_gain_times_the_published_ia_above_rest(bag, loop):
    """/reflex/drive(k) of the loop muscles = g (Ia(k − d_c) − Ia(0))⁺ with Ia as
    /afferents/rates publishes it (the rate arriving at the cord; 0 for k < d_c); 0 for every
    other muscle."""
    rates = read_arrays(bag, topics.AFFERENT_RATES)
    drive = read_arrays(bag, topics.REFLEX_DRIVE)
    ia = rates.values[:, :, rates.fields.index("ia")]
    d_c = loop.delays["stretch_reflex_central_delay"]
    at_cord = np.vstack([np.repeat(ia[:1], d_c, axis=0), ia[:len(ia) - d_c]])
    reflex = drive.values[:, :, drive.fields.index("reflex_drive")]
    in_loop = np.isin(drive.entities, loop.muscles)
    expected = np.where(in_loop, loop.gain * np.maximum(at_cord - ia[0], 0.0), 0.0)
    np.testing.assert_array_equal(reflex, expected)
    assert reflex[:, in_loop].max() > 0.0

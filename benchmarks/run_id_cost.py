#!/usr/bin/env python3
"""What carrying and checking the run id costs per message (issue 16), and per forearm step.

Every graph message carries its run (``neuromuscular_common.run_identity``): a publisher
stamps it (JointState ``header.frame_id``, the arrays' run dimension) and every subscription
checks it before the node sees the message (decoded messages by attribute, the recorder's and
the plant's raw subscriptions from the CDR bytes). This times each of those operations on the
forearm's own messages (best of 5 × 100 000 calls, one core), and adds them up over one
lock-step step of forearm case 1 as its graph runs it: the publishes and deliveries per step
counted from the scenario's nodes and the recorder's topics. The graph's own cost per step is
in benchmarks/README.md (``make bench``: ~2 ms at a 1 ms step), measured on a quiet machine;
the graph-level difference is below the run-to-run noise of a loaded one, which is why this
measures the operations themselves.

    .venv/bin/python benchmarks/run_id_cost.py --out benchmarks/results/run-id-cost-<date>.json
    make bench-runid                                  # the same
"""
from __future__ import annotations

import argparse
import json
import sys
import timeit
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(p) for p in sorted((ROOT / "ros2_ws" / "src").iterdir()) if p.is_dir()]

import numpy as np  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402

from neuromuscular_bringup.benchmark import _machine  # noqa: E402
from neuromuscular_common.joint_state import JointStateMessage  # noqa: E402
from neuromuscular_common.run_identity import (RunCheck, array_run_id, cdr_array_run_id,  # noqa: E402
                                               cdr_joint_state_run_id, joint_state_run_id,
                                               set_array_run_id, set_joint_state_run_id)
from neuromuscular_common.stamped_array import ArrayMessage  # noqa: E402

RUN = "forearm_case1-0123456789ab"
#: forearm case 1, one step of its graph with the recorder: operation → count per step.
#: Publishes: JointState 3 (/joint_states, /reference/joint_states, /muscle/joint_torques),
#: arrays 6 (/cns/command, /muscle/kinematics, /muscle/state, /reflex/drive,
#: /afferents/rates, /spinal/activity; /clock carries none). Deliveries decoded: JointState 3
#: (/joint_states to the muscles and the CNS, the torques to the plant), arrays 6 (muscles:
#: drive, command; sensors: kinematics, command, state; mapper: rates); raw: arrays 9 (the
#: recorder's 6, the plant's counted participants: command, rates, activity), JointState 3
#: (the recorder's).
PER_STEP = {"stamp_joint_state": 3, "stamp_array": 6, "check_joint_state": 3,
            "check_array": 6, "check_raw_array": 9, "check_raw_joint_state": 3}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    array = ArrayMessage(("biceps", "triceps"), ("force", "activation", "fibre_length",
                                                 "fibre_velocity", "optimal_length",
                                                 "max_isometric_force", "drive"))
    array.fill(1_000_000, np.ones((2, 7)))
    set_array_run_id(array.msg, RUN)
    joints = JointStateMessage(("elbow",))
    joints.fill(1_000_000, np.ones(1), np.ones(1), np.ones(1))
    set_joint_state_run_id(joints.msg, RUN)
    check = RunCheck(RUN, lambda topic: [])
    raw_array, raw_joints = serialize_message(array.msg), serialize_message(joints.msg)
    ops = {
        "stamp_array": lambda: set_array_run_id(array.msg, RUN),
        "stamp_joint_state": lambda: set_joint_state_run_id(joints.msg, RUN),
        "check_array": lambda: check.check("/t", array_run_id(array.msg)),
        "check_joint_state": lambda: check.check("/t", joint_state_run_id(joints.msg)),
        "check_raw_array": lambda: check.check("/t", cdr_array_run_id(raw_array)),
        "check_raw_joint_state": lambda: check.check("/t", cdr_joint_state_run_id(raw_joints)),
    }
    n = 100_000
    per_call_us = {name: min(timeit.repeat(op, number=n, repeat=5)) / n * 1e6
                   for name, op in ops.items()}
    per_step_us = sum(per_call_us[k] * c for k, c in PER_STEP.items())
    result = {"machine": _machine(), "per_call_us": per_call_us, "per_step_counts": PER_STEP,
              "forearm_step_us": per_step_us}
    text = json.dumps(result, indent=2)
    print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

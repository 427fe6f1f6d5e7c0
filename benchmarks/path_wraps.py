#!/usr/bin/env python3
"""CPU time of the path surrogate per call, and of its exactly wrapped shoulder paths.

    source .venv/bin/activate && source ros2_ws/install/setup.bash
    python benchmarks/path_wraps.py [--model macaque-arm] [--baseline OLD.json] [--out FILE]

``PathSurrogate.lengths_and_moment_arms`` at one pose (what the muscle kind calls per
exchange step), cycling over the first 200 held-out poses (wrapped and unwrapped shoulder
paths alike), best of 5 rounds of 200 calls, CPU time (``time.process_time``: this process
only, less sensitive to a loaded machine than wall time); and the part of it spent in
``WrappedPaths.lengths_and_gradients`` (the WrapEllipsoid paths, ``muscle_model.path_wrap``)
and in ``MultiWrappedPaths.lengths_and_gradients`` (paths over several wrap objects,
ellipsoids and cylinders, ``muscle_model.path_multiwrap``: limblab's biceps).
``--baseline``: the same for another coefficients file (e.g. the format-3 fit from git:
``git show <rev>:ros2_ws/src/muscle_model/muscle_model/data/paths/macaque-arm.json``),
measured interleaved with the packaged one. One JSON object (machine, date, load average).
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from muscle_model.path_surrogate import PathSurrogate, load_path_surrogate
from muscle_model.path_multiwrap import MultiWrappedPaths
from muscle_model.path_wrap import WrappedPaths
from neuromuscular_bringup.benchmark import _machine

HELDOUT = Path(__file__).resolve().parents[1] / "ros2_ws/src/muscle_model/test/data/paths"


def _per_call_us(surrogate: PathSurrogate, poses: np.ndarray, rounds: int = 5) -> dict:
    """Best-of-rounds CPU µs per call, total and in the wrapped paths."""
    spent = {"wraps": 0.0, "multi": 0.0}
    inner = {"wraps": WrappedPaths.lengths_and_gradients,
             "multi": MultiWrappedPaths.lengths_and_gradients}

    def timer(key):
        def timed(self, *args, **kwargs):
            start = time.process_time()
            try:
                return inner[key](self, *args, **kwargs)
            finally:
                spent[key] += time.process_time() - start
        return timed

    WrappedPaths.lengths_and_gradients = timer("wraps")
    MultiWrappedPaths.lengths_and_gradients = timer("multi")
    try:
        best = None
        for _ in range(rounds):
            spent["wraps"] = spent["multi"] = 0.0
            start = time.process_time()
            for q in poses:
                surrogate.lengths_and_moment_arms(q)
            total = time.process_time() - start
            if best is None or total < best[0]:
                best = (total, spent["wraps"], spent["multi"])
    finally:
        WrappedPaths.lengths_and_gradients = inner["wraps"]
        MultiWrappedPaths.lengths_and_gradients = inner["multi"]
    return {"total_us": round(best[0] / len(poses) * 1e6, 1),
            "wrapped_paths_us": round(best[1] / len(poses) * 1e6, 1),
            "multi_wrapped_paths_us": round(best[2] / len(poses) * 1e6, 1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="macaque-arm")
    parser.add_argument("--baseline", type=Path, default=None)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    with np.load(HELDOUT / f"{args.model}_heldout.npz") as d:
        poses = d["poses"][:200]
    packaged = load_path_surrogate(args.model)
    result = {"machine": _machine(), "model": args.model, "poses": len(poses),
              "wrapped_paths": (sum(len(g[0]) for g in packaged._wraps._groups)
                                if packaged._wraps else 0),
              "multi_wrapped_paths": packaged._multi.n_paths if packaged._multi else 0,
              "load_average_before": os.getloadavg()}
    baseline = PathSurrogate.load(args.baseline) if args.baseline else None
    runs = {"packaged": [], "baseline": []}
    for _ in range(3):                           # interleaved: the same load for both
        runs["packaged"].append(_per_call_us(packaged, poses))
        if baseline is not None:
            runs["baseline"].append(_per_call_us(baseline, poses))
    result["packaged"] = min(runs["packaged"], key=lambda r: r["total_us"])
    if baseline is not None:
        result["baseline"] = min(runs["baseline"], key=lambda r: r["total_us"])
        result["baseline_file"] = str(args.baseline)
        result["ratio"] = round(result["packaged"]["total_us"] / result["baseline"]["total_us"], 3)
    result["load_average_after"] = os.getloadavg()
    text = json.dumps(result, indent=1)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()

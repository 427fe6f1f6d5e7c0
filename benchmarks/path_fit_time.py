#!/usr/bin/env python3
"""Wall time of the path-surrogate fit (``muscle_model.path_fit.fit_surrogate``) on a
shoulder-sized synthetic model, one core.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/path_fit_time.py \
        [--muscles 33] [--samples 3000] [--out benchmarks/results/path-fit-<date>.json]

The model has the thoracoscapular shoulder's coordinate layout: clavicle 2, scapula 4,
glenohumeral 3, elbow, forearm (11), and its closed AC loop as a manifold: three scapula
coordinates are smooth functions of the two clavicle coordinates and the first scapula
coordinate, so the poses fill a 8-dimensional manifold of the 11-dimensional box and every
design matrix over clavicle and scapula is rank-deficient. Muscles cycle through four spans:
thoracoscapular (clavicle + scapula, 6), scapulohumeral (scapula + glenohumeral, 7),
thoracohumeral (clavicle + scapula + glenohumeral, 9) and scapula-to-forearm (scapula +
glenohumeral + elbow + forearm, 9). Each path is the straight line from a point on the first
body to one on the last body of a chain of revolute joints (``test_path_fit.Chain``: random
axes, joint centres ≈ 1 cm apart, moment arms 1-10 cm), exact moment arms by complex step.
Reported: the fit time, per muscle the degree and the held-out errors (mm) on 1000 more poses.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for _p in ("ros2_ws/src/muscle_model", "ros2_ws/src/arm_dynamics",
           "ros2_ws/src/neuromuscular_common", "ros2_ws/src/muscle_model/test"):
    sys.path.insert(0, str(REPO / _p))
from muscle_model.path_fit import ERROR_KEYS, fit_surrogate, validate  # noqa: E402
from test_path_fit import Chain  # noqa: E402

COORDS = ["clav_prot", "clav_elev", "scap_abd", "scap_elev", "scap_uprot", "scap_wing",
          "gh_elv_plane", "gh_elv", "gh_rot", "elbow", "forearm"]
SPANS = [list(range(0, 6)), list(range(2, 9)), list(range(0, 9)), [2, 3, 4, 5, 6, 7, 8, 9, 10]]
HALF = 0.35   # rad: every coordinate in [−0.35, 0.35] (the dependent ones stay inside)


def poses(n: int, seed: int) -> np.ndarray:
    """Poses on the synthetic AC manifold: 8 independent coordinates uniform, three scapula
    coordinates smooth functions of (clav_prot, clav_elev, scap_abd)."""
    q = -HALF + 2 * HALF * np.random.default_rng(seed).random((n, len(COORDS)))
    a, b, c = q[:, 0], q[:, 1], q[:, 2]
    q[:, 3] = 0.5 * np.sin(a) + 0.3 * b * c
    q[:, 4] = 0.4 * b - 0.3 * a * c + 0.1 * np.cos(2 * c) - 0.1
    q[:, 5] = 0.3 * np.sin(c + a) - 0.2 * b ** 2
    return q


def samples(chains, q):
    l = np.zeros((len(q), len(chains)))
    r = np.zeros((len(q), len(chains), len(COORDS)))
    for m, (chain, cols) in enumerate(chains):
        l[:, m] = chain.length(q[:, cols])
        r[:, m][:, cols] = chain.moment_arms(q[:, cols])
    return l, r


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--muscles", type=int, default=33)
    parser.add_argument("--samples", type=int, default=3000)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    chains = [(Chain(len(SPANS[m % 4]), 1000 + m), SPANS[m % 4]) for m in range(args.muscles)]
    names = [f"m{m:02d}" for m in range(args.muscles)]
    q = poses(args.samples, 1)
    l, r = samples(chains, q)
    lo, hi = np.full(len(COORDS), -HALF), np.full(len(COORDS), HALF)
    t0 = time.perf_counter()
    data, _ = fit_surrogate("synthetic-shoulder", COORDS, lo, hi, names,
                            [[COORDS[j] for j in cols] for _, cols in chains], q, l, r)
    seconds = time.perf_counter() - t0
    qh = poses(1000, 2)
    held = validate(data, qh, *samples(chains, qh))
    print(f"{args.muscles} muscles, {args.samples} samples: fitted in {seconds:.1f} s")
    for (chain, cols), (name, e) in zip(chains, held.items()):
        print(f"  {name} span {len(cols)} degree {e['degrees']} held-out mm: "
              + " ".join(f"{e[k] * 1e3:.3f}" for k in ERROR_KEYS)
              + ("" if e["meets_targets"] else "  (above the targets)"))
    met = sum(e["meets_targets"] for e in held.values())
    print(f"within the targets: {met} of {len(held)}")
    if args.out:
        args.out.write_text(json.dumps({"muscles": args.muscles, "samples": args.samples,
                                        "fit_seconds": round(seconds, 2), "heldout": held},
                                       indent=1) + "\n")


if __name__ == "__main__":
    main()

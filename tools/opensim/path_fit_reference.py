"""OpenSim 4.6 fit samples of arm26 for ``test_path_fit.py`` (re-fitting it without OpenSim).

Run with the OpenSim venv, never at run or test time:

    .venv-opensim/bin/python tools/opensim/path_fit_reference.py

Writes ``ros2_ws/src/muscle_model/test/data/paths/opensim-arm26_fit.npz``: the samples
``tools/opensim/path_samples.py`` makes for a fit, smaller (``train``: N_TRAIN poses, Latin
hypercube with the Chebyshev density, seed 1; ``validation``: N_VALIDATION uniform poses,
seed 2; OpenSim's ``getLength`` and ``computeMomentArm`` on the spanning coordinates), and
the jumps and kinks of l_MT at fixed values of one coordinate its scan finds (``splits_json``,
the same scan and seed as path_samples.py). The test fits them with
``muscle_model.path_fit.fit_surrogate`` and checks the committed held-out set
(``opensim-arm26_heldout.npz``, seed 3) against the targets.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from path_samples import (HELDOUT_DIR, MODELS, Sampler, scan_breaks, sample_poses,  # noqa: E402
                          spanning_coordinates)

N_TRAIN, N_VALIDATION = 1500, 400
MODEL = "opensim-arm26"


def main() -> None:
    sampler = Sampler(MODELS[MODEL])
    coords, muscles = sampler.coords, sampler.muscles
    coord_names = [coords.get(j).getName() for j in range(coords.getSize())]
    lo = np.array([coords.get(j).getRangeMin() for j in range(coords.getSize())])
    hi = np.array([coords.get(j).getRangeMax() for j in range(coords.getSize())])
    names = [muscles.get(m).getName() for m in range(muscles.getSize())]
    span_names = [spanning_coordinates(sampler.model, muscles.get(m), coord_names)
                  for m in range(muscles.getSize())]
    spans = [[coord_names.index(c) for c in s] for s in span_names]
    scan = scan_breaks(sampler, lo, hi, spans, names, coord_names)
    out = {}
    for kind, n in (("train", N_TRAIN), ("validation", N_VALIDATION)):
        poses = sample_poses(kind, n, lo, hi)
        lengths, arms, replaced = sampler.evaluate(poses, spans, all_arms=False)
        out |= {f"{kind}_poses": poses, f"{kind}_lengths": lengths, f"{kind}_moment_arms": arms}
        print(f"{kind}: {n} poses, {replaced} moment arms by finite difference")
    meta = {"coordinates": coord_names, "range_min": lo.tolist(), "range_max": hi.tolist(),
            "muscles": names, "spanning": span_names, "splits": scan["splits"],
            "command": "tools/opensim/path_fit_reference.py"}
    np.savez_compressed(HELDOUT_DIR / f"{MODEL}_fit.npz", meta_json=np.array(json.dumps(meta)),
                        **out)


if __name__ == "__main__":
    main()

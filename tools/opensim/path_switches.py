"""Measure OpenSim's wrapping switches near a path surrogate's worst held-out poses.

    .venv-opensim/bin/python tools/opensim/path_switches.py macaque-arm deltoid_ant deltoid_med

For each named muscle, at its ``--poses`` held-out poses (``test/data/paths``) with the largest
moment-arm error of the packaged surrogate, along the coordinate of that error: a scan of
OpenSim's l_MT over ±0.12 rad (241 poses) locates the largest change of slope; a fine scan
(step 1e-5 rad) around it gives the jump of l_MT there (the largest step, less the slope ×
step) and the jump of the moment arm (r = −dl/dq from central differences 2e-4 rad on either
side). Printed in mm (mm/rad); this is the evidence for the EXCEPTIONS of
``test_path_surrogate.py``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1] / "ros2_ws" / "src" / "muscle_model"))
import path_samples as ps  # noqa: E402
from muscle_model.path_surrogate import load_path_surrogate  # noqa: E402


def measure(sampler, q: np.ndarray, j: int, m: int) -> dict:
    """The switch of muscle m's l_MT nearest q along coordinate j: location, l jump, r jump."""
    def l(v):
        qq = q.copy()
        qq[j] = v
        return sampler.lengths(qq)[m]

    grid = q[j] + np.linspace(-0.12, 0.12, 241)
    line = np.array([l(v) for v in grid])
    d2 = np.abs(np.diff(line, 2))
    k = min(max(int(np.argmax(d2)) + 1, 2), len(grid) - 3)
    fine = np.linspace(grid[k - 2], grid[k + 2], 401)
    fl = np.array([l(v) for v in fine])
    steps = np.diff(fl)
    i = int(np.argmax(np.abs(steps - np.median(steps))))
    at = 0.5 * (fine[i] + fine[i + 1])
    h = 2e-4
    slope_lo = (l(fine[i] - h) - l(fine[i] - 3 * h)) / (2 * h)
    slope_hi = (l(fine[i + 1] + 3 * h) - l(fine[i + 1] + h)) / (2 * h)
    jump = steps[i] - 0.5 * (slope_lo + slope_hi) * (fine[1] - fine[0])
    return {"at": at, "l_jump_mm": jump * 1e3, "r_jump_mm": -(slope_hi - slope_lo) * 1e3,
            "r_below_mm": -slope_lo * 1e3, "r_above_mm": -slope_hi * 1e3}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", choices=sorted(ps.MODELS))
    parser.add_argument("muscles", nargs="+")
    parser.add_argument("--poses", type=int, default=5)
    args = parser.parse_args()
    sur = load_path_surrogate(args.model)
    with np.load(ps.HELDOUT_DIR / f"{args.model}_heldout.npz") as d:
        poses, arms, consistent = d["poses"], d["moment_arms"], d["consistent"]
    _, r = sur.lengths_and_moment_arms(poses)
    sampler = ps.Sampler(ps.MODELS[args.model])
    for name in args.muscles:
        m = sur.muscles.index(name)
        cols = [sur.coordinates.index(c) for c in sur.paths[m].coordinates]
        err = np.abs(r[:, m][:, cols] - arms[:, m][:, cols])
        err[~consistent[:, m]] = 0.0
        for k in np.argsort(err.max(axis=1))[::-1][:args.poses]:
            j = cols[int(np.argmax(err[k]))]
            s = measure(sampler, poses[k], j, m)
            print(f"{name:16s} pose {k:3d} {sur.coordinates[j]:18s} error {err[k].max() * 1e3:5.2f} mm; "
                  f"switch at {s['at']:+.5f} rad: l jump {s['l_jump_mm']:+.4f} mm, r "
                  f"{s['r_below_mm']:+.2f} → {s['r_above_mm']:+.2f} mm (jump {s['r_jump_mm']:+.2f})",
                  flush=True)


if __name__ == "__main__":
    main()

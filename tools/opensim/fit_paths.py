"""Fit the per-muscle polynomial path surrogates on the OpenSim samples (numpy only).

    .venv/bin/python tools/opensim/fit_paths.py            # both models, after path_samples.py
    .venv/bin/python tools/opensim/fit_paths.py macaque-arm --max-length-ratio 1.5

Reads ``tools/opensim/out/<model>_{train,validation}.npz`` and ``<model>_meta.json`` (written by
``path_samples.py``) and writes ``ros2_ws/src/muscle_model/muscle_model/data/paths/<model>.json``
(the coefficients ``muscle_model.path_surrogate`` loads) and prints the fit errors.

Muscles wrapping the ``--wrap-objects`` ellipsoids (default SHOULDER_HUMERUS; ``path_wraps.py``)
have their whole path computed exactly (``muscle_model.path_wrap``, format 4) and a polynomial
of degree ≤ MAX_DEGREE_WRAPPED fits the remainder; ``--only`` refits named muscles and copies
the others' pieces from the packaged file.

The polynomials fit OpenSim's l_MT and r *less* those of the muscle's straight joint-crossing
segments (``path_segments.py``: consecutive fixed path points on bodies that move relative to
each other, lengths from the project's own kinematics), which the surrogate adds back exactly
(``muscle_model.path_kinematics``): where two such points pass close to each other their
length is a cone in q that no polynomial follows, and the rest is smooth.

Per muscle, per piece (``piece_conditions``: where a conditional path point is active resp.
inactive, and the intervals between the jumps/kinks at fixed values of one coordinate that
``path_samples.py`` found; each piece is fitted on its own samples) and per total degree d = 1, 2, …: weighted linear
least squares of the tensor Chebyshev polynomials of total degree ≤ d in the spanning
coordinates scaled to [−1, 1] over the piece's domain (the .osim range, or for a split piece its
interval) on the
training lengths *and* moment arms: ``muscle_model.path_fit.fit_piece``, the project's one
fitter (its module doc: the least squares, the ridge, the degree choice), with OPTIONS. The
degree kept is the lowest whose validation errors are within 0.3 × the test targets (a margin
for poses not sampled); if none is up to MAX_DEGREE / MAX_TERMS, the one with the smallest
worst ratio error/target. Deterministic: same samples, same coefficients.
(The packaged coefficients were fitted with numpy's SVD least squares before path_fit; a
re-fit selects the same degrees on arm26 and its coefficients differ by the ridge's bias.)
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
for _pkg in ("muscle_model", "arm_dynamics", "neuromuscular_common"):   # path_segments reads the .osim
    sys.path.insert(0, str(REPO / "ros2_ws" / "src" / _pkg))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from muscle_model.path_kinematics import SegmentKinematics  # noqa: E402
from muscle_model.path_fit import (FitOptions, condition_mask,  # noqa: E402
                                   fit_piece, piece_json, piece_scaling, predict, split_values)
from muscle_model.path_fit import piece_conditions as product_of_conditions  # noqa: E402
from muscle_model.path_surrogate import FORMAT, FORMATS, PathSurrogate  # noqa: E402
from muscle_model.path_multiwrap import MultiWrappedPaths  # noqa: E402
from muscle_model.path_wrap import WrappedPaths  # noqa: E402
from path_segments import segment_kinematics  # noqa: E402
from path_wraps import DEFAULT_OBJECTS, multi_wrap_kinematics, wrap_kinematics  # noqa: E402

OUT = REPO / "tools" / "opensim" / "out"
DATA = REPO / "ros2_ws" / "src" / "muscle_model" / "muscle_model" / "data" / "paths"
MAX_DEGREE = 12
WRAP_FAILURE = 0.1   # m: a jump of l_MT this large is a wrapping failure, not a split
OUTLIER = 10e-3      # m: samples this far from the first fit are wrapping failures
MAX_TERMS = 1300
# test targets (m): length RMS, length max, moment-arm RMS, moment-arm max; stop at 0.3 × them
OPTIONS = FitOptions(max_degree=MAX_DEGREE, max_terms=MAX_TERMS)
# a wrapped path's remainder (OpenSim's polyline on the surface, µm; its computeMomentArm's
# departure from −∂l/∂q) is not a function a polynomial should chase: degree ≤ this
MAX_DEGREE_WRAPPED = 2


def is_failure(split: dict, failure_jump_m: float = WRAP_FAILURE) -> bool:
    """A jump larger than ``failure_jump_m`` is a wrapping failure, not a split: WRAP_FAILURE,
    or with --max-length-ratio r the smaller of it and (r − 1) × the muscle's median training
    l_MT (a jump that takes the path past the length limit leaves no sample on its long side;
    the anconeus of the subject-scaled macaque arm: 51 mm on 48 mm, its ulna point inside
    the humerus' ELBOW_ANC cylinder below elbow 0.736 rad)."""
    return split["kind"] == "jump" and split["size_m"] > failure_jump_m


def piece_conditions(meta: dict, muscle: str,
                     failure_jump_m: float = WRAP_FAILURE) -> list[list[dict]]:
    """The pieces of a muscle as lists of conditions: the product of its conditional path
    points (active / inactive) and of the intervals between its splits on each coordinate
    (``muscle_model.path_fit.piece_conditions``), less the wrapping failures and the splits
    that are a conditional point's own switch."""
    points = [(c["coordinate"], *c["range"]) for c in meta["conditional_points"].get(muscle, [])]
    splits = split_values(meta.get("splits", {}).get(muscle, []), points, failure_jump_m)
    return product_of_conditions(points, splits)


def wrap_failures(meta: dict, muscle: str, m: int, data,
                  failure_jump_m: float = WRAP_FAILURE) -> np.ndarray:
    """Samples on the longer side of a jump that :func:`is_failure` (the scan found it on
    every line at one value of one coordinate): OpenSim's path wraps the wrong way there."""
    bad = np.zeros(len(data["poses"]), bool)
    coords = meta["coordinates"]
    for s in meta.get("splits", {}).get(muscle, []):
        if is_failure(s, failure_jump_m):
            below = data["poses"][:, coords.index(s["coordinate"])] <= s["at"]
            l = data["lengths"][:, m]
            bad |= below if np.median(l[below]) > np.median(l[~below]) else ~below
    return bad


def fit_model(name: str, max_length_ratio: float | None = None, segments: bool = True,
              wrap_objects: tuple[str, ...] = DEFAULT_OBJECTS,
              only: tuple[str, ...] | None = None, multi_wrap: tuple[str, ...] = ()) -> dict:
    """The coefficients JSON of one model; ``max_length_ratio`` R: samples whose l_MT exceeds
    R × the muscle's median training l_MT are wrapping failures and left out (off by default;
    macaque-arm uses 1.5: the seed's wider shoulder adduction lets OpenSim wrap tricep_lon
    and tricep_lat the wrong way at poses no single-coordinate split separates, l_MT 0.2-1.3 m
    against ≤ 1.45 × the median for every physical path). ``multi_wrap``: muscles whose whole
    path is computed with all its wrap objects (``muscle_model.path_multiwrap``; limblab's
    biceps over two WrapCylinders and SHOULDER_HUMERUS)."""
    meta = json.loads((OUT / f"{name}_meta.json").read_text())
    train = dict(np.load(OUT / f"{name}_train.npz", allow_pickle=False))
    val = dict(np.load(OUT / f"{name}_validation.npz", allow_pickle=False))
    coords = meta["coordinates"]
    # the exact straight joint-crossing segments and wrapped paths; the polynomials fit the
    # rest (module doc)
    wraps = wrap_kinematics(meta["osim"], coords, meta["muscles"], wrap_objects) if segments else []
    wraps = [w for w in wraps if meta["muscles"][w["muscle"]] not in multi_wrap]
    multi = (multi_wrap_kinematics(meta["osim"], coords, meta["muscles"], multi_wrap)
             if segments and multi_wrap else [])
    wrapped = tuple(meta["muscles"][w["muscle"]] for w in wraps + multi)
    kinematics, segments_of = segment_kinematics(meta["osim"], coords, meta["muscles"], wrapped)
    kinematics["wraps"] = wraps
    if multi:
        kinematics["multi_wraps"] = multi
    if not segments:   # format 2: the polynomial alone (opensim-arm26)
        kinematics, segments_of = {"bodies": [], "segments": []}, [[] for _ in meta["muscles"]]
    kin = (SegmentKinematics(kinematics, len(coords))
           if kinematics["segments"] or kinematics.get("wraps") or multi else None)
    wrap_paths = None
    if wraps:
        spans = [[coords.index(c) for c in meta["spanning"][w["muscle"]]] for w in wraps]
        wrap_paths = WrappedPaths(wraps, kin, sorted({j for c in spans for j in c}))
    multi_paths = None
    if multi:
        multi_spans = [[coords.index(c) for c in meta["spanning"][w["muscle"]]] for w in multi]
        multi_paths = MultiWrappedPaths(multi, kin, sorted({j for c in multi_spans for j in c}))
    for data in (train, val):
        data["segment_lengths"] = np.zeros_like(data["lengths"])
        data["segment_arms"] = np.zeros_like(data["moment_arms"])
        if kin is not None and kinematics["segments"]:
            seg_l, seg_g = kin.lengths_and_gradients(data["poses"])
            for m, segs in enumerate(segments_of):
                cols = [coords.index(c) for c in meta["spanning"][m]]
                data["segment_lengths"][:, m] = seg_l[:, segs].sum(axis=1)
                data["segment_arms"][:, m, cols] = -seg_g[:, segs][:, :, cols].sum(axis=1)
        if wrap_paths is not None:
            wrap_l, wrap_g = wrap_paths.lengths_and_gradients(data["poses"])
            for k, (w, cols) in enumerate(zip(wraps, spans)):
                data["segment_lengths"][:, w["muscle"]] += wrap_l[:, k]
                data["segment_arms"][:, w["muscle"], cols] -= wrap_g[:, k][:, cols]
        if multi_paths is not None:
            multi_l, multi_g = multi_paths.lengths_and_gradients(data["poses"])
            for k, (w, cols) in enumerate(zip(multi, multi_spans)):
                data["segment_lengths"][:, w["muscle"]] += multi_l[:, k]
                data["segment_arms"][:, w["muscle"], cols] -= multi_g[:, k][:, cols]
    lo, hi = np.array(meta["range_min"]), np.array(meta["range_max"])
    muscles_out = []
    kept = {}
    if only is not None:   # the other muscles' pieces from the packaged file (same .osim, seeds)
        old = json.loads((DATA / f"{name}.json").read_text())
        if old["source"]["osim_sha256"] != meta["osim_sha256"] or old["sampling"]["seeds"] != meta["seeds"]:
            raise ValueError(f"{name}: --only needs the packaged fit to come from the same "
                             f".osim and seeds")
        kept = {mu["name"]: mu["pieces"] for mu in old["muscles"] if mu["name"] not in only}
    for m, muscle in enumerate(meta["muscles"]):
        cols = [coords.index(c) for c in meta["spanning"][m]]
        if muscle in kept:
            muscles_out.append({"name": muscle, "coordinates": meta["spanning"][m],
                                "pieces": kept[muscle]}
                               | ({"segments": segments_of[m]} if segments else {}))
            continue
        failure_jump = WRAP_FAILURE if max_length_ratio is None else min(
            WRAP_FAILURE, (max_length_ratio - 1.0) * float(np.median(train["lengths"][:, m])))
        pieces_spec = piece_conditions(meta, muscle, failure_jump)
        pieces = []
        for conds in pieces_spec:
            def select(data):
                return condition_mask(data["poses"], coords, conds)

            failed_t = wrap_failures(meta, muscle, m, train, failure_jump)
            failed_v = wrap_failures(meta, muscle, m, val, failure_jump)
            if max_length_ratio is not None:
                limit = max_length_ratio * np.median(train["lengths"][:, m])
                failed_t = failed_t | (train["lengths"][:, m] > limit)
                failed_v = failed_v | (val["lengths"][:, m] > limit)
            st, sv = select(train) & ~failed_t, select(val) & ~failed_v
            n_failed = [int((select(train) & failed_t).sum()), int((select(val) & failed_v).sum())]
            if not sv.any():  # a piece too narrow for the validation poses: judged on train
                val_m, sv = train, st
            else:
                val_m = val

            c_p, h_p = piece_scaling(conds, cols, coords, lo, hi)  # a split piece: its interval

            def arrays(data, sel):
                """Scaled poses and the targets of the polynomial: OpenSim's l_MT and r less
                the segments'."""
                x = (data["poses"][sel][:, cols] - c_p) / h_p
                return (x, data["lengths"][sel, m] - data["segment_lengths"][sel, m],
                        (data["moment_arms"][sel, m] - data["segment_arms"][sel, m])[:, cols])

            xt, lt, rt = arrays(train, st)
            xv, lv, rv = arrays(val_m, sv)
            cap = MAX_DEGREE_WRAPPED if muscle in wrapped else MAX_DEGREE
            fit = fit_piece(xt, lt, rt, xv, lv, rv, h_p, OPTIONS, cap)
            # isolated wrapping failures: samples far from this fit are left out, then refit
            out_t = np.abs(predict(xt, fit.exponents, fit.coefficients, h_p)[0] - lt) > OUTLIER
            out_v = np.abs(predict(xv, fit.exponents, fit.coefficients, h_p)[0] - lv) > OUTLIER
            if out_t.any() or out_v.any():
                n_failed[0] += int(out_t.sum())
                n_failed[1] += int(out_v.sum())
                xt, lt, rt = xt[~out_t], lt[~out_t], rt[~out_t]
                xv, lv, rv = xv[~out_v], lv[~out_v], rv[~out_v]
                fit = fit_piece(xt, lt, rt, xv, lv, rv, h_p, OPTIONS, cap)
            piece = piece_json(fit, c_p, h_p, conds, len(lt), len(lv))
            piece["excluded_wrap_failures"] = {"train": n_failed[0], "validation": n_failed[1]}
            pieces.append(piece)
        muscles_out.append({"name": muscle, "coordinates": meta["spanning"][m], "pieces": pieces}
                           | ({"segments": segments_of[m]} if segments else {}))
    data = {
        "format": FORMAT if segments else FORMATS[0],
        "model": name,
        "source": {k: meta[k] for k in ("osim", "osim_sha256", "opensim_version")},
        "sampling": {"command": ".venv-opensim/bin/python tools/opensim/path_samples.py",
                     "seeds": meta["seeds"],
                     "sizes": {k: int(len(np.load(OUT / f"{name}_{k}.npz")["poses"]))
                               for k in ("train", "validation")},
                     "moment_arms_by_finite_difference":
                         meta.get("moment_arms_by_finite_difference", {})},
        "fit": {"command": ".venv/bin/python tools/opensim/fit_paths.py",
                "fitter": "muscle_model.path_fit.fit_piece",
                "arm_weight": OPTIONS.arm_weight, "ridge": OPTIONS.ridge,
                "select_m": (OPTIONS.select * np.array(OPTIONS.targets)).tolist(),
                "max_degree": MAX_DEGREE, "max_terms": MAX_TERMS,
                "max_degree_wrapped": MAX_DEGREE_WRAPPED,
                "wrap_failure_jump_m": WRAP_FAILURE,
                "wrap_failure_rule": "a jump > min(wrap_failure_jump_m, (max_length_ratio - 1) "
                                     "x median training l_MT) (is_failure)", "outlier_m": OUTLIER,
                "max_length_ratio": max_length_ratio,
                "wrap_objects": list(wrap_objects) if segments else [],
                "wrapped_paths": list(wrapped) if segments else [],
                "length_limits_m": None if max_length_ratio is None else {
                    mu: float(max_length_ratio * np.median(train["lengths"][:, k]))
                    for k, mu in enumerate(meta["muscles"])}},
        "coordinates": coords,
        "range_min": lo.tolist(),
        "range_max": hi.tolist(),
        "muscles": muscles_out,
    }
    if segments:
        data["kinematics"] = kinematics
    return data


def main() -> None:
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="*", help="models to fit (default: every sampled one)")
    parser.add_argument("--max-length-ratio", type=float, default=None,
                        help="leave out samples with l_MT > this × the muscle's median (wrapping "
                             "failures; macaque-arm: 1.5)")
    parser.add_argument("--no-segments", action="store_true",
                        help="polynomial alone, format 2 (opensim-arm26: no joint-crossing "
                             "segment passes close to zero length, and its fit predates them)")
    parser.add_argument("--wrap-objects", default=",".join(DEFAULT_OBJECTS),
                        help="comma-separated WrapEllipsoids over which a muscle wrapping only "
                             "one of them is computed exactly (path_wraps.py; '' for none)")
    parser.add_argument("--multi-wrap", default="",
                        help="comma-separated muscles whose whole path is computed with all its "
                             "wrap objects, ellipsoids and cylinders (path_multiwrap; "
                             "limblab-monkey-arm: bicep_lh,bicep_sh)")
    parser.add_argument("--only", default=None,
                        help="comma-separated muscles to refit; the others' pieces are copied "
                             "from the packaged file (their fit targets do not depend on the "
                             "wraps; a full fit is not re-run)")
    args = parser.parse_args()
    names = args.models or sorted(p.name[:-len("_meta.json")] for p in OUT.glob("*_meta.json"))
    DATA.mkdir(parents=True, exist_ok=True)
    for name in names:
        t0 = time.perf_counter()
        data = fit_model(name, args.max_length_ratio, not args.no_segments,
                         tuple(o for o in args.wrap_objects.split(",") if o),
                         None if args.only is None else tuple(args.only.split(",")),
                         tuple(o for o in args.multi_wrap.split(",") if o))
        (DATA / f"{name}.json").write_text(json.dumps(data, separators=(",", ":")) + "\n")
        surrogate = PathSurrogate(data)
        print(f"{name}: fitted in {time.perf_counter() - t0:.1f} s")
        for m in data["muscles"]:
            for p in m["pieces"]:
                e = p["validation_errors_m"]
                print(f"  {m['name']:26s} {','.join(m['coordinates']):60.60s} d={p['degree']:2d} "
                      f"terms={p['n_terms']:4d} val mm: l {e['length_rms']*1e3:.3f}/"
                      f"{e['length_max']*1e3:.3f} r {e['moment_arm_rms']*1e3:.3f}/"
                      f"{e['moment_arm_max']*1e3:.3f}" + f" excl {p['excluded_wrap_failures']}" + (f" piece {p['conditions']}" if "conditions" in p else ""))
        assert surrogate.muscles == tuple(data_m["name"] for data_m in data["muscles"])


if __name__ == "__main__":
    main()

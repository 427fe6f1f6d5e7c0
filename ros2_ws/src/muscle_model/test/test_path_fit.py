"""The path-surrogate fitter (muscle_model.path_fit) on paths whose l(q) is known, and on arm26.

Synthetic paths: a polynomial (recovered to rounding), a straight muscle between a point on
the first body and a point on the last body of a chain of revolute joints (smooth, moment
arms 1-10 cm, exact moment arms by complex step), the same with a conditional via point and
with a kink, and poses on a manifold (a coordinate a function of two others, as a
PointConstraint or a coupler makes them). arm26: re-fitted from OpenSim 4.6 samples
(``test/data/paths/opensim-arm26_fit.npz``, ``tools/opensim/path_fit_reference.py``) and
checked on the held-out OpenSim set ``test_path_surrogate.py`` uses, against the acceptance
targets (length 0.5 mm RMS / 2 mm max, moment arm 1 mm RMS / 3 mm max).

Tolerances: the fitter keeps the lowest degree whose validation errors are within 0.3 × the
targets; held-out poses are drawn from the same distribution as the validation ones, so the
held-out errors are checked against the targets themselves (the margin the 0.3 leaves for
poses not sampled).
"""
from __future__ import annotations

import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import Coordinate, OsimError
from muscle_model import path_fit
from muscle_model.path_fit import (ERROR_KEYS, TARGETS, FitOptions, condition_mask, fit_surrogate,
                                   import_paths, predict, validate, write_json)
from muscle_model.path_surrogate import PathSurrogate, load_path_surrogate

DATA = Path(__file__).resolve().parent / "data" / "paths"
S_BOUND = 10.0   # m: bound on Σ_t |a_t| of a piece (as test_path_surrogate.py)


# ---------------------------------------------------------------- synthetic exact paths

def _rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues' rotation about a unit axis, (..., 3, 3); complex angles allowed."""
    c, s = np.cos(angle), np.sin(angle)
    x, y, z = axis
    k = 1 - c
    return np.stack([np.stack([c + x * x * k, x * y * k - z * s, x * z * k + y * s], -1),
                     np.stack([y * x * k + z * s, c + y * y * k, y * z * k - x * s], -1),
                     np.stack([z * x * k - y * s, z * y * k + x * s, c + z * z * k], -1)], -2)


class Chain:
    """A straight muscle from ``origin`` (ground) to ``insertion`` on the last body of a chain
    of revolute joints (random axes, joint centres ≈ 1 cm apart); optional via point on the
    last body, in the path while coordinate ``via_coordinate`` lies in ``via_range``
    (a ConditionalPathPoint), and a kink: + ``kink_slope`` · max(q_k − at, 0)."""

    def __init__(self, n_coords: int, seed: int, via=None, kink=None) -> None:
        rng = np.random.default_rng(seed)
        self.axes = rng.normal(size=(n_coords, 3))
        self.axes /= np.linalg.norm(self.axes, axis=1)[:, None]
        self.offsets = rng.normal(scale=0.01, size=(n_coords, 3))
        self.origin = rng.normal(scale=0.02, size=3) + [0.0, 0.12, 0.0]
        self.insertion = rng.normal(scale=0.02, size=3) + [0.0, -0.12, 0.0]
        self.via = via          # (coordinate index, lo, hi, point on the last body)
        self.kink = kink        # (coordinate index, at, slope m/rad)

    def _points(self, q):
        rot = np.broadcast_to(np.eye(3, dtype=q.dtype), q.shape[:1] + (3, 3))
        p = np.zeros(q.shape[:1] + (3,), dtype=q.dtype)
        for j in range(q.shape[1]):
            p = p + rot @ self.offsets[j]
            rot = rot @ _rotation(self.axes[j], q[:, j])
        return p, rot

    def length(self, q: np.ndarray) -> np.ndarray:
        p, rot = self._points(q)
        ins = p + rot @ self.insertion
        straight = np.sqrt(np.sum((ins - self.origin) ** 2, axis=1))
        if self.via is not None:
            j, lo, hi, point = self.via
            v = p + rot @ np.asarray(point)
            via = (np.sqrt(np.sum((v - self.origin) ** 2, axis=1))
                   + np.sqrt(np.sum((ins - v) ** 2, axis=1)))
            qj = q[:, j].real
            straight = np.where((qj >= lo) & (qj <= hi), via, straight)
        if self.kink is not None:
            j, at, slope = self.kink
            straight = straight + slope * np.where(q[:, j].real > at, q[:, j] - at, 0.0)
        return straight

    def moment_arms(self, q: np.ndarray) -> np.ndarray:
        """−∂l/∂q_j by complex step (exact to rounding; step 1e-30 rad)."""
        out = np.empty(q.shape)
        for j in range(q.shape[1]):
            qc = q.astype(complex)
            qc[:, j] += 1e-30j
            out[:, j] = -self.length(qc).imag / 1e-30
        return out


def _samples(paths: list[tuple[Chain, list[int]]], q: np.ndarray):
    """lengths (n, n_muscles) and moment arms (n, n_muscles, n_coords) of chains on columns."""
    l = np.zeros((len(q), len(paths)))
    r = np.zeros((len(q), len(paths), q.shape[1]))
    for m, (chain, cols) in enumerate(paths):
        l[:, m] = chain.length(q[:, cols])
        r[:, m][:, cols] = chain.moment_arms(q[:, cols])
    return l, r


def _within(report: dict, bound=TARGETS) -> list[str]:
    return [f"{m}: " + " ".join(f"{e[k] * 1e3:.3f}" for k in ERROR_KEYS) + " mm"
            for m, e in report.items() if any(e[k] > b for k, b in zip(ERROR_KEYS, bound))]


COORDS = ["a", "b", "c", "d"]
LO, HI = np.full(4, -0.35), np.full(4, 0.35)


def _uniform(n, seed, lo=LO, hi=HI):
    return lo + np.random.default_rng(seed).random((n, len(lo))) * (hi - lo)


# ---------------------------------------------------------------- the fitter

def test_polynomial_is_recovered_to_rounding():
    """l a cubic in q (total degree 3, two coordinates), moment arms its exact −∂l/∂q: with
    targets below rounding the fitter climbs to degree 3, where the least squares is exact
    but for the ridge: its bias on the equilibrated coefficients is ≈ ridge / μ_min ≈ 1.7e-10
    relative (μ_min = 0.62, the smallest eigenvalue of the unit-diagonal normal matrix of
    these samples), ≲ 1e-10 m on l ≈ 0.2 m; r = −∂l/∂q multiplies it by |T_3'| / h ≤ 9 / 0.35:
    ≲ 3e-9 m. Off the samples l and r equal the cubic's within those bounds."""
    def cubic(q):
        a, b = q[:, 0], q[:, 1]
        return 0.2 + 0.03 * a - 0.02 * b + 0.01 * a * b + 0.015 * a ** 3 - 0.008 * a * b ** 2

    def arms(q):
        a, b = q[:, 0], q[:, 1]
        return -np.stack([0.03 + 0.01 * b + 0.045 * a ** 2 - 0.008 * b ** 2,
                          -0.02 + 0.01 * a - 0.016 * a * b], axis=1)

    q = _uniform(300, 1)[:, :2]
    options = FitOptions(targets=(1e-13, 1e-13, 1e-13, 1e-13), max_degree=5)
    data, _ = fit_surrogate("cubic", COORDS[:2], LO[:2], HI[:2], ["m"], [COORDS[:2]], q,
                            cubic(q)[:, None], arms(q)[:, None], options=options)
    assert data["muscles"][0]["pieces"][0]["degree"] == 3
    surrogate = PathSurrogate(data)
    qt = _uniform(200, 2)[:, :2]
    l, r = surrogate.lengths_and_moment_arms(qt)
    np.testing.assert_allclose(l[:, 0], cubic(qt), rtol=0, atol=1e-10)
    np.testing.assert_allclose(r[:, 0], arms(qt), rtol=0, atol=3e-9)


def test_smooth_path_meets_the_targets_on_heldout_poses():
    """Chains over 3 and 4 coordinates (moment arms up to ≈ 6 cm): held-out errors within
    the targets; the degree is above 1 (a line would not do) and the moment arms of the
    coordinates not spanned are exactly zero."""
    paths = [(Chain(3, 11), [0, 1, 2]), (Chain(4, 12), [0, 1, 2, 3]), (Chain(2, 13), [1, 3])]
    q = _uniform(1500, 3)
    l, r = _samples(paths, q)
    spanned = [[COORDS[j] for j in cols] for _, cols in paths]
    data, report = fit_surrogate("chain", COORDS, LO, HI, ["m0", "m1", "m2"], spanned, q, l, r)
    qh = _uniform(500, 4)
    lh, rh = _samples(paths, qh)
    held = validate(data, qh, lh, rh)
    assert not _within(held), _within(held)
    assert all(v["degrees"][0] > 1 for v in held.values())
    assert set(report) == {"m0", "m1", "m2"} and all(v["meets_targets"] for v in report.values())
    arms = PathSurrogate(data).moment_arms(qh)
    assert np.all(arms[:, 2, [0, 2]] == 0.0)


def test_conditional_point_and_kink_are_pieces():
    """A via point active while c ∈ [−0.1, 0.2] (l jumps by ≈ 1-3 mm at both bounds) and a
    kink of 20 mm/rad at b = 0.1: with the conditions and the split, two resp. two pieces
    within the targets on held-out poses; as one smooth polynomial the same fit misses the
    jump or the moment-arm step (the pieces are needed, so this test can fail)."""
    via = Chain(3, 21, via=(2, -0.1, 0.2, [0.02, -0.05, 0.01]))
    kink = Chain(3, 22, kink=(1, 0.1, 0.02))
    paths = [(via, [0, 1, 2]), (kink, [0, 1, 2])]
    q = _uniform(2000, 5)
    l, r = _samples(paths, q)
    args = ("pieces", COORDS, LO, HI, ["via", "kink"], [COORDS[:3]] * 2, q, l, r)
    data, _ = fit_surrogate(*args, conditions=[[("c", -0.1, 0.2)], []],
                            splits=[{}, {"b": [0.1]}])
    pieces = {m["name"]: m["pieces"] for m in data["muscles"]}
    assert [p["conditions"] for p in pieces["via"]] == [
        [{"coordinate": "c", "range": [-0.1, 0.2], "active": True}],
        [{"coordinate": "c", "range": [-0.1, 0.2], "active": False}]]
    assert [p["conditions"] for p in pieces["kink"]] == [
        [{"coordinate": "b", "interval": [None, 0.1]}], [{"coordinate": "b", "interval": [0.1, None]}]]
    assert pieces["kink"][0]["half_width"][1] == pytest.approx(0.225)   # scaled to [−0.35, 0.1]
    qh = _uniform(600, 6)
    lh, rh = _samples(paths, qh)
    held = validate(data, qh, lh, rh)
    assert not _within(held), _within(held)
    smooth, _ = fit_surrogate(*args)
    held_smooth = validate(smooth, qh, lh, rh)
    assert not held_smooth["via"]["meets_targets"] and not held_smooth["kink"]["meets_targets"]


def test_same_samples_same_bytes(tmp_path):
    paths = [(Chain(4, 31, via=(3, 0.0, 0.35, [0.01, -0.06, 0.0])), [0, 1, 2, 3])]
    q = _uniform(800, 7)
    l, r = _samples(paths, q)
    files = []
    for k in range(2):
        data, _ = fit_surrogate("det", COORDS, LO, HI, ["m"], [COORDS], q.copy(), l.copy(),
                                r.copy(), conditions=[[("d", 0.0, 0.35)]])
        files.append(tmp_path / f"{k}.json")
        write_json(data, files[-1])
    assert files[0].read_bytes() == files[1].read_bytes()


def test_json_evaluates_as_the_fitter_predicts(tmp_path):
    """The written JSON, loaded by path_surrogate, gives the fitter's own predictions (each
    piece's polynomial where its conditions hold) within 1e-13 m: the two evaluate the same
    Chebyshev sum in different orders (products vs nested sums), rounding ≲ 1e-16 × Σ|a_t|."""
    paths = [(Chain(3, 41, via=(0, -0.35, 0.0, [0.0, -0.04, 0.02])), [0, 2, 3]),
             (Chain(2, 42, kink=(0, -0.05, 0.01)), [1, 2])]
    q = _uniform(1000, 8)
    l, r = _samples(paths, q)
    data, _ = fit_surrogate("eval", COORDS, LO, HI, ["m0", "m1"],
                            [["a", "c", "d"], ["b", "c"]], q, l, r,
                            conditions=[[("a", -0.35, 0.0)], []], splits=[{}, {"b": [-0.05]}])
    write_json(data, tmp_path / "eval.json")
    surrogate = load_path_surrogate(tmp_path / "eval.json")
    qt = _uniform(300, 9)
    sl, sr = surrogate.lengths_and_moment_arms(qt)
    for m, muscle in enumerate(data["muscles"]):
        cols = [COORDS.index(c) for c in muscle["coordinates"]]
        covered = np.zeros(len(qt), int)
        for piece in muscle["pieces"]:
            inside = condition_mask(qt, COORDS, piece.get("conditions", []))
            covered += inside
            x = (qt[inside][:, cols] - piece["center"]) / piece["half_width"]
            pl, pr = predict(x, np.array(piece["exponents"]), np.array(piece["coefficients"]),
                             np.array(piece["half_width"]))
            np.testing.assert_allclose(sl[inside, m], pl, rtol=0, atol=1e-13)
            np.testing.assert_allclose(sr[inside, m][:, cols], pr, rtol=0, atol=1e-13)
        assert np.all(covered == 1)


def test_poses_on_a_manifold_do_not_blow_up():
    """Coordinate d a function of a and b (d = 0.4 sin a + 0.5 a b) and c = a + b (a linear
    tie: polynomials in (c − a − b)² vanish with their gradient on every sample, an exact
    null space of the design from degree 2 on): the ridge keeps the coefficients finite and
    small (Σ|a_t| < 10 m), and on held-out poses of the same manifold the errors are within
    the targets."""
    def on_manifold(n, seed):
        ab = _uniform(n, seed)[:, :2]
        a, b = ab[:, 0], ab[:, 1]
        return np.stack([a, b, a + b, 0.4 * np.sin(a) + 0.5 * a * b], axis=1)

    paths = [(Chain(4, 51), [0, 1, 2, 3])]
    lo, hi = np.array([-0.35, -0.35, -0.7, -0.2]), np.array([0.35, 0.35, 0.7, 0.2])
    q = on_manifold(1500, 10)
    l, r = _samples(paths, q)
    data, _ = fit_surrogate("manifold", COORDS, lo, hi, ["m"], [COORDS], q, l, r)
    piece = data["muscles"][0]["pieces"][0]
    coefficients = np.array(piece["coefficients"])
    assert np.all(np.isfinite(coefficients)) and np.abs(coefficients).sum() < S_BOUND
    assert piece["degree"] >= 2          # past the degree where the design is singular
    qh = on_manifold(500, 11)
    lh, rh = _samples(paths, qh)
    held = validate(data, qh, lh, rh)
    assert not _within(held), _within(held)


def test_bad_input_is_refused():
    q = _uniform(50, 12)
    l, r = np.full((50, 1), 0.1), np.zeros((50, 1, 4))
    with pytest.raises(ValueError, match=r"expected \(n, 4\), \(n, 1\), \(n, 1, 4\)"):
        fit_surrogate("bad", COORDS, LO, HI, ["m"], [COORDS], q, np.zeros((50, 2)), r)
    with pytest.raises(ValueError, match=r"muscle 'm': unknown coordinate\(s\) \['e'\]"):
        fit_surrogate("bad", COORDS, LO, HI, ["m"], [["a", "e"]], q, l, r)
    with pytest.raises(ValueError, match=r"muscle 'm': unknown coordinate\(s\) \['x'\]"):
        fit_surrogate("bad", COORDS, LO, HI, ["m"], [COORDS], q, l, r, conditions=[[("x", 0, 1)]])
    with pytest.raises(ValueError, match="spans no coordinate with a range"):
        fit_surrogate("bad", COORDS, LO, [0.35, -0.35, 0.35, 0.35], ["m"], [["b"]], q, l, r)
    l[3] = np.nan
    with pytest.raises(ValueError, match="lengths not finite at 1 entries"):
        fit_surrogate("bad", COORDS, LO, HI, ["m"], [COORDS], q, l, r)


# ---------------------------------------------------------------- arm26 from OpenSim samples

def test_arm26_refit_from_opensim_samples_meets_the_targets():
    """arm26's six muscles fitted on 1500 OpenSim 4.6 samples (the splits its scan found:
    TRIlong 5, BIClong 3 wrapping switches on r_shoulder_elev), checked on the 500 held-out
    OpenSim poses of test_path_surrogate.py where OpenSim's moment arm is its own length's
    slope (``consistent``): every muscle within the targets."""
    with np.load(DATA / "opensim-arm26_fit.npz", allow_pickle=False) as d:
        fit = {k: d[k] for k in d.files}
    with np.load(DATA / "opensim-arm26_heldout.npz", allow_pickle=False) as d:
        held = {k: d[k] for k in d.files}
    meta = json.loads(str(fit["meta_json"]))
    splits = [{} for _ in meta["muscles"]]
    for m, name in enumerate(meta["muscles"]):
        for s in meta["splits"].get(name, []):
            splits[m].setdefault(s["coordinate"], []).append(s["at"])
    assert [sum(len(v) for v in s.values()) for s in splits] == [5, 0, 0, 3, 0, 0]
    data, _ = fit_surrogate("opensim-arm26", meta["coordinates"], meta["range_min"],
                            meta["range_max"], meta["muscles"], meta["spanning"],
                            fit["train_poses"], fit["train_lengths"], fit["train_moment_arms"],
                            splits=splits, validation=(fit["validation_poses"],
                                                       fit["validation_lengths"],
                                                       fit["validation_moment_arms"]))
    failures = []
    for m, name in enumerate(meta["muscles"]):
        ok = held["consistent"][:, m]
        report = validate(data, held["poses"][ok], held["lengths"][ok], held["moment_arms"][ok])
        failures += _within({name: report[name]})
    assert not failures, failures


# ---------------------------------------------------------------- import_paths

class StandInPaths:
    """The interface of ``muscle_model.osim_paths.ModelPaths`` over Chain paths (test only):
    a conditional via point on d ∈ [0, 0.2], a plain path, and a kink at b = 0.1 (moment-arm
    step 20 mm) that only the scan knows of."""

    def __init__(self, model) -> None:
        self.coordinate_names = ("a", "b", "c", "d")
        self.muscle_names = ("via", "plain", "kink")
        self._chains = {
            "via": (Chain(3, 61, via=(2, 0.0, 0.2, [0.01, -0.05, 0.0])), (0, 1, 3)),
            "plain": (Chain(2, 62), (2, 3)),
            "kink": (Chain(3, 63, kink=(1, 0.1, 0.02)), (0, 1, 2))}

    def spanned(self, muscle):
        return tuple(self.coordinate_names[j] for j in self._chains[muscle][1])

    def conditions(self, muscle):
        return (("d", 0.0, 0.2),) if muscle == "via" else ()

    def lengths(self, q):
        return np.stack([c.length(q[:, list(cols)]) for c, cols in self._chains.values()], 1)

    def moment_arms(self, q):
        r = np.zeros((len(q), 3, 4))
        for m, (c, cols) in enumerate(self._chains.values()):
            r[:, m][:, list(cols)] = c.moment_arms(q[:, list(cols)])
        return r


def _model(tmp_path):
    osim = tmp_path / "standin.osim"
    osim.write_text("<OpenSimDocument/>\n")
    coordinates = tuple(Coordinate(name, 0.0, (-0.35, 0.35), False, False) for name in "abcd")
    muscles = (types.SimpleNamespace(name="plain", class_name="Millard2012EquilibriumMuscle"),)
    return types.SimpleNamespace(name="standin", source=str(osim), coordinates=coordinates,
                                 muscles=muscles)


def test_import_paths_fits_writes_and_reports(tmp_path):
    """import_paths on the exact paths: the scan finds the kink at b = 0.1 (within 2e-6 rad:
    the bisection on slopes by central differences of step 1e-6 rad cannot tell sides
    closer than that) and not the via point's switches at d = 0 and 0.2 (its own piece
    bounds); the JSON written loads, the held-out report is that of the loaded surrogate and
    within the targets, progress rises to its fixed total, and a second import writes the
    same bytes."""
    model = _model(tmp_path)
    seen = []
    report = import_paths(model, tmp_path / "a.json", n_samples=1200, seed=3,
                          progress=lambda d, t: seen.append((d, t)), paths=StandInPaths(model))
    assert set(report) == {"via", "plain", "kink"} and not _within(report), _within(report)
    assert report["via"]["n"] == 300 and len(report["via"]["degrees"]) == 2
    done, totals = [d for d, _ in seen], {t for _, t in seen}
    assert done == sorted(done) and seen[0][0] == 0 and len(totals) == 1
    assert seen[-1][0] == seen[-1][1] == 4 + 5 + 2 + 3   # coordinates, 256-pose batches, muscles
    data = json.loads((tmp_path / "a.json").read_text())
    assert data["sampling"]["seed"] == 3 and data["source"]["osim"] == "standin.osim"
    pieces = {m["name"]: m["pieces"] for m in data["muscles"]}
    (bound,) = {p["conditions"][0]["interval"][1] for p in pieces["kink"][:1]}
    assert len(pieces["kink"]) == 2 and abs(bound - 0.1) < 2e-6
    assert [p["conditions"][0]["coordinate"] for p in pieces["via"]] == ["d", "d"]
    assert "plain" not in data["scan"]["splits"]
    found = data["scan"]["splits"]["via"]          # found, but the via point's own bounds
    assert [s["kind"] for s in found] == ["jump", "jump"]
    assert np.allclose([s["at"] for s in found], [0.0, 0.2], rtol=0, atol=1e-9)
    assert PathSurrogate(data).muscles == ("via", "plain", "kink")
    import_paths(model, tmp_path / "b.json", n_samples=1200, seed=3, paths=StandInPaths(model))
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()


def test_import_paths_writes_the_same_bytes_with_any_number_of_jobs(tmp_path):
    """The scan, the exact batches and the fits in two forked workers: the file of one job."""
    model = _model(tmp_path)
    one = import_paths(model, tmp_path / "one.json", n_samples=1200, seed=3, jobs=1,
                       paths=StandInPaths(model))
    two = import_paths(model, tmp_path / "two.json", n_samples=1200, seed=3, jobs=2,
                       paths=StandInPaths(model))
    assert (tmp_path / "one.json").read_bytes() == (tmp_path / "two.json").read_bytes()
    assert one == two


def test_import_paths_builds_model_paths_and_uses_the_callers_poses(tmp_path, monkeypatch):
    """With no ``paths`` it builds ``muscle_model.osim_paths.ModelPaths(model)``; the caller's
    ``sample_poses`` gives the poses (here: b held at 0, as a locked coordinate would be)."""
    model = _model(tmp_path)
    module = types.ModuleType("muscle_model.osim_paths")
    module.ModelPaths = StandInPaths
    monkeypatch.setitem(sys.modules, "muscle_model.osim_paths", module)

    def sample(n, rng):
        q = -0.35 + 0.7 * rng.random((n, 4))
        q[:, 1] = 0.0
        return q

    report = import_paths(model, tmp_path / "c.json", sample_poses=sample, n_samples=600)
    assert not _within(report), _within(report)
    data = json.loads((tmp_path / "c.json").read_text())
    assert data["sampling"]["sampler"] == "caller"
    with pytest.raises(ValueError, match=r"sample_poses gave \(4, 3\), expected \(4, 4\)"):
        import_paths(model, tmp_path / "d.json", sample_poses=lambda n, rng: np.zeros((n, 3)),
                     n_samples=10)


def test_import_paths_refuses_a_path_with_no_length(tmp_path):
    model = _model(tmp_path)
    paths = StandInPaths(model)
    plain = paths.lengths

    def broken(q):
        out = plain(q)
        out[q[:, 0] > 0.3, 1] = np.nan
        return out

    paths.lengths = broken
    with pytest.raises(OsimError, match=r"standin.osim: ForceSet/Millard2012EquilibriumMuscle "
                                        r"'plain'/GeometryPath: the exact path .*--lock"):
        import_paths(model, tmp_path / "e.json", n_samples=300, paths=paths)
    assert not (tmp_path / "e.json").exists()

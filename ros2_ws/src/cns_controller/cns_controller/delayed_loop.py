"""The forearm's reflex loop linearized at the hold, with the spindle conduction delay (ROS-free).

Derivation (the same equations the nodes implement), about the hold angle θ* with θ̇ = 0 and
δθ = θ − θ*, c = cos θ*:

* stretch (K 4.3, ``muscle_model.forearm_geometry``): x_f = a sin θ = −x_e, so
  δx_f = a c δθ and ẋ_f = a c θ̇ (to first order);
* spindles (K 4.4, ``spindle_reflex.spindle``): MS_f = k_sp x_f + B_sp ẋ_f (the flexor is
  stretched at the hold, H(x_f) = 1); MS_e = 0 (x_e < 0, silent); the flexor's signal
  arrives d seconds later, multiplied by the programmed amplification A (case 4);
* reflex arc with reciprocal innervation (K 4.7-4.8, ``spindle_reflex.reflex_arc``):
  Ff = F0 (Uf + A MS_f(t − d)) + K x_f + B ẋ_f,
  Fe = F0 (Ue − A MS_f(t − d)) + K x_e + B ẋ_e;
* plant (K 4.1, ``arm_dynamics.forearm``): I θ̈ = a Fe − a Ff + m g l sin θ.

The torque a (Fe − Ff) therefore carries every muscle term twice — the delayed spindle
signal excites the flexor and inhibits the extensor, and the two muscles' springs and
dashpots act in opposite senses on the same stretch. With ``sides`` = 2 (both muscles in
their linear range) the characteristic equation of δθ is the quasi-polynomial

    P(s) = I s² + c_v s + k + (k_d + b_d s) e^{−s d} = 0,

    c_v = sides a² c B,                    k   = sides a² c K − m g l c,
    k_d = sides a² c F0 A k_sp,             b_d = sides a² c F0 A B_sp.

Assumption on the force clipping (muscles only pull): both forces stay positive near the
hold, so the clipping does not act (``sides`` = 2). At θp the K 4.11-4.15 programming puts
the extensor exactly at Fe = 0 (K 4.5: "the extensor is relaxed"); with A ≥ 1 the hold
equilibrium is at θ* ≤ θp with Fe ≥ 0, so the two-sided loop is the one of the arm at rest
and of its motions toward flexion. For motions past θp the extensor is slack and only the
flexor terms remain (``sides`` = 1): then k + k_d = a² c F0 k_sp (A − 1), zero at A = 1 — the
flexor alone balances the weight at every angle by design (K 4.14-4.15), a neutral direction
with the same damping; :func:`linearize_hold` builds either loop.

The loop is of retarded type (the delay does not act on the highest derivative), so only
finitely many roots lie to the right of any vertical line. :func:`rightmost_roots` finds them
from an [N/N] Padé approximant of e^{−s d} (seeds) refined by Newton on the exact P(s);
:func:`count_roots_right_of` counts them independently with the argument principle on a
rectangle that provably contains all roots with Re s ≥ σ; :func:`delay_margin` gives the
Nyquist crossover frequency, phase margin and the delay at which the roots cross the
imaginary axis.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .gain_programming import InternalModel, program_gains


@dataclass(frozen=True)
class DelayedLoop:
    """P(s) = I s² + viscous s + stiffness + (spindle_stiffness + spindle_damping s) e^{−s delay}.

    Attributes (SI): inertia I (kg m²); viscous c_v (N m s/rad); stiffness k (N m/rad, muscle
    springs minus the gravity stiffness m g l cos θ*); spindle_stiffness k_d (N m/rad) and
    spindle_damping b_d (N m s/rad) of the delayed, amplified spindle path; delay d (s).
    """

    inertia: float
    viscous: float
    stiffness: float
    spindle_stiffness: float
    spindle_damping: float
    delay: float = 0.0

    def characteristic(self, s: np.ndarray | complex) -> np.ndarray:
        """P(s), vectorized over complex s."""
        s = np.asarray(s, dtype=np.complex128)
        return (self.inertia * s * s + self.viscous * s + self.stiffness
                + (self.spindle_stiffness + self.spindle_damping * s) * np.exp(-s * self.delay))

    def characteristic_derivative(self, s: np.ndarray | complex) -> np.ndarray:
        """dP/ds."""
        s = np.asarray(s, dtype=np.complex128)
        e = np.exp(-s * self.delay)
        return (2.0 * self.inertia * s + self.viscous + self.spindle_damping * e
                - self.delay * (self.spindle_stiffness + self.spindle_damping * s) * e)

    def open_loop(self, s: np.ndarray | complex) -> np.ndarray:
        """L(s) = (k_d + b_d s) e^{−s d} / (I s² + c_v s + k): the loop broken at the spindle
        afferent (P = denominator · (1 + L))."""
        s = np.asarray(s, dtype=np.complex128)
        return ((self.spindle_stiffness + self.spindle_damping * s) * np.exp(-s * self.delay)
                / (self.inertia * s * s + self.viscous * s + self.stiffness))

    def without_delay(self) -> "DelayedLoop":
        return replace(self, delay=0.0)

    def state_matrix(self) -> np.ndarray:
        """A of x = [δθ, δθ̇] for d = 0 (the undelayed linearization of K Table 4.2)."""
        i = self.inertia
        return np.array([[0.0, 1.0],
                         [-(self.stiffness + self.spindle_stiffness) / i,
                          -(self.viscous + self.spindle_damping) / i]])


def hold_angle(target: float, model: InternalModel = InternalModel(),
               amplification: float = 1.0) -> float:
    """θ* of the two-sided static balance with the K 4.11-4.15 gains programmed for θp.

    a (Fe − Ff) + m g l sin θ = 0 with both muscles active gives
    sin θ* = a F0 Ue / (2 a² (F0 A k_sp + K) − m g l) — θp itself at A = 1 (K 4.5-4.6),
    below it for A > 1 (the amplification must be back at 1 to hold at the target).
    The anticipated external load of case 5 is not part of this loop (F_ext = 0).
    """
    g = program_gains(target, replace(model, external_force=0.0))
    a, f0 = model.muscle_moment_arm, model.recruitment_gain
    den = 2.0 * a * a * (f0 * amplification * g.spindle_position_gain + g.muscle_stiffness) \
        - model.gravity_moment
    return math.asin(a * f0 * g.extensor_command / den)


def linearize_hold(target: float, dynamic_gain: float, delay: float,
                   model: InternalModel = InternalModel(), amplification: float = 1.0,
                   sides: int = 2) -> DelayedLoop:
    """The delayed loop at the hold of target θp (rad) with B_sp = ``dynamic_gain`` (s/m).

    K 4.1 + 4.3 + 4.4 + 4.7-4.8 linearized at θ* = :func:`hold_angle` (see the module
    docstring); ``sides`` = 2: both muscles in their linear range (reciprocal innervation
    doubles every muscle term), 1: the extensor slack (clipped at 0).
    """
    if sides not in (1, 2):
        raise ValueError(f"sides = {sides}: 2 (both muscles active) or 1 (extensor slack)")
    g = program_gains(target, replace(model, external_force=0.0))
    theta = hold_angle(target, model, amplification)
    a, f0 = model.muscle_moment_arm, model.recruitment_gain
    w = sides * a * a * math.cos(theta)
    return DelayedLoop(inertia=model.inertia,
                       viscous=w * model.viscosity,
                       stiffness=w * g.muscle_stiffness - model.gravity_moment * math.cos(theta),
                       spindle_stiffness=w * f0 * amplification * g.spindle_position_gain,
                       spindle_damping=w * f0 * amplification * dynamic_gain,
                       delay=float(delay))


def pade_exp_coefficients(order: int) -> tuple[np.ndarray, np.ndarray]:
    """[N/N] Padé approximant of e^{−x} = p(x)/q(x), coefficients lowest power first.

    p_k = (2N − k)! N! / ((2N)! k! (N − k)!) (−1)^k, q_k the same without the sign.
    """
    n = int(order)
    if n < 1:
        raise ValueError("Padé order must be >= 1")
    q = np.array([math.factorial(2 * n - k) * math.factorial(n)
                  / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k))
                  for k in range(n + 1)])
    p = q * (-1.0) ** np.arange(n + 1)
    return p, q


def _newton(loop: DelayedLoop, s: complex, iterations: int = 60,
            tol: float = 1e-13) -> tuple[complex, bool]:
    for _ in range(iterations):
        with np.errstate(all="ignore"):
            f = complex(loop.characteristic(s))
            df = complex(loop.characteristic_derivative(s))
        if not (np.isfinite(f) and np.isfinite(df)) or df == 0:
            return s, False
        step = f / df
        s -= step
        if abs(step) <= tol * max(1.0, abs(s)):
            return s, True
    return s, False


def _scale(loop: DelayedLoop, s: complex) -> float:
    """Magnitude of P's terms at s (the yardstick of a residual)."""
    e = abs(math.exp(-s.real * loop.delay))
    return (abs(loop.inertia) * abs(s) ** 2 + abs(loop.viscous) * abs(s) + abs(loop.stiffness)
            + (abs(loop.spindle_stiffness) + abs(loop.spindle_damping) * abs(s)) * e)


def rightmost_roots(loop: DelayedLoop, pade_order: int = 20, residual_tol: float = 1e-10
                    ) -> np.ndarray:
    """Roots of P(s), rightmost first (real part descending, then imaginary part).

    d = 0: the two roots of I s² + (c_v + b_d) s + k + k_d. d > 0: the roots of
    q(sd)(I s² + c_v s + k) + p(sd)(k_d + b_d s) with the [N/N] Padé pair (p, q) of e^{−x}
    (written in x = s d, so the polynomial is well scaled) are seeds; each is refined by
    Newton on the exact quasi-polynomial and kept if it converged with
    |P(s)| ≤ residual_tol · (size of P's terms at s); duplicates are merged. Only roots the
    approximant resolves (|s d| up to ≈ N) are returned — the rightmost ones of a retarded
    loop; :func:`count_roots_right_of` checks none is missing.
    """
    if loop.delay == 0.0:
        r = np.roots([loop.inertia, loop.viscous + loop.spindle_damping,
                      loop.stiffness + loop.spindle_stiffness]).astype(np.complex128)
        return r[np.lexsort((-r.imag, -r.real))]
    d = loop.delay
    p, q = pade_exp_coefficients(pade_order)
    # I s² + c s + k in x = s d, times d²: I x² + c d x + k d²; k_d + b_d s → (k_d d + b_d x)/d
    plant = np.polynomial.Polynomial([loop.stiffness * d * d, loop.viscous * d, loop.inertia])
    spindle = np.polynomial.Polynomial([loop.spindle_stiffness * d * d, loop.spindle_damping * d])
    poly = plant * np.polynomial.Polynomial(q) + spindle * np.polynomial.Polynomial(p)
    found: list[complex] = []
    for x in poly.roots():
        s, ok = _newton(loop, complex(x) / d)
        if not ok or abs(complex(loop.characteristic(s))) > residual_tol * _scale(loop, s):
            continue
        if abs(s.imag) < 1e-9 * max(1.0, abs(s)):
            s = complex(s.real, 0.0)
        if all(abs(s - t) > 1e-7 * max(1.0, abs(s)) for t in found):
            found.append(s)
    r = np.array(found, dtype=np.complex128)
    return r[np.lexsort((-r.imag, -r.real))]


def spectral_abscissa(loop: DelayedLoop, pade_order: int = 20) -> float:
    """max Re s over the roots of P: < 0 ⇔ the linearized loop is asymptotically stable."""
    return float(rightmost_roots(loop, pade_order)[0].real)


def root_bound(loop: DelayedLoop, sigma: float) -> float:
    """R such that every root with Re s ≥ σ has |s| ≤ R.

    For Re s ≥ σ, |e^{−s d}| ≤ E = e^{−σ d}, so P(s) = 0 implies
    I |s|² ≤ (|c_v| + |b_d| E)|s| + |k| + |k_d| E; R is the positive root of the equality.
    """
    e = math.exp(-sigma * loop.delay)
    b = abs(loop.viscous) + abs(loop.spindle_damping) * e
    c = abs(loop.stiffness) + abs(loop.spindle_stiffness) * e
    return (b + math.sqrt(b * b + 4.0 * loop.inertia * c)) / (2.0 * loop.inertia)


def count_roots_right_of(loop: DelayedLoop, sigma: float = 0.0, points: int = 4000) -> int:
    """Number of roots of P with Re s > σ, by the argument principle.

    The winding number of P along the rectangle [σ, σ + 2R] × [−2R, 2R] (R =
    :func:`root_bound`, so the rectangle holds every such root) — no Padé approximation. The
    sampling is refined until no step turns the phase by more than 1 rad. A root on the
    contour (Re s = σ exactly) makes the count ill-defined.
    """
    r = 2.0 * root_bound(loop, sigma) + 1.0
    corners = [complex(sigma, -r), complex(sigma + r, -r), complex(sigma + r, r),
               complex(sigma, r), complex(sigma, -r)]
    n = points
    for _ in range(12):
        path = np.concatenate([np.linspace(a, b, n, endpoint=False)
                               for a, b in zip(corners[:-1], corners[1:])] + [[corners[0]]])
        phase = np.angle(loop.characteristic(path))
        step = np.angle(np.exp(1j * np.diff(phase)))
        if np.max(np.abs(step)) < 1.0:
            return int(round(step.sum() / (2.0 * math.pi)))
        n *= 2
    raise RuntimeError("argument principle: phase not resolved (a root on the contour?)")


@dataclass(frozen=True)
class DelayMargin:
    """Nyquist crossover of L(jω) and the delays at which the roots cross the jω axis.

    crossover: ω_c (rad/s) with |L(jω_c)| = 1 (None: no crossover, the delay cannot
    destabilize); phase_margin: ω_c (τ_c − d) in rad — the extra phase lag the loop
    tolerates at ω_c; critical_delay τ_c: the smallest delay at which a root sits on jω_c;
    margin = τ_c − d (s), see :func:`delay_margin`.
    """

    crossover: float | None
    critical_delay: float
    margin: float
    phase_margin: float


def crossover_frequencies(loop: DelayedLoop) -> np.ndarray:
    """ω > 0 with |k_d + j b_d ω| = |k − I ω² + j c_v ω| (|L(jω)| = 1), independent of d.

    With w = ω²: I² w² + (c_v² − 2 I k − b_d²) w + k² − k_d² = 0.
    """
    i, c, k, kd, bd = (loop.inertia, loop.viscous, loop.stiffness, loop.spindle_stiffness,
                       loop.spindle_damping)
    w = np.roots([i * i, c * c - 2.0 * i * k - bd * bd, k * k - kd * kd])
    w = np.real(w[(np.abs(np.imag(w)) < 1e-12 * max(1.0, np.max(np.abs(w)))) & (np.real(w) > 0)])
    return np.sort(np.sqrt(w))


def delay_margin(loop: DelayedLoop) -> DelayMargin:
    """The delay margin of the loop at its delay d: τ_c − d (phase margin / crossover).

    At a crossover ω_c, P(jω) = 0 needs e^{−jωτ} = −D(jω)/N(jω) (D = I s² + c_v s + k,
    N = k_d + b_d s): τ = (−arg(−D/N) mod 2π)/ω_c + 2πn/ω_c. τ_c is the smallest such τ ≥ 0
    over all crossovers: the first delay at which a root reaches the imaginary axis. If the
    undelayed loop is stable, the loop is stable for every d < τ_c; with a single crossover
    (the forearm hold: k < 0 < k + k_d, so k² < k_d² and the quadratic in ω² has exactly one
    positive root) every crossing is to the right, so it is stable exactly for d < τ_c and
    the margin τ_c − d is negative when it is not.
    """
    best = (math.inf, None)
    for w in crossover_frequencies(loop):
        s = 1j * w
        dd = loop.inertia * s * s + loop.viscous * s + loop.stiffness
        nn = loop.spindle_stiffness + loop.spindle_damping * s
        tau = float((-np.angle(-dd / nn)) % (2.0 * math.pi) / w)
        if tau < best[0]:
            best = (tau, w)
    tau, w = best
    if w is None:
        return DelayMargin(None, math.inf, math.inf, math.inf)
    return DelayMargin(float(w), tau, tau - loop.delay, float(w * (tau - loop.delay)))


@dataclass(frozen=True)
class HoldDesign:
    """The hold gains the CNS programs for target θp given its spindle delay d.

    dynamic_gain: B_sp at the hold (s/m); amplification: A at the hold (1: any A > 1 moves
    the equilibrium below θp, :func:`hold_angle`); loop: the two-sided delayed loop with
    them; roots: its rightmost roots; stable_range: (B_lo, B_hi), the B_sp interval (s/m)
    around ``dynamic_gain`` over which that loop stays stable at A = 1.
    """

    target: float
    delay: float
    dynamic_gain: float
    amplification: float
    loop: DelayedLoop
    roots: np.ndarray
    stable_range: tuple[float, float]


def _abscissa_of_gain(target: float, delay: float, model: InternalModel, pade_order: int):
    def f(bsp: float) -> float:
        return spectral_abscissa(linearize_hold(target, bsp, delay, model), pade_order)
    return f


def _boundary(f, inside: float, outside: float, tol: float = 1e-5) -> float:
    """Bisection for the sign change of f between a stable and an unstable gain."""
    lo, hi = inside, outside
    while abs(hi - lo) > tol * max(1.0, abs(inside)):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def design_hold(target: float, delay: float, model: InternalModel = InternalModel(),
                maximum: float = 1.4, pade_order: int = 16, grid: int = 41) -> HoldDesign:
    """Hold gains from the linearized delayed loop: the B_sp that minimizes its spectral
    abscissa (the slowest mode decays fastest), with A = 1.

    B_sp ∈ [0, maximum] is scanned on a grid (log-spaced from 1e-4·maximum) and refined by a
    bounded Brent search around the best grid point; the stable interval is then bracketed
    by bisection on the sign of the spectral abscissa. Raises ValueError if no B_sp in the
    range makes the delayed loop stable (e.g. a delay beyond the loop's delay margin at
    every gain).
    """
    from scipy.optimize import minimize_scalar

    f = _abscissa_of_gain(target, delay, model, pade_order)
    gains = np.concatenate([[0.0], maximum * np.logspace(-4.0, 0.0, grid - 1)])
    values = np.array([f(float(b)) for b in gains])
    i = int(np.argmin(values))
    lo, hi = float(gains[max(i - 1, 0)]), float(gains[min(i + 1, grid - 1)])
    best = minimize_scalar(f, bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-7 * maximum})
    bsp, value = (float(best.x), float(best.fun)) if best.fun < values[i] else (float(gains[i]),
                                                                               float(values[i]))
    if value >= 0.0:
        raise ValueError(f"no spindle velocity gain in [0, {maximum}] s/m makes the loop "
                         f"with a {delay} s delay stable at the hold of θp = {target} rad "
                         f"(best {bsp:.4g} s/m: rightmost root real part {value:.3g} 1/s)")
    stable = values < 0.0
    below = [float(b) for b, ok in zip(gains, stable) if b < bsp and not ok]
    above = [float(b) for b, ok in zip(gains, stable) if b > bsp and not ok]
    b_lo = _boundary(f, bsp, max(below)) if below else 0.0
    b_hi = _boundary(f, bsp, min(above)) if above else maximum
    loop = linearize_hold(target, bsp, delay, model)
    return HoldDesign(target, delay, bsp, 1.0, loop, rightmost_roots(loop), (b_lo, b_hi))


def scaled(loop: DelayedLoop, gain: float) -> DelayedLoop:
    """The loop with the spindle path (k_d, b_d) multiplied by ``gain`` (a change of A)."""
    return replace(loop, spindle_stiffness=gain * loop.spindle_stiffness,
                   spindle_damping=gain * loop.spindle_damping)


def gain_margins(loop: DelayedLoop, tol: float = 1e-6, limit: float = 1e3) -> tuple[float, float]:
    """(g_lo, g_hi): the loop stays stable for spindle-path gains g·(k_d, b_d), g_lo < g < g_hi.

    The Nyquist gain margins of L(s) (one unstable open-loop pole: the weight's, so a lower
    margin exists: below it the spindle stiffness no longer beats gravity), found by
    bisection on the sign of the spectral abscissa of :func:`scaled` loops. Requires the loop
    to be stable at g = 1.
    """
    def stable(g: float) -> bool:
        return spectral_abscissa(scaled(loop, g)) < 0.0

    if not stable(1.0):
        raise ValueError("gain margins of an unstable loop")
    bounds = []
    for direction in (0.5, 2.0):
        inside, outside = 1.0, direction
        while stable(outside):
            inside, outside = outside, outside * direction
            if outside > limit or outside < 1.0 / limit:
                outside = None
                break
        if outside is None:
            bounds.append(0.0 if direction < 1 else math.inf)
            continue
        while abs(outside - inside) > tol * inside:
            mid = 0.5 * (inside + outside)
            inside, outside = (mid, outside) if stable(mid) else (inside, mid)
        bounds.append(0.5 * (inside + outside))
    return bounds[0], bounds[1]

"""The Ia stretch reflex of a Hill-MTU body, and the afferent pathways' conduction delays.

Afferent conduction (ARCHITECTURE "Time, the loop and determinism"; issue 7 item 6): each
fibre type's rate travels from the muscle to the spinal cord through its own sim-time delay
line, d_p = ``<p>_conduction_delay`` / step exchange steps (p = ia, ii, ib; exact multiples
only, :func:`neuromuscular_common.delay_line.delay_steps`). What the spinal cord receives at
step k is the rate the muscle's receptors produced at step k − d_p:

    f_p,cord(k) = f_p(k − d_p),    f_p of P 3.1-3.4,

and before the line has filled, the pathway carries the rate of step 0 (the system was at rest
in its initial state; :class:`~neuromuscular_common.delay_line.DelayLine`).

Stretch reflex (the monosynaptic loop of K ch. 4 — spindle afferents excite their own
muscle's motoneurons, K 4.7 — with P 3.1's Ia rate as the spindle signal, on a Hill-MTU arm):
for each muscle m of the loop, the reflex adds to the descending excitation (the muscle kind
``hill_mtu`` sums u = clip(α + reflex, 0, 1), P 2.3)

    reflex_m(k) = g · (f_Ia,m(k − d_Ia − d_c) − f_Ia,m(0))⁺,

g the reflex gain (excitation per imp/s), d_c the central delay (``stretch_reflex_central_delay``:
the synapse, the motoneuron and the efferent conduction back to the muscle, lumped; a delay
line on the reflex drive), f_Ia,m(0) the muscle's Ia rate at rest (step 0:
the loop starts at rest; the reflex answers what the stretch adds), (·)⁺ = max(·, 0) (the
motoneurons are only excited: a rate below rest drives nothing; the antagonists' inhibition
is the K 4.7-4.8 arc's, not this loop's). The excitation is thus u = α + g·(ΔIa)⁺ with α the
CNS's command (the baseline). The loop delay is d_Ia + d_c; the Ia conduction delay d_Ia must
be at least one exchange step: f_Ia(k) needs the muscle state of step k, which needs the reflex
drive of step k (no algebraic loop within a step). With d_Ia ≥ 1 step the arriving rate of
step k+1 is already in the delay line when step k's afferents are computed
(:meth:`DelayLine.upcoming`), so the reflex of step k+1 reads it; before the first afferent
step (k = 0, and every k < d_Ia by the rest convention) the arriving rate is the rest rate and
the reflex drive is 0.

Timing this gives (the acceptance of arm-stretch-reflex): a stretch whose Ia first exceeds its
rest rate at step k1 raises the reflex drive at k1 + d_Ia + d_c, the activation at
k1 + d_Ia + d_c + 1 (explicit Euler of P 2.3, :mod:`muscle_model.hill_muscles`) and with it the
force.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from neuromuscular_common.delay_line import DelayLine
from neuromuscular_common.parameters import check_known_names
from neuromuscular_common.topics import AFFERENT_TYPES


class AfferentConduction:
    """Per-pathway conduction delay lines from the receptors to the spinal cord.

    Args:
        delay_steps: fibre type ("ia", "ii", "ib") → delay in exchange steps (>= 0).
    """

    def __init__(self, delay_steps: Mapping[str, int]) -> None:
        missing = [p for p in AFFERENT_TYPES if p not in delay_steps]
        if missing:
            raise ValueError(f"no conduction delay for the fibre type(s) {missing}")
        self.delay_steps = {p: int(delay_steps[p]) for p in AFFERENT_TYPES}
        self.lines = {p: DelayLine(self.delay_steps[p]) for p in AFFERENT_TYPES}

    def push(self, rates: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The rates produced at step k in, the rates arriving at the cord at step k out
        (f_p(k − d_p), each shape (n_muscles,))."""
        return {p: self.lines[p].push(rates[p]) for p in AFFERENT_TYPES}


class IaStretchReflex:
    """reflex_m(k) = g (f_Ia,m(k − d_Ia) − f_Ia,m(0))⁺ for the loop's muscles, 0 for the others.

    Args:
        muscle_names: every muscle of the body, in array order.
        loop_muscles: the muscles whose Ia feeds back to their own α (names of the body).
        gain: g, excitation per imp/s (>= 0; 0 = no reflex).
        ia_line: the Ia conduction delay line (:class:`AfferentConduction`), at least one step.
        central_delay_steps: d_c, the central + efferent delay of the drive, steps (>= 0).
        parameter: the parameter name that lists ``loop_muscles`` (for the error messages).
    """

    def __init__(self, muscle_names: Sequence[str], loop_muscles: Sequence[str], gain: float,
                 ia_line: DelayLine, central_delay_steps: int = 0,
                 parameter: str = "stretch_reflex_muscles") -> None:
        names = tuple(muscle_names)
        check_known_names(parameter, loop_muscles, names, "the body's muscles")
        if gain < 0:
            raise ValueError(f"stretch reflex gain {gain} must be >= 0")
        self.active = bool(loop_muscles) and gain > 0.0
        if self.active and ia_line.steps < 1:
            raise ValueError("the stretch reflex needs 'ia_conduction_delay' >= one exchange "
                             "step: the Ia rate of a step needs that step's muscle state, which "
                             "needs the step's reflex drive")
        self.in_loop = np.isin(np.array(names, dtype=object), list(loop_muscles))
        self.gain = float(gain)
        self.ia_line = ia_line
        self.central = DelayLine(central_delay_steps)
        self.rest_rate: np.ndarray | None = None      # f_Ia(0), set by the first afferent step

    def observe(self, ia_rate: np.ndarray) -> None:
        """Record the Ia rate produced at a step (the first one is the rest rate)."""
        if self.rest_rate is None:
            self.rest_rate = np.array(ia_rate, dtype=np.float64, copy=True)

    def drive(self) -> np.ndarray:
        """The reflex drive of the coming step, shape (n_muscles,); call once per step. 0
        before any afferent step (the pathway carries the rest rate), then through the central
        delay line (which carried 0 before t = 0), and 0 for the muscles outside the loop."""
        n = len(self.in_loop)
        if not self.active:
            return np.zeros(n)
        if self.rest_rate is None:
            at_cord = np.zeros(n)
        else:
            arriving = self.ia_line.upcoming()
            at_cord = np.where(self.in_loop,
                               self.gain * np.maximum(arriving - self.rest_rate, 0.0), 0.0)
        return self.central.push(at_cord)

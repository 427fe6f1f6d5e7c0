"""One path model from two, per muscle: a path surrogate for the muscles it holds, a model's
exact paths for the others (``nmloop model import --paths auto``).

A surrogate fitted at import (``muscle_model.path_fit.import_paths``) meets the acceptance of
issue 17 (MTU length 0.5 mm RMS / 2 mm max, moment arms 1 mm RMS / 3 mm max at held-out
poses) on some muscles only (arm26: 4 of 6). The body then keeps the surrogate of those
muscles (fast) and takes the exact geometry (:class:`muscle_model.osim_paths.JointPaths`,
OpenSim's lengths and moment arms, slow) of the rest only: the ``hill_mtu`` kind's
``paths: ./NAME.paths.json`` (holding the passing muscles, :func:`surrogate_subset`) beside
``exact_paths: ./NAME.osim`` (every muscle of the model the surrogate does not hold).

Each row is its own source's, bit for bit: the surrogate's r = −∂l_MT/∂q, the exact paths'
OpenSim moment arms (``ModelPaths.force_moment_arms``). Units: q rad or m per coordinate,
lengths m, moment arms m (m/rad)."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .osim_paths import JointPaths
from .path_surrogate import PathSurrogate


def surrogate_subset(data: dict, muscles: Sequence[str]) -> dict:
    """The surrogate JSON ``data`` (format 2, as ``path_fit`` writes it) with only the
    ``muscles`` named (in the file's order; every name must be one of its muscles). A
    surrogate with a ``kinematics`` block (segments or wraps shared by index across muscles,
    ``tools/opensim/fit_paths.py``) is refused: a ValueError, as is an unknown name."""
    have = [m["name"] for m in data["muscles"]]
    unknown = [m for m in muscles if m not in have]
    if unknown:
        raise ValueError(f"path surrogate {data.get('model')!r}: no muscles {unknown} (it has "
                         f"{have})")
    if data.get("kinematics"):
        raise ValueError(f"path surrogate {data.get('model')!r}: a surrogate with a kinematics "
                         "block cannot be split per muscle")
    keep = set(muscles)
    return {**data, "muscles": [m for m in data["muscles"] if m["name"] in keep]}


class MixedPaths:
    """The path model of a body whose muscles take their path from two sources: ``surrogate``
    (a :class:`~muscle_model.path_surrogate.PathSurrogate` over ``joints``) for the muscles it
    holds, the model's exact paths over ``joints`` (:class:`JointPaths` of ``model``, an
    ``arm_dynamics.osim.OsimModel`` read with ``urdf_skeleton=False``) for every other muscle
    of the model.

    ``muscles``: every muscle of the model, in its file order; ``coordinates``: ``joints``;
    ``sources``: muscle → "surrogate" or "exact". ``lengths_and_moment_arms(q)`` as a
    PathSurrogate's: q (n_joints,) or (n, n_joints) → l_MT (…, n_muscles), moment arms
    (…, n_muscles, n_joints). A surrogate over other coordinates, or holding a muscle the
    model does not have, is a ValueError."""

    def __init__(self, surrogate: PathSurrogate, model, joints: Sequence[str]) -> None:
        joints = tuple(joints)
        if tuple(surrogate.coordinates) != joints:
            raise ValueError(f"the path surrogate is over {list(surrogate.coordinates)}, not "
                             f"the joints {list(joints)}")
        names = tuple(m.name for m in model.muscles)
        foreign = [m for m in surrogate.muscles if m not in names]
        if foreign:
            raise ValueError(f"the path surrogate's muscles {foreign} are not muscles of "
                             f"{model.source}")
        self.surrogate = surrogate
        self.muscles: tuple[str, ...] = names
        self.muscle_names = names
        self.coordinates: tuple[str, ...] = joints
        self.coordinate_names = joints
        held = set(surrogate.muscles)
        self.exact_muscles: tuple[str, ...] = tuple(m for m in names if m not in held)
        self.sources: dict[str, str] = {m: "surrogate" if m in held else "exact" for m in names}
        self.exact = JointPaths(model, joints, self.exact_muscles) if self.exact_muscles else None
        self._surrogate_rows = np.array([names.index(m) for m in surrogate.muscles], dtype=int)
        self._exact_rows = np.array([names.index(m) for m in self.exact_muscles], dtype=int)

    def lengths_and_moment_arms(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """l_MT (…, n_muscles) m and moment arms (…, n_muscles, n_joints) m at q (…, n_joints)
        (one pose or a batch of them): each muscle's row from its source."""
        q = np.asarray(q, dtype=float)
        batch = q.shape[:-1]
        flat = q.reshape(-1, q.shape[-1])
        n_m, n_j = len(self.muscles), len(self.coordinates)
        lengths = np.empty((len(flat), n_m))
        arms = np.empty((len(flat), n_m, n_j))
        l_s, r_s = self.surrogate.lengths_and_moment_arms(flat)
        lengths[:, self._surrogate_rows] = l_s
        arms[:, self._surrogate_rows] = r_s
        if self.exact is not None:
            l_e, r_e = self.exact.lengths_and_moment_arms(flat)
            lengths[:, self._exact_rows] = l_e
            arms[:, self._exact_rows] = r_e
        return lengths.reshape(batch + (n_m,)), arms.reshape(batch + (n_m, n_j))

    def lengths(self, q: np.ndarray) -> np.ndarray:
        """l_MT (…, n_muscles) m at q (…, n_joints)."""
        return self.lengths_and_moment_arms(q)[0]

    def moment_arms(self, q: np.ndarray) -> np.ndarray:
        """Moment arms (…, n_muscles, n_joints) m at q (…, n_joints)."""
        return self.lengths_and_moment_arms(q)[1]

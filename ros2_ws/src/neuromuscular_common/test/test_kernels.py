"""The compiled kernels (neuromuscular_common.kernels): found, cached on disk after the warm-up
``make build`` runs, and still runnable as plain Python with ``NUMBA_DISABLE_JIT=1``.

Tolerance of the JIT-off comparison: 1e-12 m: the same IEEE operations; libm's and numpy's
transcendental functions may differ in the last bits.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from neuromuscular_common import kernels

SRC = Path(__file__).resolve().parents[2]
PATH = os.pathsep.join(str(p) for p in sorted(SRC.iterdir()) if (p / "package.xml").exists())


def _python(code: str, **env: str) -> str:
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": PATH, **env}, timeout=600)
    assert run.returncode == 0, run.stderr
    return run.stdout


def test_the_kernel_modules_are_found_from_their_decorator():
    found = kernels.kernel_modules(kernels.PACKAGES)
    assert {"muscle_model.path_cylinder", "muscle_model.path_wrap"} <= set(found)
    assert "neuromuscular_common.kernels" not in found


def test_after_the_warm_up_every_kernel_loads_from_the_disk_cache():
    """``python -m neuromuscular_common.kernels`` (what make build runs), then a new process
    asks for each kernel's machine code: every one a cache hit, none compiled."""
    _python("from neuromuscular_common.kernels import main; main()")
    out = _python(
        "import importlib, json\n"
        "from neuromuscular_common import kernels as k\n"
        "stats = {}\n"
        "for m in k.kernel_modules(k.PACKAGES):\n"
        "    for name, obj in vars(importlib.import_module(m)).items():\n"
        "        if isinstance(obj, k._Lazy) and obj._signature is not None:\n"
        "            s = obj.compiled().stats\n"
        "            stats[f'{m}.{name}'] = [sum(s.cache_hits.values()), "
        "sum(s.cache_misses.values())]\n"
        "print(json.dumps(stats))\n")
    stats = json.loads(out)
    assert len(stats) >= 2
    assert all(hits == 1 and misses == 0 for hits, misses in stats.values()), stats


def test_with_the_jit_disabled_the_kernels_run_as_python_and_agree():
    """The same wrapped lengths and tangent points of a cylinder (spiral iteration) and a
    constrained ellipsoid (its tangent points chosen by calcTangentPoint's iteration) with
    NUMBA_DISABLE_JIT=1 as compiled."""
    code = """
import json, numpy as np
from muscle_model.path_cylinder import wrap_cylinder
from muscle_model.path_multiwrap import _wrap_many
rng = np.random.default_rng(3)
ang, rho = rng.uniform(0, 6.3, (2, 200)), rng.uniform(0.022, 0.1, (2, 200))
p = np.stack([rho * np.cos(ang), rho * np.sin(ang), rng.uniform(-0.05, 0.05, (2, 200))], -1)
a, l, r1, r2 = wrap_cylinder(p[0], p[1], 0.02, 0.2, '+x', False, True)
d = rng.normal(size=(100, 3)); d /= np.linalg.norm(d, axis=1)[:, None]
off = rng.normal(size=(100, 3)) * 0.015
e = _wrap_many({'kind': 'ellipsoid', 'radii': [0.05, 0.04, 0.06], 'quadrant': '+y'},
               'hybrid', off + 0.09 * d, off - 0.09 * d, False)
print(json.dumps({'action': a.tolist(), 'length': l.tolist(), 'r1': r1.tolist(),
                  'r2': r2.tolist(), 'e_action': e[0].tolist(), 'e_r1': e[1].tolist(),
                  'e_r2': e[2].tolist(), 'e_surface': e[3].tolist()}))
"""
    compiled = json.loads(_python(code))
    python = json.loads(_python(code, NUMBA_DISABLE_JIT="1"))
    assert compiled["action"] == python["action"]
    assert compiled["e_action"] == python["e_action"]
    assert sum(x >= 1 for x in compiled["action"]) > 20          # the iterations ran
    assert sum(x == 2 for x in compiled["e_action"]) > 20
    for key in ("length", "r1", "r2", "e_r1", "e_r2", "e_surface"):
        np.testing.assert_allclose(python[key], compiled[key], rtol=0, atol=1e-12, err_msg=key)

#!/usr/bin/env python3
"""Issue 17's import acceptance: ``nmloop model import`` of the thoracoscapular shoulder
(``--paths auto``: the path surrogate fitted on the model's own exact paths; its six
``ground_thorax_*`` coordinates locked at their defaults), run ``--runs`` times in a row with
the given ``--jobs``, each from nothing into its own directory: the wall and CPU seconds of
each, and whether every run wrote the same files byte for byte.

    .venv/bin/python benchmarks/model_import_time.py [--jobs N ...] [--runs 2] \\
        [--out benchmarks/results/model-import-tsm-<date>.json]

``--jobs`` may be given several times (e.g. ``--jobs 1 --jobs 2``: the serial fit beside the
parallel one, in the same run of this script; all their files must be equal). The JSON holds
the machine, the date and the load average before and after each run (read the figures with
the load: the machine may be shared).
"""
from __future__ import annotations

import argparse
import filecmp
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from datetime import datetime, timezone
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
for _p in sorted((REPO / "ros2_ws/src").iterdir()):
    sys.path.insert(0, str(_p))
from neuromuscular_bringup.benchmark import _machine  # noqa: E402

TSM = REPO / "models/tsm-shoulder/TSM_subject_noWeight.osim"


def thorax_locks() -> list[str]:
    """``--lock`` arguments: every ``ground_thorax_*`` coordinate at its default value."""
    root = ET.parse(TSM).getroot()
    args = []
    for c in root.iter("Coordinate"):
        name = c.get("name", "")
        if name.startswith("ground_thorax_"):
            args += ["--lock", f"{name}={float(c.findtext('default_value'))!r}"]
    return args


def same_files(a: Path, b: Path) -> bool:
    """Every file under ``a`` and ``b`` equal, byte for byte (the body name differs by dir)."""
    fa = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    fb = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    return fa == fb and all(filecmp.cmp(a / p, b / p, shallow=False) for p in fa)


def one_import(out: Path, jobs: int) -> dict:
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    load = os.getloadavg()
    t0 = time.perf_counter()
    subprocess.run([str(REPO / "scripts/nmloop"), "model", "import", str(TSM), "--name", "tsm",
                    "--out", str(out), "--quiet", "--jobs", str(jobs), *thorax_locks()],
                   check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {"jobs": jobs, "wall_s": wall, "cpu_s": (after.ru_utime - children.ru_utime)
            + (after.ru_stime - children.ru_stime), "load_before": load,
            "load_after": os.getloadavg()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    day = datetime.now(timezone.utc).strftime("%Y%m%d")
    ap.add_argument("--jobs", type=int, action="append", default=None)
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=REPO / f"benchmarks/results/model-import-tsm-{day}.json")
    args = ap.parse_args()
    jobs = args.jobs or [len(os.sched_getaffinity(0))]
    runs, dirs = [], []
    with tempfile.TemporaryDirectory(prefix="nmloop-bench-import-") as tmp:
        for j in jobs:
            for k in range(args.runs):
                out = Path(tmp) / f"jobs{j}-run{k}"
                runs.append(one_import(out, j))
                dirs.append(out)
                print(f"jobs {j} run {k}: {runs[-1]['wall_s']:.1f} s wall, "
                      f"{runs[-1]['cpu_s']:.1f} s CPU", flush=True)
        identical = all(same_files(dirs[0], d) for d in dirs[1:])
        files = sorted(str(p.relative_to(dirs[0])) for p in dirs[0].rglob("*") if p.is_file())
    result = {"machine": _machine(), "model": str(TSM.relative_to(REPO)),
              "command": "nmloop model import TSM --name tsm --paths auto --lock "
                         "ground_thorax_*=<default> --jobs N",
              "runs": runs, "all_files_identical": identical, "files": files}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"all files identical: {identical}; wrote {args.out}")
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())

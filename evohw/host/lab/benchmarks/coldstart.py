"""Benchmark of a new user's first run: ``evohw evolve --engine fast`` on a fresh clone, right
after ``make setup``, in all (process start to exit; target 5 s).

A fresh clone of this checkout's HEAD is made in a temporary folder. Its code is run with this
environment's interpreter and libraries but from the clone (``PYTHONPATH``: the clone's packages
come before the editable install), so the clone's numba cache starts empty, as on a new
machine. Then, as ``make setup`` does, ``python -m evohw.sim.warm`` compiles the kernels into the
clone's ``__pycache__``, and the first evolution runs to 300 s with its replay. The same first
run without the warm-up is timed in a second clone for comparison.
"""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.paths import SOURCE_CHECKOUT

__all__ = ["run"]

_ROOT = SOURCE_CHECKOUT


def _clone(into):
    subprocess.run(["git", "clone", "--quiet", "--local", "--no-hardlinks", str(_ROOT),
                    str(into)], check=True)
    return into


def _timed(clone, *args):
    """Seconds a command in the clone took, and its standard output."""
    env = dict(os.environ, PYTHONPATH=str(clone))
    env.pop("NUMBA_CACHE_DIR", None)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *args], cwd=clone, env=env, capture_output=True,
                          text=True)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed in {clone}:\n{done.stderr[-2000:]}")
    return seconds, done.stdout


def _first_run(clone, seed):
    seconds, out = _timed(clone, "-m", "evohw.host.cli", "evolve", "--engine", "fast", "--seed",
                          str(seed), "--out", str(clone / "runs" / "first"), "--json")
    summary = json.loads(out.strip().splitlines()[-1])
    return seconds, summary


def run(quick=False):
    seed = 1
    with tempfile.TemporaryDirectory(prefix="evohw-coldstart-") as tmp:
        warm_clone = _clone(Path(tmp) / "warm")
        warm_s, _ = _timed(warm_clone, "-m", "evohw.sim.warm")
        first_s, summary = _first_run(warm_clone, seed)
        figures = [
            Figure("make setup's numba warm-up (python -m evohw.sim.warm)", warm_s, "s",
                   "once per clone; the kernels are cached in __pycache__"),
            Figure(f"first evohw evolve --engine fast --seed {seed}, after set-up", first_s, "s",
                   f"in all (target 5 s): {summary['generations']:,} generations to "
                   f"{summary['best_fitness_ms']:,} ms, wall_s {summary['wall_s']:.2f}, replay "
                   f"included")]
        if not quick:
            cold_clone = _clone(Path(tmp) / "cold")
            cold_s, cold = _first_run(cold_clone, seed)
            figures.append(Figure("the same first run without the warm-up", cold_s, "s",
                                  "numba compiles first "
                                  f"(compile_s {cold.get('compile_s', 0):.1f})"))
    return figures

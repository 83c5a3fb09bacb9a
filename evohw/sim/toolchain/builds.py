"""The simulator build cache under ``build/``: which builds there are, and pruning them.

``build/cocotb/<design>-<simulator>-<digest>`` and ``build/verilated/<design>-<kind>-<digest>``
each hold one build of one design variant (``build/verilator-runtime/<key>`` the Verilator
run-time objects they share); they are made again on demand, so any of them may go.
Every use of a build rewrites its ``.lock`` file, so the newest time stamp in a build directory is
when it was last used. A cocotb Verilator build without :data:`STAMP`, or a Verilated one with
an ``obj`` folder, was made by an older evohw that kept Verilator's intermediate files (about
180 MB a system).
"""

import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from evohw.hdl.export import BUILD_DIR
from evohw.sim.toolchain.cocotb_runner import STAMP

__all__ = ["Build", "cached_builds", "stale_builds", "remove_builds"]

_CACHES = ("cocotb", "verilated", "verilator-runtime")


@dataclass(frozen=True)
class Build:
    path: Path
    size: int              # bytes
    last_used: float       # seconds since the epoch
    outdated: bool         # made by an older evohw (rebuilt on next use anyway)

    @property
    def days_unused(self):
        return (time.time() - self.last_used) / 86400


def _build(path):
    files = [p for p in path.rglob("*") if p.is_file()]
    size = sum(p.stat().st_size for p in files)
    last = max((p.stat().st_mtime for p in files), default=path.stat().st_mtime)
    if path.parent.name == "cocotb":
        outdated = "-verilator-" in path.name and not (path / STAMP).exists()
    elif path.parent.name == "verilated":   # one that kept its object files (older evohw)
        outdated = (path / "obj").exists()
    else:                   # Verilator's run-time objects (verilator_runtime), made on demand
        outdated = False
    return Build(path, size, last, outdated)


def cached_builds(root=BUILD_DIR):
    """Every build directory in the caches under ``root``, oldest use first."""
    builds = [_build(p) for cache in _CACHES if (Path(root) / cache).is_dir()
              for p in sorted((Path(root) / cache).iterdir()) if p.is_dir()]
    return sorted(builds, key=lambda b: b.last_used)


def stale_builds(builds, *, unused_days):
    """The builds worth removing: outdated ones, and those unused for more than ``unused_days``
    days (0: every build)."""
    if unused_days < 0:
        raise ValueError(f"unused days must be >= 0, got {unused_days}")
    return [b for b in builds if b.outdated or b.days_unused >= unused_days]


def remove_builds(builds):
    """Delete the builds' directories; the bytes freed."""
    freed = 0
    for b in builds:
        shutil.rmtree(b.path, ignore_errors=True)
        freed += b.size
    return freed

"""`evohw clean`: prune the simulator builds under ``build/`` that are no longer needed.

Every build is made again on demand (Verilator takes 20-60 s a system), so pruning loses only
time. By default it removes the builds made by an older evohw (which kept ~180 MB of Verilator
intermediate files each) and those unused for 14 days; ``--unused-days 0`` removes every build.

Only folders that carry evohw's build marker (:data:`evohw.params.paths.BUILD_MARKER`, written
by the code that makes a build) are builds: anything else in the caches (a user's folder, a
file, a symbolic link) is left where it is and named, and symbolic links are never followed.
"""

import os
import shutil
from pathlib import Path

from evohw.hdl.export import BUILD_DIR
from evohw.host.commands.options import number_in
from evohw.params.paths import BUILD_MARKER
from evohw.sim.toolchain.builds import Build, stale_builds
from evohw.sim.toolchain.cocotb_runner import STAMP

__all__ = ["add_arguments", "run", "survey"]

#: The cache folders under the build folder (sim/toolchain/builds.py describes them).
CACHES = ("cocotb", "verilated", "verilator-runtime")


def add_arguments(parser):
    parser.add_argument("--unused-days", type=number_in(0, what="a number of days"), default=14,
                        metavar="D",
                        help="also remove builds not used for D days (0: every build; "
                             "default 14)")
    parser.add_argument("--build-dir", type=Path, default=BUILD_DIR, metavar="DIR",
                        help="the build folder (default: the checkout's build/)")
    parser.add_argument("--dry-run", action="store_true",
                        help="list what would be removed, remove nothing")


def _mb(n):
    return f"{n / 1e6:,.1f} MB"


def _measure(path):
    """A marked build folder as a :class:`Build`: its bytes and last use from the files in it
    (``lstat``: a link inside counts as a link, never as what it points to)."""
    size, last = 0, os.lstat(path).st_mtime
    for folder, _, names in os.walk(path):            # (does not descend into links)
        for name in names:
            st = os.lstat(os.path.join(folder, name))
            size += st.st_size
            last = max(last, st.st_mtime)
    if path.parent.name == "cocotb":   # an older evohw's Verilator build, without its stamp
        outdated = "-verilator-" in path.name and not (path / STAMP).exists()
    else:                              # an older evohw's Verilated build kept its objects
        outdated = path.parent.name == "verilated" and (path / "obj").is_dir()
    return Build(path, size, last, outdated)


def _not_a_build(path):
    """Why ``path`` (an entry of a cache folder) is not a build evohw may remove, or None."""
    if path.is_symlink():
        return "a symbolic link (not followed)"
    if not path.is_dir():
        return "not a folder"
    marker = path / BUILD_MARKER
    if marker.is_symlink() or not marker.is_file():
        return (f"no {BUILD_MARKER} marker: not a build evohw made (one made before builds "
                f"were marked gets the marker at its next use)")
    return None


def survey(root):
    """``(builds, left)`` under the build folder ``root``: the marked builds (oldest use
    first) and ``(path, why)`` of every other entry of the caches, which is not touched."""
    builds, left = [], []
    for cache in CACHES:
        folder = Path(root) / cache
        if folder.is_symlink():
            left.append((folder, "a symbolic link (not followed)"))
            continue
        if not folder.is_dir():
            continue
        for path in sorted(folder.iterdir()):
            why = _not_a_build(path)
            if why is None:
                builds.append(_measure(path))
            else:
                left.append((path, why))
    return sorted(builds, key=lambda b: b.last_used), left


def _remove(builds):
    """Delete the builds' folders; ``(bytes freed, [(build, error)])`` (a build that could not
    be removed is reported, not counted)."""
    freed, failed = 0, []
    for b in builds:
        try:
            shutil.rmtree(b.path)                      # (refuses a link; never follows one)
        except OSError as exc:
            failed.append((b, exc.strerror or str(exc)))
            continue
        freed += b.size
    return freed, failed


def run(args):
    if not args.build_dir.is_dir():
        print(f"{args.build_dir}: no build folder; nothing to clean")
        return 0
    builds, left = survey(args.build_dir)
    stale = stale_builds(builds, unused_days=args.unused_days)
    for b in stale:
        why = "made by an older evohw" if b.outdated else f"unused for {b.days_unused:.0f} days"
        print(f"{'would remove' if args.dry_run else 'removing'} {b.path} ({_mb(b.size)}, {why})")
    for path, why in left:
        print(f"{'would leave' if args.dry_run else 'left'} {path}: {why}")
    total = sum(b.size for b in builds)
    if args.dry_run:
        print(f"{len(stale)} of {len(builds)} builds, {_mb(sum(b.size for b in stale))} of "
              f"{_mb(total)}, would be removed; {len(left)} other entries left")
        return 0
    freed, failed = _remove(stale)
    for b, error in failed:
        print(f"could not remove {b.path}: {error}")
    print(f"removed {len(stale) - len(failed)} of {len(builds)} builds: {_mb(freed)} freed, "
          f"{_mb(total - freed)} kept" + (f"; {len(left)} other entries left" if left else ""))
    return 1 if failed else 0

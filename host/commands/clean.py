"""`evohw clean`: prune the simulator builds under ``build/`` that are no longer needed.

Every build is made again on demand (Verilator takes 20-60 s a system), so pruning loses only
time. By default it removes the builds made by an older evohw (which kept ~180 MB of Verilator
intermediate files each) and those unused for 14 days; ``--unused-days 0`` removes every build.
"""

from pathlib import Path

from evohw.hdl.export import BUILD_DIR
from evohw.host.commands.options import number_in
from evohw.sim.toolchain.builds import cached_builds, remove_builds, stale_builds

__all__ = ["add_arguments", "run"]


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


def run(args):
    if not args.build_dir.is_dir():
        print(f"{args.build_dir}: no build folder; nothing to clean")
        return 0
    builds = cached_builds(args.build_dir)
    stale = stale_builds(builds, unused_days=args.unused_days)
    for b in stale:
        why = "made by an older evohw" if b.outdated else f"unused for {b.days_unused:.0f} days"
        print(f"{'would remove' if args.dry_run else 'removing'} {b.path} ({_mb(b.size)}, {why})")
    total = sum(b.size for b in builds)
    if args.dry_run:
        print(f"{len(stale)} of {len(builds)} builds, {_mb(sum(b.size for b in stale))} of "
              f"{_mb(total)}, would be removed")
        return 0
    freed = remove_builds(stale)
    print(f"removed {len(stale)} of {len(builds)} builds: {_mb(freed)} freed, "
          f"{_mb(total - freed)} kept")
    return 0

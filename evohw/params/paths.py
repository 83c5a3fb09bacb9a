"""Where evohw is and where it writes: the source checkout it runs from (if any) and the build
directory of generated Verilog and simulator builds.

From a checkout (an editable install, or the tests) builds go to ``<checkout>/build``; from an
installed wheel to ``$XDG_CACHE_HOME/evohw/build`` (``~/.cache/evohw/build``), never into
site-packages. ``EVOHW_BUILD_DIR`` overrides both.
"""

import os
from pathlib import Path

__all__ = ["SOURCE_CHECKOUT", "BUILD_DIR", "BUILD_MARKER", "mark_build"]


def _source_checkout():
    """The repository folder this code runs from, or None for an installed wheel (there the
    package sits in ``site-packages/evohw`` and there is no ``pyproject.toml`` beside it)."""
    root = Path(__file__).resolve().parents[2]        # evohw/params/paths.py -> the checkout
    if (root / "pyproject.toml").is_file() and (root / "evohw" / "params" / "paths.py").is_file():
        return root
    return None


#: The source checkout (None when evohw runs from an installed wheel).
SOURCE_CHECKOUT = _source_checkout()


def _build_dir():
    if os.environ.get("EVOHW_BUILD_DIR"):
        return Path(os.environ["EVOHW_BUILD_DIR"]).resolve()
    if SOURCE_CHECKOUT is not None:
        return SOURCE_CHECKOUT / "build"
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "evohw" / "build"


#: Generated files (Verilog, simulator builds, netlists) go below here; never committed.
BUILD_DIR = _build_dir()


#: The file that says a folder of the build caches is a build evohw made (and may delete):
#: `evohw clean` removes only folders that hold it.
BUILD_MARKER = ".evohw-build"


def mark_build(directory):
    """Mark ``directory`` (an existing build folder) as evohw's own build."""
    marker = Path(directory) / BUILD_MARKER
    if not marker.exists():
        marker.write_text("a build made by evohw; evohw clean may remove this folder\n")

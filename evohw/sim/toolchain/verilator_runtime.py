"""Verilator's run-time library, compiled once and shared by every build.

Each Verilator build compiles the design's C++ and also Verilator's own run-time library
(``verilated.cpp``, ``verilated_vpi.cpp``, ``verilated_threads.cpp``, ``verilated_dpi.cpp``):
about 16 s of CPU, the same objects in every build made with the same flags. Between the
``verilator`` step (which writes the makefiles) and ``make``, :func:`restore` copies those
objects from a cache into the build's object directory, newer than the makefile that they
depend on, so ``make`` compiles the design alone; :func:`store` fills the cache after a build
that compiled them.

A cache entry is keyed by everything that decides how the run-time is compiled: the build's
``<prefix>.mk`` (the user's compiler flags and the run-time's location; not the program's
name, so that builds of different designs share the entry), the ``VM_*`` settings of
``<prefix>_classes.mk`` (tracing, threads, timing, coverage, which run-time files), the
variables given to make (the optimisation levels), the C++ compiler's version and the run-time
sources' contents. Any change is another entry, never a
stale object. The cache lives under ``<build dir>/verilator-runtime/``; deleting it costs one
compile.

The module is also a command, run by the cocotb runner between its build steps::

    python -m evohw.sim.toolchain.verilator_runtime restore|store OBJ_DIR [MAKE_VAR=VALUE ...]
"""

import functools
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from evohw.params.paths import BUILD_DIR, mark_build

__all__ = ["CACHE", "runtime_objects", "restore", "store"]

CACHE = BUILD_DIR / "verilator-runtime"
PREFIX = "Vtop"

# `VM_GLOBAL_FAST += verilated verilated_vpi` and scalar settings such as `VM_TRACE = 0`; the
# design's own class lists (VM_CLASSES_*, VM_SUPPORT_*) are not the run-time's business, nor is
# VM_PARALLEL_BUILDS (whether the design's C++ is compiled file by file or as one: verilated.mk
# compiles the run-time by the same rule either way). With it in the key, a design too small
# to be split compiled a run-time of its own, about 20 s of CPU.
_SETTING = re.compile(r"^(VM_(?!CLASSES|SUPPORT|PARALLEL_BUILDS)[A-Z0-9_]+)\s*\+?=\s*(.*)$")


@functools.cache
def _compiler_version(cxx):
    try:
        return subprocess.run([cxx, "--version"], capture_output=True, text=True,
                              check=False).stdout
    except OSError:
        return ""


def _settings(obj_dir, prefix):
    text = (Path(obj_dir) / f"{prefix}_classes.mk").read_text()
    lines = text.replace("\\\n", " ").splitlines()     # a value continued with backslashes
    return [(k, " ".join(v.split())) for k, v in
            (m.groups() for m in map(_SETTING.match, lines) if m)]


def runtime_objects(obj_dir, prefix=PREFIX):
    """The run-time library's object files this build links (``verilated.o``, ...)."""
    names = []
    for key, value in _settings(obj_dir, prefix):
        if key in ("VM_GLOBAL_FAST", "VM_GLOBAL_SLOW"):
            names += value.split()
    return [f"{n}.o" for n in names]


def _runtime_source(obj_dir, prefix):
    """The run-time's include folder, from the makefile Verilator wrote."""
    text = (Path(obj_dir) / f"{prefix}.mk").read_text()
    m = re.search(r"^VERILATOR_ROOT\s*\??=\s*(.+)$", text, re.M)
    root = Path(m.group(1).strip()) if m else Path(os.environ.get("VERILATOR_ROOT", "."))
    return root / "include"


# `default: <program>`: the program's name (the design's, under cocotb) is the makefile's first
# target and its link rule's; it is no part of how the run-time is compiled.
_PROGRAM = re.compile(r"^default:\s*(\S+)\s*$", re.M)


def _makefile(obj_dir, prefix):
    """``<prefix>.mk`` with the program's name replaced by a placeholder: builds of different
    designs with the same settings share one entry (with the name in the key, every design
    compiled its own copy of the run-time, about 16 s of CPU each)."""
    text = (Path(obj_dir) / f"{prefix}.mk").read_text()
    m = _PROGRAM.search(text)
    if m:
        text = re.sub(rf"(?<![\w/.-]){re.escape(m.group(1))}(?![\w/.-])", "<program>", text)
    return text


def _key(obj_dir, prefix, make_vars=()):
    obj_dir = Path(obj_dir)
    h = hashlib.sha256()
    h.update(_makefile(obj_dir, prefix).encode())
    h.update(repr(list(make_vars)).encode())
    h.update(repr(_settings(obj_dir, prefix)).encode())
    h.update(_compiler_version(os.environ.get("CXX", "c++")).encode())
    include = _runtime_source(obj_dir, prefix)
    for obj in runtime_objects(obj_dir, prefix):
        source = include / (obj[:-2] + ".cpp")
        h.update(source.read_bytes() if source.exists() else obj.encode())
    h.update((include / "verilated.h").read_bytes() if (include / "verilated.h").exists()
             else b"")
    return h.hexdigest()[:16]


def restore(obj_dir, prefix=PREFIX, cache=None, make_vars=()):
    """Copy the cached run-time objects into ``obj_dir`` (after ``verilator``, before
    ``make``). True when every one was there; otherwise nothing is copied and make compiles
    them. ``make_vars``: the variables the build's make is given (``OPT_GLOBAL=-O3``, ...),
    part of the key as the makefile is."""
    obj_dir = Path(obj_dir)
    entry = Path(cache or CACHE) / _key(obj_dir, prefix, make_vars)
    objects = runtime_objects(obj_dir, prefix)
    if not objects or not all((entry / o).is_file() for o in objects):
        return False
    for o in objects:
        target = obj_dir / o
        shutil.copyfile(entry / o, target)
        os.utime(target)          # newer than the makefile make checks it against
    mark_build(entry)             # (an entry stored before builds were marked)
    return True


def store(obj_dir, prefix=PREFIX, cache=None, make_vars=()):
    """Put the run-time objects a finished build compiled into the cache (once per key; two
    builds storing the same entry at once leave one); ``make_vars`` as for :func:`restore`."""
    obj_dir = Path(obj_dir)
    cache = Path(cache or CACHE)
    entry = cache / _key(obj_dir, prefix, make_vars)
    objects = runtime_objects(obj_dir, prefix)
    if entry.is_dir() or not objects or not all((obj_dir / o).is_file() for o in objects):
        return False
    cache.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=cache, prefix=".staging-"))
    try:
        for o in objects:
            shutil.copyfile(obj_dir / o, staging / o)
        mark_build(staging)
        os.rename(staging, entry)            # atomic: a reader sees all of it or nothing
    except OSError:                          # another build stored it first
        shutil.rmtree(staging, ignore_errors=True)
        return False
    return True


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2 or argv[0] not in ("restore", "store") \
            or not all("=" in v for v in argv[2:]):
        print("usage: python -m evohw.sim.toolchain.verilator_runtime restore|store OBJ_DIR "
              "[MAKE_VAR=VALUE ...]", file=sys.stderr)
        return 2
    action, obj_dir, *make_vars = argv
    (restore if action == "restore" else store)(obj_dir, make_vars=make_vars)
    return 0


if __name__ == "__main__":
    sys.exit(main())

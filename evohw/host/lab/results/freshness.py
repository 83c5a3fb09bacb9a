"""What a published result is and what its record knows: the parameter groups and the code it
depends on (their digests), the record on disk (``docs/results/<name>.json``: written from a
clean tree only, with a seal of its fields) and whether it is stale. The producers are
:mod:`evohw.host.lab.results.catalogue`'s; rendering the blocks is
:mod:`evohw.host.lab.results.markdown`'."""

import dataclasses
import enum
import hashlib
import importlib
import json
import os
import platform
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from evohw.host.records.files import provenance, write_json_atomic
from evohw.params.paths import SOURCE_CHECKOUT

__all__ = ["GROUPS", "EVOLUTION", "group_hash", "params_hashes", "Result", "Context",
           "results_dir", "machine", "start_of_measurement", "refuse_a_dirty_tree", "write_record",
           "seal", "unsealed_fields", "default_calibration", "read_record", "is_fresh",
           "staleness"]

#: The parameter groups a result can depend on: modules of :mod:`evohw.params`.
GROUPS = ("beam", "sensors", "vfpga", "controllers", "ga", "systems", "board", "thesis")
#: What every evolution depends on: the plant, its sensors, the controller, the GA, the system.
EVOLUTION = ("beam", "sensors", "vfpga", "controllers", "ga", "systems")


# --- the parameter hash -----------------------------------------------------------------------

def _canonical(value):
    """``value`` as JSON-able data with a fixed order, or ``_SKIP`` for what is code, not a
    parameter (functions, classes, modules). An object of another kind is refused: its repr
    could carry an address and change the hash from one process to the next."""
    if isinstance(value, (bool, int, str)) or value is None:
        return value
    if isinstance(value, float):
        return repr(value)              # exact: 0.1 and 0.1000000001 must differ
    if isinstance(value, enum.Enum):
        return _canonical(value.value)
    if isinstance(value, type) or callable(value) or type(value).__name__ == "module":
        return _SKIP
    if dataclasses.is_dataclass(value):
        return {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, (set, frozenset)):
        return sorted((_canonical(v) for v in value), key=repr)
    if hasattr(value, "tolist"):        # numpy arrays and scalars
        return _canonical(value.tolist())
    raise TypeError(f"no canonical form for a {type(value).__name__} parameter: {value!r:.80}")


_SKIP = object()


def group_hash(group):
    """A 16-hex-digit hash of one parameter group's values: the data names of
    ``evohw.params.<group>.__all__`` (a calibration's constants, a system's spec, ...),
    recomputed from the objects as they are now, so a changed constant changes it."""
    if group not in GROUPS:
        raise ValueError(f"unknown parameter group {group!r}; known: {', '.join(GROUPS)}")
    module = importlib.import_module(f"evohw.params.{group}")
    data = {}
    for name in sorted(module.__all__):
        value = _canonical(getattr(module, name))
        if value is not _SKIP:
            data[name] = value
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=_no_skip)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _no_skip(value):
    # (a function inside a data structure, e.g. a default factory: code, not a value)
    if value is _SKIP:
        return None
    raise TypeError(repr(value))


def params_hashes(groups):
    """``{group: hash}`` of ``groups``."""
    return {g: group_hash(g) for g in groups}


# --- the results ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Result:
    """One published set of figures: the command a reader would run to see them, the parameter
    groups they depend on, and ``produce(context) -> {"tables": [...], "figures": [...]}``."""
    name: str
    command: str
    depends: tuple
    produce: object
    quick: bool = True
    about: str = ""
    #: the beam calibration its runs are set to, where it is not the parameters' default
    calibration: str = None
    #: the modules its producer runs (their import closure is the code it measures: a
    #: benchmark's own module by default) and other files it reads (globs)
    code: tuple = ()
    files: tuple = ()

    @property
    def entries(self):
        """The modules whose import closure is the code this result measures."""
        if self.code:
            return self.code
        if self.name.startswith("bench-"):
            from evohw.host.lab.benchmarks.suite import BENCHMARKS
            bench = self.name[len("bench-"):].removesuffix("-quick")
            return (BENCHMARKS[bench][0],)
        raise ValueError(f"result {self.name} names no code it measures")

    def code_digests(self, reader=None):
        """``{path: digest}`` of the code it measures as it is (or as ``reader`` reads it:
        :mod:`evohw.host.lab.results.code`)."""
        from evohw.host.lab.results.code import code_digests
        return code_digests(self.entries, self.files, reader)


class Context:
    """What a producer gets: where it may keep its runs (a folder per commit, so a rerun of
    the same commit resumes and a new commit starts afresh), the jobs and the sweep backend."""

    def __init__(self, work, jobs=1, backend="local", address=None, console=None,
                 force=False):
        self.work, self.jobs, self.backend, self.address = Path(work), jobs, backend, address
        self.console, self.force = console, force

    def folder(self, name):
        """A producer's own folder; emptied under ``--force``, so that a forced result is
        measured again rather than resumed from the runs it kept."""
        path = self.work / name
        if self.force and path.exists():
            shutil.rmtree(path)
        return path



# --- records ----------------------------------------------------------------------------------

def results_dir(root=None):
    """``docs/results/`` of the checkout (``root``: another tree, for tests)."""
    root = Path(root) if root is not None else SOURCE_CHECKOUT
    if root is None:
        raise OSError("evohw results needs a source checkout (its docs/ are what it writes)")
    return Path(root) / "docs" / "results"


def machine():
    """The machine a record was made on: its cores and CPU."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:                                # how busy it was: timings shift with the load
        load = round(os.getloadavg()[0], 1)
    except OSError:
        load = None
    return dict(cores=os.cpu_count(), cpu=cpu, system=platform.system(), load=load)


def start_of_measurement(result=None):
    """What a record says of its measurement, taken as it begins (a long one can outlast a
    commit): the date, the machine and its load, the versions, the commit, and the digests of
    the code ``result`` measures (:meth:`Result.code_digests`)."""
    versions, git = provenance()
    if git:
        git = dict(git, dirty=_code_dirty(git["dirty"]))
    return dict(date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), machine=machine(),
                versions=versions, git=git or {},
                code=result.code_digests() if result is not None else None)


def refuse_a_dirty_tree():
    """ValueError unless the checkout's code is its commit's: a record says which commit it
    was measured at, so it is measured from a clean tree only (the docs may differ: they are
    what ``evohw results`` rewrites)."""
    _, git = provenance()
    if not git:
        raise ValueError("evohw results measures from a git checkout only: a record names the "
                         "commit its figures were measured at")
    if _code_dirty(git["dirty"]):
        raise ValueError("evohw results measures from a clean tree only (tracked files other "
                         "than docs/ and README.md differ from the commit): commit or stash "
                         "them first; --render-only and --check measure nothing and need none")


def _code_dirty(dirty):
    """Whether tracked files other than the docs differ from the commit: the docs are what
    ``evohw results`` itself rewrites, so their changes say nothing of the code measured."""
    import subprocess
    try:
        status = subprocess.run(["git", "-C", str(SOURCE_CHECKOUT), "status", "--porcelain",
                                 "--untracked-files=no", "--", ".", ":(exclude)docs",
                                 ":(exclude)README.md"], capture_output=True, text=True,
                                timeout=30)
    except (OSError, subprocess.SubprocessError):
        return dirty
    return bool(status.stdout.strip()) if status.returncode == 0 else dirty


def write_record(result, produced, wall_s, root=None, started=None):
    """Write ``docs/results/<name>.json`` for one measured result; returns its path.
    ``started``: :func:`start_of_measurement` as the measurement began (default: now)."""
    started = started or start_of_measurement()
    record = dict(name=result.name, command=result.command, about=result.about,
                  date=started["date"], commit=started["git"].get("commit"),
                  dirty=started["git"].get("dirty"), machine=started["machine"],
                  wall_s=round(wall_s, 1),
                  calibration=(result.calibration or default_calibration())
                  if "beam" in result.depends else None,
                  params=params_hashes(result.depends), versions=started["versions"],
                  code=started.get("code"), tables=produced["tables"],
                  figures=produced.get("figures"))
    # sealed as it will be read back: JSON turns a dict's int keys into strings, which sort
    # differently (1, 2, 10 against "1", "10", "2")
    record = json.loads(json.dumps(record))
    record["seal"] = seal(record)
    return write_json_atomic(results_dir(root) / f"{result.name}.json", record)


def seal(record):
    """``{field: digest}`` of a record's fields as the tool wrote them: a field edited by hand
    afterwards no longer matches (:func:`unsealed_fields`)."""
    return {key: hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()[:16]
            for key, value in record.items() if key != "seal"}


def unsealed_fields(record):
    """The fields of ``record`` that differ from its seal (added or removed ones too), sorted;
    all of them for a record without a seal."""
    sealed, now = record.get("seal") or {}, seal(record)
    return sorted(k for k in set(sealed) | set(now) if sealed.get(k) != now.get(k))


def default_calibration():
    from evohw.params.beam import DEFAULT_CALIBRATION
    return DEFAULT_CALIBRATION


def read_record(name, root=None):
    """The record of result ``name``, or None when it has none."""
    path = results_dir(root) / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


def _stale_groups(result, record):
    """The parameter groups whose hash differs from the record's (all of them when the result
    now declares other groups)."""
    now = params_hashes(result.depends)
    recorded = record.get("params", {})
    if set(recorded) != set(now):
        return sorted(set(recorded) ^ set(now) | {g for g in now if recorded.get(g) != now[g]})
    return [g for g in result.depends if recorded[g] != now[g]]


def is_fresh(result, record):
    """Whether ``record`` still stands for this checkout: its parameters and the code it
    measures are as they are now (so ``evohw results`` keeps it, at whatever commit it was
    made, and a rerun of an interrupted ``--full`` skips what it has done)."""
    return record is not None and not staleness(result, record)



def staleness(result, record, reader=None):
    """Why ``record`` no longer stands for the code as it is (``[]``: it does): the parameter
    groups whose values changed since it was measured, and the files of the code it measures
    that changed (``reader``: :class:`evohw.host.lab.results.code.TreeReader`, shared by calls
    that look at one tree)."""
    from evohw.host.lab.results.code import changed_files
    why = []
    groups = _stale_groups(result, record)
    if groups:
        why.append(f"since then its parameters changed ({', '.join(groups)})")
    code = record.get("code")
    if code is None:
        why.append("it was measured on uncommitted changes, so no commit holds the code it "
                   "measured" if record.get("dirty") else
                   "it keeps no digest of the code it measured")
    else:
        changed = changed_files(code, result.code_digests(reader))
        if changed:
            names = ", ".join(changed[:3]) + (f" and {len(changed) - 3} other files"
                                              if len(changed) > 3 else "")
            why.append(f"since then the code it measures changed ({names})")
    return why


#: The results whose figures the FPGA toolchain makes (synthesis, place and route): their
#: captions name its versions, since a release of Yosys or nextpnr moves them.

"""`evohw sweep`: a grid of variants x seeds, one recorded run each, resumable, on local processes
or a dask.distributed cluster.

A sweep is a set of named *variants* (the options of one run, and the *runner* that makes it)
and a list of seeds. Its directory ``OUT`` holds

* ``manifest.json`` - the sweep's configuration (every variant's options and their config
  hash, the seeds), and one entry per session: start and finish times, backend, the versions
  of evohw, Python, numpy, numba (and dask), the git commit and whether the tree was dirty;
* ``results/<variant>/seed-<n>.json`` - one file per finished run (written atomically, only
  when the run finished): the run's summary (generations, evaluations, success,
  best_fitness_ms, wall_s, ...) with its variant, seed and config hash;
* ``runs/<variant>/seed-<n>/`` - the run's own run directory (:mod:`evohw.host.records.record`);
* ``summary.json``, ``summary.md``, ``ecdf-generations.png``, ``ecdf-evaluations.png``,
  ``ecdf-wall.png`` - statistics per variant over the result files (:func:`write_summary`).

The same sweep again in the same ``OUT`` keeps every run whose result file exists, resumes
the stopped ones from their checkpoints and runs the rest; a variant whose options differ from
the ones recorded under its name is refused (its config hash names the difference). Seeds and
variants may be added to an existing sweep.

Runners
-------
A runner is one function, registered by name in :data:`RUNNERS` with :func:`register_runner`
(in :mod:`evohw.host.lab.sweeps.runners`, which the workers import)::

    runner(variant_options: dict, seed: int, run_dir: Path, should_stop) -> dict

It makes (or, when ``run_dir`` holds a stopped run, resumes) one run of ``variant_options`` from
``seed`` in ``run_dir``, calling ``should_stop()`` at its safe points, and returns the run's
result: a JSON-ready dict with at least ``generations``, ``evaluations``, ``success``,
``best_fitness_ms`` and ``wall_s`` (the seconds to its end), or one with ``interrupted: True``
when ``should_stop`` ended it early (nothing is recorded then; the next session calls the runner
again on the same ``run_dir``). It runs in a worker process (a local one or a dask worker), so
it must be a module-level function of a module the workers import (register it at the end of
:mod:`evohw.host.lab.sweeps.runners`). Optionally ``check(options)`` refuses options the runner does not
take (raise ValueError naming the key; it runs before the sweep starts) and ``warm(list of
options)`` prepares a worker (compiles kernels) before its first run. A variant picks its
runner with its ``runner`` field (default ``"evolve"``).
"""

import datetime as _dt
import fcntl
import hashlib
import json
import os
import re
import socket
import time
import tomllib
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from evohw.host.engines.run_options import MAX_RUNS, MAX_SEED
from evohw.host.records.files import provenance, write_json_atomic
from evohw.host.lab.stats import quartiles
from evohw.host.records.interrupts import stop_requests
from evohw.host.records.progress import CountProgress
from evohw.host.records.record import STOP_FILE, check_folder_is_ours
from evohw.host.records.terminal import console as terminal_console
from evohw.host.lab.sweeps.runners import RUNNERS, Runner, local_worker_init, register_runner, run_task

__all__ = ["RUNNERS", "Runner", "register_runner", "Variant", "Sweep", "SweepInterrupted",
           "SweepError", "parse_seeds", "parse_variant", "parse_options", "load_sweep_file",
           "make_sweep", "sweep_from_manifest", "run_sweep", "write_summary", "read_results",
           "BACKENDS", "MANIFEST", "MAX_SEED", "MAX_RUNS"]

MANIFEST = "manifest.json"
LOCK_FILE = "sweep.lock"
_FORMAT = "evohw-sweep 1"
BACKENDS = ("local", "dask")
#: The fields every result has (a result file without them is refused as corrupt).
RESULT_FIELDS = ("variant", "seed", "config_hash", "generations", "evaluations", "success",
                 "best_fitness_ms", "wall_s")
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*\Z")


class SweepInterrupted(Exception):
    """The sweep was stopped (Ctrl-C, SIGTERM, ``should_stop``); its message says how to go
    on."""


class SweepError(Exception):
    """Runs of the sweep failed (their messages are listed); the others are kept."""


# -- describing a sweep ---------------------------------------------------------------------

def _config_hash(runner, options):
    text = json.dumps(dict(runner=runner, options=options), sort_keys=True,
                      separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Variant:
    """One named set of run options and its runner; ``hash`` identifies them."""
    name: str
    runner: str
    options: dict = field(default_factory=dict)

    @property
    def hash(self):
        return _config_hash(self.runner, self.options)

    def to_dict(self):
        return dict(runner=self.runner, options=self.options, config_hash=self.hash)


@dataclass(frozen=True)
class Sweep:
    """Variants (name -> :class:`Variant`) x seeds (sorted, distinct)."""
    variants: dict
    seeds: tuple

    @property
    def runs(self):
        return len(self.variants) * len(self.seeds)

    def to_dict(self):
        return dict(seeds=list(self.seeds),
                    variants={n: v.to_dict() for n, v in self.variants.items()})


def parse_seeds(text):
    """Seeds from ``"1..100"`` (inclusive), ``"1,2,5"``, a mix (``"1..5,9"``), an integer or a
    list of integers: a sorted tuple of distinct seeds in 0..MAX_SEED."""
    if isinstance(text, bool):
        raise ValueError(f"seeds: expected a range FIRST..LAST or a list, got {text!r}")
    if isinstance(text, int):
        parts = [text]
    elif isinstance(text, list):
        parts = text
    elif isinstance(text, str):
        parts = [p.strip() for p in text.split(",")]
    else:
        raise ValueError(f"seeds: expected a range FIRST..LAST or a list, got {text!r}")
    ranges = []
    for part in parts:
        if isinstance(part, int) and not isinstance(part, bool):
            lo = hi = part
        elif isinstance(part, str) and re.fullmatch(r"\d+", part):
            lo = hi = int(part)
        elif isinstance(part, str) and re.fullmatch(r"\d+\.\.\d+", part):
            lo, hi = map(int, part.split(".."))
            if lo > hi:
                raise ValueError(f"seeds {text!r}: the range {part!r} is empty")
        else:
            raise ValueError(f"seeds {text!r}: {part!r} is not a seed or a range FIRST..LAST "
                             f"(e.g. 1..100 or 1,2,5)")
        if lo < 0 or hi > MAX_SEED:
            raise ValueError(f"seeds {text!r}: seeds are integers 0..{MAX_SEED}, got "
                             f"{hi if hi > MAX_SEED else lo}")
        ranges.append((lo, hi))
    if not ranges:
        raise ValueError(f"seeds {text!r}: no seeds")
    count = _count(ranges)                 # before any seed is listed: 1..10**9 is 8 GB
    if count > MAX_RUNS:
        raise ValueError(f"seeds {text!r}: {count:,} seeds; a sweep has at most "
                         f"{MAX_RUNS:,} runs (MAX_RUNS)")
    return tuple(sorted({seed for lo, hi in ranges for seed in range(lo, hi + 1)}))


def _count(ranges):
    """How many distinct integers the inclusive ranges ``(lo, hi)`` cover."""
    total, reach = 0, -1
    for lo, hi in sorted(ranges):
        if hi > reach:
            total += hi - max(lo, reach + 1) + 1
            reach = hi
    return total


def _value(text):
    """An option value written on the command line: an integer, true/false, or a string."""
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    try:
        return int(text)
    except ValueError:
        return text


def parse_options(text, where="options"):
    """``"key=value,key=value"`` -> dict (values: integers, true/false, strings)."""
    options = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise ValueError(f"{where}: {item!r} is not key=value")
        options[key.strip()] = _value(value.strip())
    return options


def parse_variant(text):
    """``"NAME:key=value,..."`` (or ``"NAME"``) -> ``(name, options dict)``."""
    name, _, rest = text.partition(":")
    name = name.strip()
    _check_name(name)
    return name, parse_options(rest, f"variant {name!r}")


def _check_name(name):
    if not _NAME.match(name):
        raise ValueError(f"variant name {name!r}: use letters, digits and _ . + - (it names "
                         f"directories)")


def load_sweep_file(path):
    """A sweep description (TOML or JSON) as a dict ``{seeds, defaults, variants, out}``::

        seeds = "1..10"             # or [1, 2, 5]
        out = "runs/sweep-steps"    # optional: the sweep directory
        [defaults]                  # optional: options of every variant
        target_ms = 20000
        [variants.reducing]
        system = "ch9"
        [variants.step2500]
        step = 2500
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"{path}: cannot read: {exc.strerror}") from None
    try:
        if path.suffix == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"{path}: not valid {'JSON' if path.suffix == '.json' else 'TOML'}: "
                         f"{exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a table of seeds, defaults and variants")
    unknown = sorted(set(data) - {"seeds", "defaults", "variants", "out"})
    if unknown:
        raise ValueError(f"{path}: unknown key {unknown[0]!r} (expected seeds, defaults, "
                         f"variants, out)")
    for key in ("defaults", "variants"):
        if not isinstance(data.get(key, {}), dict):
            raise ValueError(f"{path}: {key} must be a table")
    for name, options in data.get("variants", {}).items():
        if not isinstance(options, dict):
            raise ValueError(f"{path}: variant {name!r} must be a table of options")
    return data


def make_sweep(variants, seeds, defaults=None):
    """A checked :class:`Sweep` from ``{name: options}`` (each may name its ``runner``),
    seeds (anything :func:`parse_seeds` takes) and options common to every variant. A
    ValueError names the variant and the key that is wrong."""
    if not variants:
        raise ValueError("a sweep needs at least one variant")
    made = {}
    for name, options in variants.items():
        _check_name(name)
        options = {**(defaults or {}), **options}
        runner = options.pop("runner", "evolve")
        if runner not in RUNNERS:
            raise ValueError(f"variant {name!r}: key 'runner': unknown runner {runner!r}; "
                             f"expected one of {', '.join(RUNNERS)}")
        if RUNNERS[runner].check is not None:
            try:
                RUNNERS[runner].check(options)
            except ValueError as exc:
                raise ValueError(f"variant {name!r}: {exc}") from None
        made[name] = Variant(name, runner, options)
    sweep = Sweep(made, parse_seeds(seeds))
    if sweep.runs > MAX_RUNS:
        raise ValueError(f"{len(made)} variants x {len(sweep.seeds):,} seeds are "
                         f"{sweep.runs:,} runs; a sweep has at most {MAX_RUNS:,} runs "
                         f"(MAX_RUNS)")
    return sweep


def sweep_from_manifest(out, seeds=None):
    """The sweep recorded in ``OUT/manifest.json``, to go on with it as it was, or with other
    ``seeds`` (e.g. more of them)."""
    manifest = _read_manifest(Path(out))
    if manifest is None:
        raise ValueError(f"{out}: no sweep here ({MANIFEST} missing)")
    config = manifest["config"]
    return make_sweep({n: dict(runner=v["runner"], **v["options"])
                       for n, v in config["variants"].items()},
                      config["seeds"] if seeds is None else seeds)


# -- the manifest and the result files ------------------------------------------------------

def _now():
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _read_json(path, what):
    try:
        return json.loads(Path(path).read_text())
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the {what}: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: corrupt {what} ({exc})") from None


def _read_manifest(out):
    path = out / MANIFEST
    if not path.exists():
        return None
    manifest = _read_json(path, "sweep manifest")
    if not isinstance(manifest, dict) or manifest.get("format") != _FORMAT \
            or not isinstance(manifest.get("config"), dict):
        raise ValueError(f"{path}: not an {_FORMAT!r} manifest")
    return manifest


def _differences(before, variant):
    keys = sorted(k for k in set(before.get("options", {})) | set(variant.options)
                  if before.get("options", {}).get(k) != variant.options.get(k))
    if before.get("runner") != variant.runner:
        keys.insert(0, "runner")
    return ", ".join(f"{k} {before.get('options', {}).get(k, before.get(k))!r} there, "
                     f"{variant.options.get(k, variant.runner if k == 'runner' else None)!r} "
                     f"now" for k in keys)


def _begin(out, sweep, session, check_results):
    """Check ``sweep`` against the sweep recorded in ``out`` (refusing a variant whose options
    changed), then ``check_results()``, then merge the sweep in and record the session; returns
    the manifest."""
    manifest = _read_manifest(out)
    if manifest is None:
        manifest = dict(format=_FORMAT, created=_now(),
                        config=dict(seeds=[], variants={}), sessions=[])
    config = manifest["config"]
    for name, variant in sweep.variants.items():
        before = config["variants"].get(name)
        if before is not None and before.get("config_hash") != variant.hash:
            raise ValueError(
                f"{out} holds a sweep whose variant {name!r} has another configuration "
                f"(config hash {before.get('config_hash')} there, {variant.hash} now: "
                f"{_differences(before, variant)}); use another --out, or another variant "
                f"name")
    check_results()
    config["variants"].update({n: v.to_dict() for n, v in sweep.variants.items()})
    config["seeds"] = sorted(set(config["seeds"]) | set(sweep.seeds))
    manifest["sessions"].append(session)
    manifest.update(started=manifest["sessions"][0]["started"], finished=None,
                    backend=session["backend"], versions=session["versions"],
                    git=session["git"])
    write_json_atomic(out / MANIFEST, manifest)
    return manifest


def result_path(out, variant, seed):
    return Path(out) / "results" / variant / f"seed-{seed}.json"


def run_path(out, variant, seed):
    return Path(out) / "runs" / variant / f"seed-{seed}"


def _load_result(path, name, seed, config_hash):
    result = _read_json(path, "result file")
    if not isinstance(result, dict):
        problem = "not a JSON object"
    else:
        missing = [k for k in RESULT_FIELDS if k not in result]
        problem = (f"no {missing[0]!r}" if missing else
                   f"variant {result['variant']!r}, not {name!r}" if result["variant"] != name
                   else f"seed {result['seed']}, not {seed}" if result["seed"] != seed
                   else f"config hash {result['config_hash']}, not {config_hash}"
                   if result["config_hash"] != config_hash else None)
    if problem:
        raise ValueError(f"{path}: corrupt result file ({problem}); delete it to run seed "
                         f"{seed} of variant {name!r} again")
    return result


def read_results(out):
    """``(manifest, {variant: {seed: result or None}})`` of the sweep in ``out``, every
    result file checked (a corrupt one raises ValueError naming it)."""
    out = Path(out)
    manifest = _read_manifest(out)
    if manifest is None:
        raise ValueError(f"{out}: no sweep here ({MANIFEST} missing)")
    results = {}
    for name, variant in manifest["config"]["variants"].items():
        results[name] = {}
        for seed in manifest["config"]["seeds"]:
            path = result_path(out, name, seed)
            results[name][seed] = (_load_result(path, name, seed, variant["config_hash"])
                                   if path.exists() else None)
    return manifest, results


# -- workers --------------------------------------------------------------------------------

class _LocalPool:
    """Local worker processes (a ProcessPoolExecutor)."""

    name = "local"

    def __init__(self, jobs, warm_items):
        self.jobs = jobs
        self.pool = ProcessPoolExecutor(max_workers=jobs, initializer=local_worker_init,
                                        initargs=(warm_items, os.getpid()))
        self.startup_s = 0.0
        self.workers = jobs

    def submit(self, fn, *args, label=""):
        return self.pool.submit(fn, *args)

    def wait(self, pending, timeout):
        return wait(pending, timeout=timeout, return_when=FIRST_COMPLETED)

    def cancel_unstarted(self, pending):
        return {f for f in pending if f.cancel()}

    def close(self):
        self.pool.shutdown(wait=True, cancel_futures=True)


def _make_pool(backend, jobs, address, warm_items):
    if backend == "local":
        if address is not None:
            raise ValueError("--address joins a dask scheduler: use it with --backend dask")
        return _LocalPool(jobs, warm_items)
    if backend == "dask":
        try:
            from evohw.host.lab.sweeps.dask_backend import DaskPool
        except ImportError as exc:
            raise ValueError(f"--backend dask needs dask.distributed ({exc.name} is not "
                             f"installed): pip install -e '.[cluster]'") from None
        return DaskPool(jobs, address, warm_items)
    raise ValueError(f"unknown backend {backend!r}; expected one of {', '.join(BACKENDS)}")


# -- running a sweep ------------------------------------------------------------------------

def _describe(result):
    if result["success"]:
        return (f"{result['generations']:,} generations, {result['wall_s']:.2f} s")
    return f"not reached ({result['best_fitness_ms']:,} ms after {result['generations']:,})"


def run_sweep(sweep, out, *, backend="local", jobs=None, address=None, console=None,
              should_stop=None, on_result=None):
    """Run every run of ``sweep`` that ``out`` does not hold yet, then write the summary.

    ``backend`` is "local" (``jobs`` worker processes, default: the cores) or "dask" (a
    LocalCluster of ``jobs`` worker processes, or the scheduler at ``address``).
    ``should_stop()`` (as Ctrl-C and SIGTERM do) stops the sweep: runs not started are
    cancelled, running ones stop at their next safe point, and :class:`SweepInterrupted` is
    raised after the finished ones are recorded. ``on_result(result)`` sees each result as it
    is recorded. Returns the summary (:func:`write_summary`)."""
    out = Path(out)
    jobs = jobs or os.cpu_count() or 1
    if jobs < 1:
        raise ValueError("--jobs must be at least 1")
    console = console or terminal_console(stderr=True)
    versions, git = provenance()
    session = dict(started=_now(), finished=None, backend=backend, jobs=jobs, address=address,
                   runs=sweep.runs, versions=versions, git=git)
    # (a sweep killed before its manifest leaves only its lock; evohw experiment writes its
    # settings, experiment.json, before its sweep starts)
    check_folder_is_ours(out, MANIFEST, "a sweep",
                         ignore=(LOCK_FILE, STOP_FILE, "experiment.json"))
    out.mkdir(parents=True, exist_ok=True)
    with _sweep_lock(out, console):
        return _run_locked(sweep, out, session, backend=backend, jobs=jobs, address=address,
                           console=console, should_stop=should_stop, on_result=on_result)


@contextmanager
def _sweep_lock(out, console):
    """Hold ``OUT/sweep.lock`` (an flock) while a sweep runs there: a second ``evohw sweep``
    on the same directory is refused instead of running the same runs twice. The file names
    its holder (PID, host, start time); a lock whose holder is gone (processes it left still
    hold it) is taken over, with a message."""
    f = _take_lock(out / LOCK_FILE, console)
    try:
        yield
    finally:
        f.close()


def _take_lock(path, console):
    """The locked lock file, its holder written in it; ValueError if a live sweep holds it."""
    for _ in range(3):           # (another sweep may take over the same stale lock at once)
        f = open(path, "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().split()
            f.close()
            _take_over(path, holder, console)
            continue
        if os.path.exists(path) and os.stat(path).st_ino == os.fstat(f.fileno()).st_ino:
            f.seek(0)
            f.truncate()
            f.write(" ".join(_this_process()) + "\n")
            f.flush()
            return f
        f.close()                # the file was replaced while we waited for it
    raise ValueError(f"{path}: could not take the sweep lock; try again")


def _this_process(pid=None):
    """``[pid, host, start time]`` of a process (the start time tells a reused PID apart;
    "-" where the system does not say)."""
    pid = os.getpid() if pid is None else pid
    return [str(pid), socket.gethostname(), _start_time(pid) or "-"]


def _start_time(pid):
    try:                         # Linux: field 22 of /proc/PID/stat, after the "(name)"
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None


def _holder_gone(holder):
    """True when the recorded holder of a lock is known to be no longer running."""
    if len(holder) != 3 or not holder[0].isdigit() or holder[1] != socket.gethostname():
        return False             # an older evohw's lock, or a sweep on another host
    pid = int(holder[0])
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:      # a process of another user: alive
        return False
    return holder[2] != "-" and _start_time(pid) not in (None, holder[2])


def _take_over(path, holder, console):
    """Replace a lock file whose holder is gone; ValueError when it is held by a live sweep."""
    if not _holder_gone(holder):
        who = f" (PID {holder[0]} on {holder[1]})" if len(holder) >= 2 else ""
        raise ValueError(f"{path.parent}: another evohw sweep is running in this directory"
                         f"{who}; {path} is locked; wait for it to end or stop it") from None
    console.print(f"{path}: the sweep that held it (PID {holder[0]}) is gone, and processes it "
                  f"left still hold the lock; taking it over (they stop at their run's next "
                  f"safe point)")
    try:
        path.unlink()
    except FileNotFoundError:
        pass


def _run_locked(sweep, out, session, *, backend, jobs, address, console, should_stop,
                on_result):
    todo = []

    def check_results():
        for name, variant in sweep.variants.items():
            for seed in sweep.seeds:
                path = result_path(out, name, seed)
                if path.exists():
                    _load_result(path, name, seed, variant.hash)
                else:
                    todo.append((variant, seed))

    manifest = _begin(out, sweep, session, check_results)
    kept = sweep.runs - len(todo)
    stop_file = (out / STOP_FILE).resolve()
    stop_file.unlink(missing_ok=True)
    errors, stopped, finished = [], False, 0
    t0 = time.perf_counter()
    if todo:
        warm_items = [(v.runner, v.options) for v in sweep.variants.values()]
        with stop_requests() as stop:
            pool = _make_pool(backend, min(jobs, len(todo)), address, warm_items)
            try:
                session.update(workers=pool.workers, startup_s=round(pool.startup_s, 2))
                if hasattr(pool, "cluster_s"):
                    session["cluster_s"] = round(pool.cluster_s, 2)
                progress = CountProgress(console, f"sweep {out.name}", sweep.runs, kept)
                with progress:
                    futures = {pool.submit(run_task, v.runner, v.options, seed,
                                           str(run_path(out, v.name, seed).resolve()),
                                           str(stop_file), label=f"{v.name}-s{seed}"):
                               (v, seed) for v, seed in todo}
                    pending = set(futures)
                    while pending:
                        done, pending = pool.wait(pending, 0.2)
                        if not stopped and (stop.is_set() or
                                            should_stop is not None and should_stop()):
                            stopped = True
                            stop_file.touch()     # running runs stop at their next safe point
                            pending -= pool.cancel_unstarted(pending)   # the others never start
                        for future in done:
                            if future.cancelled():
                                continue
                            variant, seed = futures[future]
                            try:
                                result = future.result()
                            except Exception as exc:          # noqa: BLE001 - reported below
                                errors.append(f"{variant.name} seed {seed}: "
                                              f"{type(exc).__name__}: {exc}")
                                progress.advance(f"{variant.name} seed {seed}: failed",
                                                 count=False)
                                continue
                            if result.get("interrupted"):
                                continue
                            result = _record(out, variant, seed, result)
                            finished += 1
                            progress.advance(f"{variant.name} seed {seed}: "
                                             f"{_describe(result)}")
                            if on_result is not None:
                                on_result(result)
            finally:
                pool.close()
                stop_file.unlink(missing_ok=True)
    session.update(finished=_now(), wall_s=round(time.perf_counter() - t0, 2),
                   runs_finished=finished, runs_kept=kept, interrupted=stopped,
                   failed=len(errors))
    manifest["finished"] = session["finished"]
    write_json_atomic(out / MANIFEST, manifest)
    left = len(todo) - finished
    if stopped and left:
        again = f"evohw sweep --out {out}" + (f" --backend {backend}" if backend != "local"
                                              else "") \
            + (f" --address {address}" if address else "")
        raise SweepInterrupted(
            f"interrupted: {kept + finished} of {sweep.runs} runs finished and kept, the "
            f"stopped ones checkpointed; continue with: {again}")
    if errors:
        raise SweepError(f"{len(errors)} of {sweep.runs} runs failed (the others are kept; the "
                         f"same command runs the failed ones again):\n  " + "\n  ".join(errors))
    return write_summary(out)


def _record(out, variant, seed, result):
    """Write a finished run's result file (atomically); returns what was written."""
    result = dict(variant=variant.name, seed=seed, runner=variant.runner,
                  config_hash=variant.hash, **{k: v for k, v in result.items()
                                               if k not in ("variant", "seed", "runner")})
    result["run_dir"] = str(run_path(".", variant.name, seed))
    write_json_atomic(result_path(out, variant.name, seed), result)
    return result


# -- the summary ----------------------------------------------------------------------------

def _variant_summary(variant, seeds):
    runs = [r for r in seeds.values() if r is not None]
    done = [r for r in runs if r["success"]]
    return dict(runner=variant["runner"], options=variant["options"],
                config_hash=variant["config_hash"], planned=len(seeds), runs=len(runs),
                missing=sorted(s for s, r in seeds.items() if r is None),
                successes=len(done),
                success_rate=len(done) / len(runs) if runs else None,
                generations_q1_median_q3=quartiles(sorted(r["generations"] for r in done)),
                evaluations_q1_median_q3=quartiles(sorted(r["evaluations"] for r in done)),
                wall_s_q1_median_q3=quartiles(sorted(r["wall_s"] for r in done)),
                best_fitness_ms_q1_median_q3=quartiles(sorted(r["best_fitness_ms"]
                                                              for r in runs)))


def _markdown(out, variants):
    def fmt(triple, spec):
        return " / ".join("-" if v is None else format(v, spec) for v in triple)

    lines = [f"# Sweep {out.name}", "",
             "| variant | runs | success | generations to success (q1 / median / q3) | "
             "evaluations to success | wall s to success | options |",
             "|---|---|---|---|---|---|---|"]
    for name, s in variants.items():
        options = ", ".join(f"{k}={v if isinstance(v, str) else json.dumps(v)}"
                            for k, v in s["options"].items()) or "-"
        if s["runner"] != "evolve":
            options = f"runner={s['runner']}, {options}"
        runs = f"{s['runs']}" + (f" of {s['planned']}" if s["missing"] else "")
        lines.append(f"| {name} | {runs} | {s['successes']}/{s['runs']} | "
                     f"{fmt(s['generations_q1_median_q3'], ',.0f')} | "
                     f"{fmt(s['evaluations_q1_median_q3'], ',.0f')} | "
                     f"{fmt(s['wall_s_q1_median_q3'], '.2f')} | {options} |")
    return "\n".join(lines) + "\n"


def write_summary(out):
    """Statistics per variant over the result files of ``out``: ``summary.json``,
    ``summary.md`` and the ECDF plots (``ecdf-generations.png``, ``ecdf-evaluations.png``,
    ``ecdf-wall.png``: the fraction of runs succeeded vs generations, vs evaluations - the
    measure that compares a (1+1) GA with a population GA - and vs wall seconds). Returns the
    summary."""
    from evohw.host.plots.ecdf import plot_ecdf
    out = Path(out)
    manifest, results = read_results(out)
    variants = {name: _variant_summary(manifest["config"]["variants"][name], seeds)
                for name, seeds in results.items()}
    summary = dict(sweep=str(out), seeds=manifest["config"]["seeds"], variants=variants,
                   runs={name: [r for r in seeds.values() if r is not None]
                         for name, seeds in results.items()})
    write_json_atomic(out / "summary.json", summary)
    (out / "summary.md").write_text(_markdown(out, variants))
    for key, filename, xlabel in (("generations", "ecdf-generations.png", "generations"),
                                  ("evaluations", "ecdf-evaluations.png", "evaluations"),
                                  ("wall_s", "ecdf-wall.png", "wall time (s)")):
        series = {name: ([r[key] for r in runs if r["success"]], len(runs))
                  for name, runs in summary["runs"].items()}
        plot_ecdf(out / filename, series, xlabel=xlabel,
                  title=f"sweep {out.name}: runs succeeded vs {xlabel}")
    return summary

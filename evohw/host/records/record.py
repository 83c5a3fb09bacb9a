"""Run records: every evolution writes a directory a user can replay, resume and compare.

A run directory holds

* ``config.json`` - what was asked for (the full configuration, the seed), the tool versions and
  the git commit it ran from;
* ``log.bin`` - the per-generation log, appended in checksummed, compressed chunks as the run
  goes (a column file, :mod:`evohw.host.records.columns`; ``evohw plot --csv`` exports it); a
  crash loses at most the entries of the last half second;
* ``summary.json`` - written once at the end;
* ``replay.bin`` - the final run state by state, when it was replayed (a column file too);
* ``checkpoint.json`` - for engines that can resume: their state, with a checksum
  (:func:`write_checkpoint`, :func:`read_checkpoint`);
* any other artefacts (final chromosome, plots, traces) via :meth:`RunRecord.path`.

The directory is held as an absolute path: it is handed to simulator processes that run
elsewhere (the cocotb simulator runs in its build directory).
"""

import datetime as _dt
import hashlib
import json
import os
import time
from pathlib import Path

from evohw.host.records.columns import (
    ColumnFileError,
    ColumnRows,
    append_chunk,
    columns_to_entries,
    concat_columns,
    entries_to_columns,
    read_columns,
)
from evohw.host.records.files import provenance, write_json_atomic

__all__ = ["RunRecord", "RunFileError", "CheckpointError", "DEFAULT_RUNS_DIR",
           "write_checkpoint", "read_checkpoint", "read_replay", "LOG", "REPLAY", "STOP_FILE",
           "WAVES", "EVOLUTION_FIELDS", "check_new_run_dir", "check_folder_is_ours",
           "check_export_target"]

#: The log and the replay of a run directory (column files); older runs wrote JSON lines
#: (``log.jsonl``, ``replay.jsonl``), which are still read.
LOG, REPLAY = "log.bin", "replay.bin"
#: A file the parent creates to ask a run in a simulator process to stop after its generation.
STOP_FILE = "stop.request"
#: The waveform file of ``evohw evolve --waves`` (rtl, verilator engines).
WAVES = "waves.vcd"
#: Entries are buffered and written as one chunk at most this often (seconds), or when this
#: many are waiting.
_FLUSH_S, _FLUSH_ENTRIES = 0.5, 4096
#: Log fields that are booleans (a column file stores them as integers).
_BOOLS = ("accepted",)

DEFAULT_RUNS_DIR = Path("runs")


_CHECKPOINT = "checkpoint.json"
_CHECKPOINT_FORMAT = "evohw-checkpoint 1"


class RunFileError(ValueError):
    """A run file is missing, truncated or corrupt (the message names the file and line)."""


class CheckpointError(RunFileError):
    """A checkpoint is missing, truncated, corrupt or does not fit its run."""


def _read_json(path):
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise RunFileError(f"{path}: cannot read: {exc.strerror}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise RunFileError(f"{path}: corrupt JSON at line {exc.lineno}: {exc.msg}") from None


class RunRecord:
    """One run directory. Create with :meth:`create`, reopen with :meth:`open`."""

    def __init__(self, directory, config):
        self.dir = Path(directory).resolve()
        self.config = config
        self._pending = []                  # log entries not yet written
        self._flushed = 0.0                 # when the last chunk was written

    @classmethod
    def create(cls, kind, config, *, seed, out=None, root=DEFAULT_RUNS_DIR):
        """Make a new run directory and write ``config.json``.

        ``out`` names the directory exactly (it must not hold a run already); otherwise
        ``root/<kind>-<UTC time>-s<seed>`` is used.
        """
        if out is None:
            stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S%f")
            out = Path(root) / f"{kind}-{stamp}-s{seed}"
        out = Path(out)
        check_new_run_dir(out)
        out.mkdir(parents=True, exist_ok=True)
        versions, git = provenance()
        full = dict(kind=kind, seed=seed, config=config, versions=versions, git=git,
                    created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
        record = cls(out, full)
        record.write_json("config.json", full)
        return record

    @classmethod
    def open(cls, directory):
        directory = Path(directory)
        config = _read_json(directory / "config.json")
        if not isinstance(config, dict) or "kind" not in config or "config" not in config:
            raise RunFileError(f"{directory / 'config.json'}: not a run configuration")
        return cls(directory, config)

    def path(self, name):
        return self.dir / name

    @property
    def checkpoint_path(self):
        return self.path(_CHECKPOINT)

    def write_json(self, name, obj):
        """Write a JSON file of the run atomically (a crash leaves the old file or the new)."""
        return write_json_atomic(self.path(name), obj)

    # -- the log ---------------------------------------------------------------------------

    def log(self, entry):
        """Append one entry (a dict of numbers, None, booleans or lists of numbers) to the log.
        Entries are written in chunks, at most every half second: :meth:`flush_log` (and
        :meth:`finish`) write what is waiting."""
        self.log_many([entry])

    def log_many(self, entries):
        """Append entries (dicts with the same keys) to the log."""
        self._pending.extend(entries)
        if len(self._pending) >= _FLUSH_ENTRIES or time.monotonic() - self._flushed > _FLUSH_S:
            self.flush_log()

    def log_columns(self, columns, none0=()):
        """Append entries given as columns (name -> array, the engines' batches) in one
        chunk."""
        self.flush_log()
        if len(next(iter(columns.values()))):
            append_chunk(self.path(LOG), columns, none0)

    def flush_log(self):
        """Write the entries waiting, as one chunk."""
        pending, self._pending = self._pending, []
        self._flushed = time.monotonic()
        if pending:
            columns, none0 = entries_to_columns(pending)
            append_chunk(self.path(LOG), columns, none0)

    def append_jsonl(self, name, rows):
        """Append rows (dicts) to a JSON-lines file of the run (a stream a viewer follows)."""
        with open(self.path(name), "a") as f:
            f.write("".join(json.dumps(r, separators=(",", ":")) + "\n" for r in rows))

    def _read(self, name, legacy, strict):
        """``(columns, none0)`` of a column file of the run, or of its JSON-lines forerunner."""
        path = self.path(name)
        if not path.exists():
            old = self.path(legacy)
            if not old.exists():
                return {}, []
            return entries_to_columns(_read_jsonl(old)) if old.stat().st_size else ({}, [])
        try:
            chunks, _, problem = read_columns(path)
        except (ColumnFileError, OSError) as exc:
            raise RunFileError(str(exc)) from None
        if problem and strict:
            raise RunFileError(f"{problem} (half-written: the run may still be going, or it "
                               f"was killed)")
        return concat_columns(chunks)

    def read_log(self, strict=True):
        """All log entries, as dicts (the whole log; :meth:`read_log_columns` is faster).
        A chunk cut short or corrupt raises :class:`RunFileError` (``strict``) or ends the
        log there."""
        self.flush_log()
        columns, none0 = self._read(LOG, "log.jsonl", strict)
        if not columns:
            return []
        return columns_to_entries(columns, none0, bools=_BOOLS)

    def read_log_columns(self, strict=True):
        """The log as columns: ``{field: numpy array}``, one element per entry (the plots, the
        viewer and the tests read it this way). A missing value (generation 0's ``rate``)
        is 0; a list value (ch.8's four rates) makes a 2-d column."""
        self.flush_log()
        columns, _ = self._read(LOG, "log.jsonl", strict)
        return {k: (v.astype(bool) if k in _BOOLS else v) for k, v in columns.items()}

    def last_log_entry(self):
        """The last log entry (a dict), or None for an empty log."""
        self.flush_log()
        columns, none0 = self._read(LOG, "log.jsonl", strict=False)
        if not columns or not len(next(iter(columns.values()))):
            return None
        return columns_to_entries({k: v[-1:] for k, v in columns.items()}, none0,
                                  bools=_BOOLS)[0]

    def truncate_log(self, n_entries):
        """Keep only the first ``n_entries`` log entries (used when resuming from a
        checkpoint); the file is replaced at once, never left half-written."""
        self.flush_log()
        columns, none0 = self._read(LOG, "log.jsonl", strict=False)
        have = len(next(iter(columns.values()))) if columns else 0
        if n_entries > have:
            raise RunFileError(f"{self.path(LOG)}: has {have} entries, cannot keep "
                               f"{n_entries}")
        tmp = self.path(LOG + ".tmp")
        tmp.unlink(missing_ok=True)
        if n_entries:
            append_chunk(tmp, {k: v[:n_entries] for k, v in columns.items()}, none0)
        else:
            tmp.write_bytes(b"")
        os.replace(tmp, self.path(LOG))
        self.path("log.jsonl").unlink(missing_ok=True)

    # -- the replay ----------------------------------------------------------------------

    def write_replay(self, rows):
        """Write the replay (rows: dicts of integers, one per state; their columns as they
        are when the rows are :class:`ColumnRows`), replacing any."""
        tmp = self.path(REPLAY + ".tmp")
        tmp.unlink(missing_ok=True)
        columns, none0 = (rows.columns, []) if isinstance(rows, ColumnRows) \
            else entries_to_columns(rows)
        append_chunk(tmp, columns, none0)
        os.replace(tmp, self.path(REPLAY))

    def finish(self, summary):
        self.flush_log()
        return self.write_json("summary.json", summary)

    def summary(self, fields=None):
        """The run's summary (a dict). One that is not a JSON object, or lacks one of
        ``fields`` (name -> type) or has another type there, is refused like a corrupt one:
        :class:`RunFileError` naming the file and what is wrong."""
        path = self.path("summary.json")
        data = _read_json(path)
        problem = _shape_problem(data, fields or {})
        if problem:
            raise RunFileError(f"{path}: not a run summary ({problem})")
        return data


def _listing(names, most=6):
    """Some names, and how many more there are."""
    shown = ", ".join(names[:most])
    return shown + (f" and {len(names) - most} more" if len(names) > most else "")


def check_new_run_dir(out):
    """Refuse ``out`` as a new run directory unless it is absent or an empty folder: a run
    writes ``summary.json``, ``log.bin``, ``best.chrom``... there, and must never overwrite or
    append to a user's files of those names (FileExistsError names what is there)."""
    out = Path(out)
    if (out / "config.json").exists():
        raise FileExistsError(f"{out} already holds a run (config.json); choose another --out")
    check_folder_is_ours(out, None, "a run")


def check_folder_is_ours(out, marker, what, ignore=()):
    """Refuse ``out`` (FileExistsError, naming its files) unless it is absent, empty (but for
    the names in ``ignore``) or holds ``marker`` (the file that says it is ``what``, e.g. a
    sweep's manifest): a command writes into a folder it made, never among a user's files."""
    out = Path(out)
    if not os.path.lexists(out):
        return
    if not out.is_dir():
        raise FileExistsError(f"{out}: exists and is not a folder; choose another --out")
    if marker is not None and (out / marker).exists():
        return
    found = sorted(p.name for p in out.iterdir() if p.name not in ignore)
    if found:
        raise FileExistsError(f"{out}: a folder that is not {what} and not empty (it holds "
                              f"{_listing(found)}); {what} is written into a new or empty "
                              f"folder only, so that none of these files is overwritten; "
                              f"choose another --out")


def check_export_target(run_dir, target, option):
    """Refuse an export (``evohw plot --csv FILE``, ``evohw view --html FILE``...) to a file
    that exists inside the run directory it exports (directly, or through a symbolic link):
    an export never replaces a run's own records. A new file there is allowed."""
    if target is None or str(target) == "-" or not os.path.lexists(target):
        return
    run = os.path.realpath(run_dir)
    if os.path.commonpath([run, os.path.realpath(target)]) == run:
        raise ValueError(f"{option} {target}: that is a file of the run directory {run_dir}, "
                         f"which an export does not overwrite; choose another file")


#: The fields every summary of an evolution (evohw evolve, evohw board) has, with their types.
EVOLUTION_FIELDS = {"generations": int, "best_fitness_ms": int, "success": bool}


_TYPE_NAMES = {int: "an integer", bool: "true or false", str: "a string", dict: "an object",
               list: "a list", float: "a number"}


def _shape_problem(data, fields):
    """What makes ``data`` not a JSON object with ``fields`` (name -> type), or None."""
    if not isinstance(data, dict):
        found = "null" if data is None else _TYPE_NAMES.get(type(data), type(data).__name__)
        return f"a JSON object expected, found {found}"
    for name, kind in fields.items():
        if name not in data:
            return f"no {name!r}"
        value = data[name]
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            return f"{name!r} is {_short(json.dumps(value))}, not {_TYPE_NAMES.get(kind, kind)}"
    return None


def _short(text, most=80):
    """``text``, cut to ``most`` characters (a message never echoes a huge value)."""
    return text if len(text) <= most else f"{text[:most]}... ({len(text):,} characters)"


def _digest(state):
    return hashlib.sha256(json.dumps(state, sort_keys=True).encode()).hexdigest()


def write_checkpoint(record, state):
    """Write an engine's state (JSON-ready) atomically, with a checksum of its content."""
    record.write_json(_CHECKPOINT, dict(format=_CHECKPOINT_FORMAT, sha256=_digest(state),
                                        state=state))


def read_checkpoint(record):
    """The checked state of a run's checkpoint; :class:`CheckpointError` names what is wrong."""
    path = record.checkpoint_path
    try:
        text = path.read_text()
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc.strerror}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CheckpointError(f"{path}: truncated or corrupt (JSON error at line {exc.lineno}: "
                              f"{exc.msg}); nothing was changed") from None
    if not isinstance(data, dict) or data.get("format") != _CHECKPOINT_FORMAT \
            or not isinstance(data.get("state"), dict):
        raise CheckpointError(f"{path}: not an {_CHECKPOINT_FORMAT!r} file; nothing was changed")
    if _digest(data["state"]) != data.get("sha256"):
        raise CheckpointError(f"{path}: checksum mismatch, the file is corrupt; nothing was "
                              f"changed")
    return data["state"]


def _read_jsonl(path):
    """The objects of a JSON-lines file; RunFileError names the line of a bad one."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise RunFileError(f"{path}: cannot read: {exc.strerror}") from None
    if text and not text.endswith("\n"):
        raise RunFileError(f"{path}: line {text.count(chr(10)) + 1} is truncated (no newline)")
    rows = []
    for lineno, line in enumerate(text.splitlines(), 1):
        try:
            row = json.loads(line)
        except json.JSONDecodeError as exc:
            raise RunFileError(f"{path}: line {lineno} is corrupt: {exc.msg}") from None
        if not isinstance(row, dict):
            raise RunFileError(f"{path}: line {lineno} is not a JSON object")
        rows.append(row)
    return rows


def read_replay(record, columns=False):
    """The rows of a run's replay: a list of dicts, one per state, in order (docs/systems.md,
    Run records: ``ms, x, v, b, ball, speed, beam, motor, done``), or None when the run has no
    replay; with ``columns``, a dict of numpy arrays instead. Every reader of a replay goes
    through this function.

    Raises :class:`RunFileError` naming the file when it is cut short or corrupt.
    """
    if not record.path(REPLAY).exists() and not record.path("replay.jsonl").exists():
        return None
    data, none0 = record._read(REPLAY, "replay.jsonl", strict=True)
    if columns:
        return data
    return columns_to_entries(data, none0) if data else []

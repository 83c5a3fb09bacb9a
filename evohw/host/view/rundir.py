"""What a directory given to ``evohw view`` holds: which kind of run, its record, its sub-runs.

Kinds (from ``config.json``'s ``kind``, docs/systems.md and docs/lookup-tables.md):

* ``system`` - one evolution of a thesis system: ``evolve``, an experiment's ``experiment``
  runs and ``board`` runs (any kind whose configuration holds the system under
  ``config["spec"]``);
* ``lut`` - one lookup-table run (``lut-beam``, ``lut-pendulum``);
* ``set`` - a lookup-table run set (``lut-beam-set``, ``lut-pendulum-set``) with its runs in
  ``s<seed>/``;
* ``experiment`` - an ``evohw experiment`` (or ``evohw sweep``) directory (no ``config.json``;
  ``summary.json`` and the runs in ``runs/<variant>/seed-<n>/``).

Anything else is refused with a message that names the directory and what is missing.
"""

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from evohw.host.records.record import RunFileError, RunRecord

__all__ = ["RunDir", "open_run_dir", "SYSTEM_KINDS", "LUT_KINDS", "SET_KINDS"]

#: config kinds of one evolution of a system (their config holds the spec)
SYSTEM_KINDS = ("evolve", "experiment", "board")
#: config kind -> plant, of one lookup-table run and of a run set
LUT_KINDS = {"lut-beam": "beam", "lut-pendulum": "pendulum"}
SET_KINDS = {"lut-beam-set": "beam", "lut-pendulum-set": "pendulum"}

_SEED_DIR = re.compile(r"^s(-?\d+)$")
_EXPERIMENT_RUN = re.compile(r"^seed-(-?\d+)$")


@dataclass
class RunDir:
    """One directory as the viewer sees it.

    Members
    -------
    path : Path
        Absolute.
    kind : "system", "lut", "set" or "experiment"
    record : RunRecord or None
        None for an experiment directory (it has no ``config.json``).
    plant : "beam", "pendulum"
    children : list of (label, Path)
        The runs of a set or an experiment, in order; empty otherwise.
    """

    path: Path
    kind: str
    record: RunRecord | None
    plant: str
    children: list = field(default_factory=list)

    @property
    def config_kind(self):
        return None if self.record is None else self.record.config.get("kind")

    def summary(self):
        """The run's ``summary.json`` (the experiment's for an experiment), or None while the
        run is still going; a corrupt one raises :class:`RunFileError`."""
        path = self.path / "summary.json"
        if not path.exists():
            return None
        if self.record is not None:
            return self.record.summary()
        return _experiment_summary(self.path)


def _experiment_summary(path):
    file = path / "summary.json"
    try:
        summary = json.loads(file.read_text())
    except OSError as exc:
        raise RunFileError(f"{file}: cannot read: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise RunFileError(f"{file}: corrupt JSON at line {exc.lineno}: {exc.msg}") from None
    if not isinstance(summary, dict) or "experiment" not in summary:
        raise RunFileError(f"{path / 'summary.json'}: not an experiment summary (no "
                           f"'experiment' field)")
    return summary


def _set_children(path):
    found = []
    for child in path.iterdir():
        m = _SEED_DIR.match(child.name)
        if m and (child / "config.json").exists():
            found.append((int(m.group(1)), f"seed {m.group(1)}", child))
    return [(label, child) for _, label, child in sorted(found)]


def _experiment_children(path):
    # An experiment is a sweep: its runs are in runs/<variant>/seed-<n>/ (experiments recorded
    # before 2026-12-18 kept them in <variant>/seed-<n>/).
    base = path / "runs" if (path / "runs").is_dir() else path
    found = []
    for variant in sorted(p for p in base.iterdir() if p.is_dir()):
        for child in variant.iterdir():
            m = _EXPERIMENT_RUN.match(child.name)
            if m and (child / "config.json").exists():
                found.append((variant.name, int(m.group(1)), child))
    return [(f"{v} seed {s}", child) for v, s, child in sorted(found)]


def open_run_dir(path):
    """The :class:`RunDir` of ``path``; :class:`RunFileError` (a ValueError) naming the
    directory and the problem when it is not one the viewer can show."""
    path = Path(path).resolve()
    if not path.exists():
        raise RunFileError(f"{path}: no such directory")
    if not path.is_dir():
        raise RunFileError(f"{path}: is a file, not a run directory")
    if not (path / "config.json").exists():
        children = _experiment_children(path)
        if (path / "summary.json").exists():
            _experiment_summary(path)        # refuses a summary that is not an experiment's
        elif not children:
            raise RunFileError(f"{path}: not a run directory (no config.json, and no "
                               f"experiment summary.json or <variant>/seed-<n>/ runs)")
        return RunDir(path, "experiment", None, "beam", children)
    record = RunRecord.open(path)
    kind = record.config.get("kind")
    if kind in SYSTEM_KINDS:
        spec = record.config["config"].get("spec") if isinstance(record.config["config"],
                                                                 dict) else None
        if not isinstance(spec, dict):
            raise RunFileError(f"{path / 'config.json'}: a {kind!r} run without its system "
                               f"(config.spec)")
        return RunDir(path, "system", record, "beam")
    if kind in LUT_KINDS:
        return RunDir(path, "lut", record, LUT_KINDS[kind])
    if kind in SET_KINDS:
        return RunDir(path, "set", record, SET_KINDS[kind], _set_children(path))
    known = ", ".join((*SYSTEM_KINDS, *LUT_KINDS, *SET_KINDS))
    raise RunFileError(f"{path / 'config.json'}: kind {kind!r} is not one evohw view shows "
                       f"({known})")

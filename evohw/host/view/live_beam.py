"""The live beam states of a run on a board: ``live_beam.jsonl`` in the run directory.

The contract (docs/viewer.md, Live beam states), for a host program that receives beam-state
packets while a run goes:

* one JSON object per line, appended as the states arrive, each line written whole and ended by
  a newline (the reader takes only complete lines, so a line being written is read next time);
* the fields of a replay row (docs/systems.md, Run records): ``ms, x, v, b, ball, speed, beam,
  motor, done``, all integers; further fields are allowed and ignored;
* an evaluation's states come in order of ``ms``; a row whose ``ms`` is not above the row
  before starts a new evaluation (the page then starts a new trace).

:class:`LiveBeamWriter` writes the file that way; :class:`LiveBeamReader` follows it.
"""

import json
from pathlib import Path

from evohw.host.view.motion import REPLAY_FIELDS

__all__ = ["LIVE_BEAM", "LiveBeamWriter", "LiveBeamReader", "MAX_ROWS"]

LIVE_BEAM = "live_beam.jsonl"
#: The most states of one evaluation the reader keeps (one 300 s evaluation).
MAX_ROWS = 300_001


class LiveBeamWriter:
    """Appends beam states to ``run_dir/live_beam.jsonl``, flushed after every :meth:`write`.

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, run_dir):
        self.path = Path(run_dir) / LIVE_BEAM
        self._file = open(self.path, "a")

    def write(self, rows):
        """Append rows (dicts with at least the replay fields, integer values)."""
        lines = []
        for row in rows:
            missing = [f for f in REPLAY_FIELDS if f not in row]
            if missing:
                raise ValueError(f"{self.path}: a beam state needs {', '.join(missing)}")
            lines.append(json.dumps({f: int(row[f]) for f in REPLAY_FIELDS},
                                    separators=(",", ":")) + "\n")
        self._file.write("".join(lines))
        self._file.flush()

    def close(self):
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class LiveBeamReader:
    """Follows a ``live_beam.jsonl``: :meth:`read_new` returns the rows of the lines completed
    since the last call.

    Members
    -------
    rows : list of tuple
        The current evaluation's states (values in :data:`REPLAY_FIELDS` order), at most
        :data:`MAX_ROWS` (the latest).
    line : int
        Complete lines read so far.
    """

    def __init__(self, path):
        self.path = path
        self.rows, self.line, self._offset, self._partial = [], 0, 0, b""

    def read_new(self):
        """``(new rows, restarted, problems)``: the rows read now; ``restarted`` when they begin a
        new evaluation (``rows`` then holds only it); ``problems``: messages naming the file and
        line of each line that is not a beam state (such lines are skipped)."""
        try:
            with open(self.path, "rb") as f:
                f.seek(0, 2)
                if f.tell() < self._offset:       # the file was replaced: start again
                    self.rows, self.line, self._offset, self._partial = [], 0, 0, b""
                f.seek(self._offset)
                chunk = f.read()
        except FileNotFoundError:
            return [], False, []
        self._offset += len(chunk)
        lines = (self._partial + chunk).split(b"\n")
        self._partial = lines.pop()                # not yet ended by a newline
        new, restarted, problems = [], False, []
        for raw in lines:
            self.line += 1
            row = self._parse(raw, problems)
            if row is None:
                continue
            last = new[-1] if new else (self.rows[-1] if self.rows else None)
            if last is not None and row[0] <= last[0]:
                new, restarted = [], True
            new.append(row)
        if restarted:
            self.rows = []
        self.rows.extend(new)
        del self.rows[:-MAX_ROWS]
        return new, restarted, problems

    def _parse(self, raw, problems):
        try:
            obj = json.loads(raw)
        except ValueError as exc:
            problems.append(f"{self.path}: line {self.line} is not JSON ({exc}); skipped")
            return None
        if not isinstance(obj, dict) or any(type(obj.get(f)) is not int for f in REPLAY_FIELDS):
            problems.append(f"{self.path}: line {self.line} is not a beam state (integer "
                            f"fields {', '.join(REPLAY_FIELDS)}); skipped")
            return None
        return tuple(obj[f] for f in REPLAY_FIELDS)

"""Verilog export: the one place where Amaranth designs become Verilog files."""

import hashlib
from pathlib import Path

from amaranth.back import verilog
from amaranth.hdl import Fragment

from evohw.params.paths import BUILD_DIR

__all__ = ["TIMESCALE", "BUILD_DIR", "write_verilog"]

#: The `timescale line written at the top of every generated file (and given to the simulators).
TIMESCALE = ("1ns", "1ps")


def write_verilog(component, name, path, *, made_from=None):
    """Convert ``component`` to Verilog as module ``name`` and write it to ``path``.

    The file is rewritten only when its text changes, so simulators rebuild only when the design
    does. ``made_from`` is a digest of everything the text depends on
    (:meth:`evohw.hdl.designs.Design.source_digest`): a file written from the same digest, and
    not changed since, is kept without converting again. Converting a system takes Amaranth 1.5
    to 7 s, and every simulator run, cocotb bench and board simulation starts by asking for its
    Verilog. Returns the path.
    """
    if not name.isidentifier() or name.upper() == "TOP":
        raise ValueError(f"module name must be a Verilog identifier other than TOP, not {name!r}")
    path = Path(path)
    stamp = path.with_name(path.name + ".made-from")
    if made_from is not None and path.exists() and stamp.exists() \
            and stamp.read_text() == _stamp(name, made_from, path.read_bytes()):
        # Elaborated all the same (a twentieth of the conversion's time): the design still has to
        # build, and Amaranth warns of a component that never was.
        Fragment.get(component, None)
        return path
    text = verilog.convert(component, name=name, emit_src=False)
    text = f"`timescale {TIMESCALE[0]}/{TIMESCALE[1]}\n" + text
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    if made_from is not None:
        stamp.write_text(_stamp(name, made_from, text.encode()))
    elif stamp.exists():
        stamp.unlink()
    return path


def _stamp(name, made_from, data):
    """What a kept file's stamp says: its module name, what it was made from and its own digest
    (a file edited by hand is converted again)."""
    return f"{name} {made_from} {hashlib.sha256(data).hexdigest()}\n"

"""Verilog export: the one place where Amaranth designs become Verilog files."""

from pathlib import Path

from amaranth.back import verilog

from evohw.params.paths import BUILD_DIR

__all__ = ["TIMESCALE", "BUILD_DIR", "write_verilog"]

#: The `timescale line written at the top of every generated file (and given to the simulators).
TIMESCALE = ("1ns", "1ps")


def write_verilog(component, name, path):
    """Convert ``component`` to Verilog as module ``name`` and write it to ``path``.

    The file is rewritten only when its text changes, so simulators rebuild only when the design
    does. Returns the path.
    """
    if not name.isidentifier() or name.upper() == "TOP":
        raise ValueError(f"module name must be a Verilog identifier other than TOP, not {name!r}")
    text = verilog.convert(component, name=name, emit_src=False)
    text = f"`timescale {TIMESCALE[0]}/{TIMESCALE[1]}\n" + text
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    return path

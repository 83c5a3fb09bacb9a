"""The `evohw` command line: free-roll table, JSON, plot, and clear errors."""

import json
import subprocess
import sys

import pytest

from evohw.host.cli import main
from evohw.params.thesis import TABLE_9_3


def test_freeroll_json_reproduces_table_9_3_within_15_ms(capsys):
    assert main(["freeroll", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0] == {"ms": 0, "ball": 0, "speed": 1, "beam": 9}
    assert all(set(r) == {"ms", "ball", "speed", "beam"} for r in rows)
    assert all(isinstance(v, int) for r in rows for v in r.values())
    ours = {(r["ball"], r["speed"], r["beam"]): r["ms"] for r in rows}
    residuals = [ours[(b, s, m)] - ms for b, s, m, ms in TABLE_9_3]
    assert max(map(abs, residuals)) <= 15


def test_freeroll_table_prints_every_row(capsys):
    assert main(["freeroll"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split() == ["ball", "speed", "beam", "ms", "thesis", "diff"]
    assert len(lines) == 1 + len(TABLE_9_3)


def test_freeroll_plot_writes_a_png(tmp_path, capsys):
    out = tmp_path / "roll.png"
    assert main(["freeroll", "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv,needle", [
    (["freeroll", "--bogus"], "unrecognized arguments: --bogus"),
    (["freeroll", "--engine", "fpga"], "invalid choice: 'fpga'"),
    (["nosuch"], "invalid choice: 'nosuch'"),
    ([], "the following arguments are required: COMMAND"),
])
def test_bad_command_lines_exit_non_zero_with_a_clear_message(argv, needle):
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", *argv], capture_output=True,
                          text=True)
    assert proc.returncode == 2
    assert needle in proc.stderr


def test_the_usage_docs_command_reference_is_the_parsers_own():
    """docs/usage.md lists every command, subcommand and option as the parsers have them: an
    option added, removed or re-worded without the docs fails here."""
    from evohw.host.commands.reference import BLOCK, reference
    from evohw.params.paths import SOURCE_CHECKOUT
    block = BLOCK.search((SOURCE_CHECKOUT / "docs" / "usage.md").read_text())
    assert block, "docs/usage.md has no <!-- commands --> block"
    assert block[2] == reference(), ("docs/usage.md's command reference differs from the "
                                     "parsers: python -m evohw.host.commands.reference")
    for name in ("evohw evolve", "evohw vfpga faults", "evohw results", "evohw bitstream"):
        assert f"`{name}`" in block[2]
    assert "| `--check` |" in block[2] and "| `--vfpga` `{combinational,two-stage,pipelined}` |" \
        in block[2]
    # The same on every clone: no default names the folder this checkout happens to be in.
    assert str(SOURCE_CHECKOUT) not in block[2] and "(default: build/verilog)" in block[2]

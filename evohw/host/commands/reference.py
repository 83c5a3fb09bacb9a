"""The command reference of docs/usage.md, generated from the parsers themselves: every command,
subcommand and option with its help and default, as `evohw CMD --help` prints them. The block
between ``<!-- commands -->`` and ``<!-- /commands -->`` is this module's rendering;
``tests/test_cli.py`` fails when it is not, and ``python -m evohw.host.commands.reference``
rewrites it."""

import argparse
import re
import sys
from pathlib import Path

from evohw.host.cli import COMMANDS, _HelpFormatter, build_parser
from evohw.params.paths import SOURCE_CHECKOUT

__all__ = ["reference", "rewrite", "BLOCK"]

#: The block of docs/usage.md the reference fills.
BLOCK = re.compile(r"(<!-- commands -->\n)(.*?)(<!-- /commands -->)", re.S)


def _cell(text):
    # A default under the checkout (build/verilog, ...) is written relative to it, so the
    # reference reads the same on every clone.
    text = str(text).replace(f"{SOURCE_CHECKOUT}/", "")
    return " ".join(text.split()).replace("|", "\\|")


def _commands(parser, prefix):
    """``(name, parser, help)`` of every command under ``parser``, depth first."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in action.choices.items():
                yield f"{prefix} {name}", sub, helps.get(name, "")
                yield from _commands(sub, f"{prefix} {name}")


def _options(parser):
    formatter = _HelpFormatter(parser.prog)
    rows = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        if action.option_strings:
            name = ", ".join(f"`{o}`" for o in action.option_strings)
            if action.nargs != 0:
                name += f" `{formatter._metavar_formatter(action, action.dest.upper())(1)[0]}`"
        else:
            name = f"`{action.metavar or action.dest}`"
        rows.append(f"| {name} | {_cell(formatter._expand_help(action))} |")
    return rows


def reference():
    """The Markdown of every command of `evohw` and its options."""
    parts = []
    for name, parser, help_text in _commands(build_parser(), "evohw"):
        rows = _options(parser)
        depth = name.count(" ")
        parts.append(f"{'#' * (3 + depth - 1)} `{name}`\n\n{_cell(help_text)}\n"
                     + ("\n| argument | meaning |\n|---|---|\n" + "\n".join(rows) + "\n"
                        if rows else ""))
    return "\n".join(parts)


def rewrite(path=None):
    """Rewrite the reference block of docs/usage.md; returns whether it changed."""
    path = Path(path or SOURCE_CHECKOUT / "docs" / "usage.md")
    text = path.read_text()
    if not BLOCK.search(text):
        raise ValueError(f"{path} has no <!-- commands --> block")
    new = BLOCK.sub(lambda m: m[1] + reference() + m[3], text)
    path.write_text(new)
    return new != text


if __name__ == "__main__":
    assert set(COMMANDS)                       # (every command is in the parser it reads)
    print("docs/usage.md rewritten" if rewrite() else "docs/usage.md unchanged",
          file=sys.stderr)

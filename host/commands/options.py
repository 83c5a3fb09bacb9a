"""Argument types and options shared by the ``evohw`` commands."""

from pathlib import Path

__all__ = ["positive", "add_run_dir", "add_json"]


def positive(text):
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise ValueError(f"expected a positive integer, got {value}")
    return value


positive.__name__ = "positive integer"        # argparse names the type in its error


def add_run_dir(parser, default, what="run directory"):
    """``--out DIR``: where the command's records go (``default`` describes the default)."""
    parser.add_argument("--out", type=Path, metavar="DIR", help=f"{what} (default: {default})")


def add_json(parser, what):
    """``--json``: print ``what`` as one JSON object on the last line."""
    parser.add_argument("--json", action="store_true",
                        help=f"print {what} as one JSON object on the last line")

"""Output of the long commands to a terminal or a pipe that may close under them.

``evohw evolve ... | head -1``: the reader goes away after one line and the next write fails
with EPIPE. rich's Console then raises ``SystemExit(1)`` in the middle of the run, which lost
the run's records. Here the output that cannot be delivered is dropped instead (the stream is
pointed at /dev/null, as Python's documentation advises), the run goes on and writes all its
records, and the command exits as the run ends (0 for a finished run).
"""

import os

from rich.console import Console

__all__ = ["console", "PipeSafeConsole", "mute"]


def mute(stream):
    """Point ``stream``'s file descriptor at /dev/null: later writes (and the flush at exit)
    succeed and go nowhere. Streams without a descriptor (a test's StringIO) are left."""
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


class PipeSafeConsole(Console):
    """A rich Console that goes quiet when its reader goes away, instead of exiting."""

    def on_broken_pipe(self):
        self.quiet = True
        mute(self.file)


def console(*, stderr=False, **options):
    """The console a long command reports on (standard output, or ``stderr``)."""
    return PipeSafeConsole(stderr=stderr, **options)


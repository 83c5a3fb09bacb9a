"""One way every long command stops when asked: SIGINT (Ctrl-C) and SIGTERM set a flag that the
run looks at between generations (its safe points), so it ends within about a second with its
records written; a second signal stops at once (KeyboardInterrupt)."""

import signal
import threading
from contextlib import contextmanager

__all__ = ["stop_requests", "INTERRUPTED_EXIT"]

#: The exit code of a command stopped by a signal (128 + SIGINT, as shells report it).
INTERRUPTED_EXIT = 130


@contextmanager
def stop_requests():
    """Within the block SIGINT and SIGTERM set the yielded :class:`threading.Event`; the
    handlers in force before are put back after it. Off the main thread (where Python takes no
    signal handlers) the event is still yielded, and only set by whoever holds it."""
    flag = threading.Event()

    def handler(signum, frame):
        if flag.is_set():                          # asked twice: stop now
            raise KeyboardInterrupt
        flag.set()

    previous = {}
    try:
        for signum in (signal.SIGINT, signal.SIGTERM):
            previous[signum] = signal.signal(signum, handler)
    except ValueError:                             # not the main thread
        pass
    try:
        yield flag
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)

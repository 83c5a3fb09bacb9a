"""A sweep's local worker lives no longer than the sweep that started it.

A worker forked by the sweep's process pool used to outlive a sweep killed with SIGKILL: it
waited for tasks forever (parent PID 1), ignored SIGTERM (the handler it inherited only set a
flag of the dead parent's) and kept ``sweep.lock``. Now each worker

* asks the kernel for SIGHUP when its parent dies (Linux ``prctl(PR_SET_PDEATHSIG)``), and
  also watches its parent's PID from a thread (other systems; and a parent that died before
  the ``prctl``);
* on SIGTERM, SIGHUP or its parent's death stops the run it is doing at the run's next safe point
  (the same path as the sweep's stop file: a checkpoint is written), then exits; a second
  SIGTERM, or a run that does not stop within :data:`GRACE_S`, exits at once.
"""

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
from contextlib import contextmanager

__all__ = ["bind_to_parent", "stopping", "task", "GRACE_S", "EXIT_CODE", "PARENT_DEATH_SIGNAL"]

#: Seconds a stopping worker gives its run to reach a safe point and write its records.
GRACE_S = 30.0
#: A worker that stops this way exits with 128 + SIGTERM.
EXIT_CODE = 128 + signal.SIGTERM
#: The signal the kernel sends a worker when its parent dies (SIGHUP: "the one you worked
#: for has gone"; SIGTERM would be taken as a second request after the first).
PARENT_DEATH_SIGNAL = signal.SIGHUP
#: How often the watching thread looks at the parent's PID (seconds).
_WATCH_S = 0.5
_PR_SET_PDEATHSIG = 1

_stop = threading.Event()       # this worker is to stop: SIGTERM, or the parent is gone
_idle = threading.Event()       # no run under way
_idle.set()
_bound = False


def stopping():
    """True once the worker has been asked to stop (its run should end at a safe point)."""
    return _stop.is_set()


@contextmanager
def task():
    """Around one run: the worker does not exit in the middle of it (unless it overstays)."""
    _idle.clear()
    try:
        yield
    finally:
        _idle.set()


def _exit_when_idle():
    _idle.wait(GRACE_S)
    os._exit(EXIT_CODE)         # (no clean-up: the pool's queues belong to a dead parent)


def _leave():
    """Stop the run under way at its next safe point, then exit."""
    if _stop.is_set():
        return
    _stop.set()
    threading.Thread(target=_exit_when_idle, name="evohw-worker-exit", daemon=True).start()


def _on_sigterm(signum, frame):
    if _stop.is_set():          # asked twice: at once
        os._exit(EXIT_CODE)
    _leave()


def _on_parent_death(signum, frame):
    # (sent again each time the kernel hands the worker to another thread of the dying
    # parent, then to PID 1 or a subreaper: so not "asked twice")
    _leave()


def _watch(parent):
    while os.getppid() == parent:
        _stop.wait(_WATCH_S)
        if _stop.is_set():
            return
    _leave()


def _parent_death_signal(signum):
    """Linux: the kernel sends ``signum`` to this process when its parent exits."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signum), 0, 0, 0)
    except (OSError, AttributeError):
        pass                    # the watching thread still notices


def bind_to_parent(parent=None, *, signals=True):
    """Make this worker process stop when its parent (``parent``, default: the current one)
    dies or (``signals``) when it is sent SIGTERM. Without ``signals`` (a dask worker, whose
    SIGTERM is dask's) or off the main thread only the watching thread is started."""
    global _bound
    if _bound:                  # (a dask worker is set up again for each sweep)
        return
    _bound = True
    parent = os.getppid() if parent is None else parent
    if signals:
        try:
            signal.signal(signal.SIGTERM, _on_sigterm)
            signal.signal(PARENT_DEATH_SIGNAL, _on_parent_death)
            _parent_death_signal(PARENT_DEATH_SIGNAL)
        except ValueError:      # not the main thread: no signal handlers here
            pass
    threading.Thread(target=_watch, args=(parent,), name="evohw-parent-watch",
                     daemon=True).start()

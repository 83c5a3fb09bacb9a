"""The served page of a run: live while it goes (``evohw evolve --view``, the board's host
program) and for any run directory (``evohw view``).

:func:`start_live_server` serves the page of one run directory on 127.0.0.1 in a background
thread; the page follows the run's log (the fitness curve grows) and, when the run directory
has a ``live_beam.jsonl`` (:mod:`evohw.host.view.live_beam`), animates the beam states as they are
appended. Call it once the run directory exists (its ``config.json`` written).
"""

from evohw.host.view.follow import directory_signature
from evohw.host.view.page import load_run
from evohw.host.view.server import ViewServer

__all__ = ["start_live_server", "open_view"]


def start_live_server(run_dir, port=0):
    """Serve the page of ``run_dir``; returns ``(url, stop)``. ``port`` 0 picks a free port;
    ``stop()`` ends the server (and the pages' event streams). OSError when the port is taken."""
    server = ViewServer(run_dir, port=port)
    url = server.start()
    return url, server.stop


def open_view(run_dir, port=0):
    """``evohw view``: read ``run_dir`` once (a run that cannot be shown raises its
    :class:`evohw.host.records.record.RunFileError` here, before anything is served), then serve its
    page with that reading; returns ``(url, stop)`` like :func:`start_live_server`."""
    signature = directory_signature(run_dir)
    loaded = load_run(run_dir)
    server = ViewServer(run_dir, port=port, preloaded=(signature, loaded))
    return server.start(), server.stop

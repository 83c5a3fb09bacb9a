"""The dask.distributed backend of `evohw sweep` (the ``[cluster]`` extra): the runs as tasks on
a LocalCluster of worker processes, or on the workers of a running scheduler (``--address
tcp://host:8786``). Each worker is prepared once by a worker plugin (SIGINT ignored, the
kernels warmed), also the ones that join later; the parent polls the futures.

The workers write the run directories under the sweep directory, so with a real cluster that
directory must be on a file system every worker sees at the same path."""

import logging
import signal
import time
import uuid

from distributed import Client, LocalCluster, WorkerPlugin

from evohw.host.lab.sweeps import lifetime
from evohw.host.lab.sweeps.runners import warm_worker

__all__ = ["DaskPool", "WarmPlugin"]


class WarmPlugin(WorkerPlugin):
    """Set up a worker before its first task: Ctrl-C at the terminal reaches the worker
    processes of a LocalCluster too, so they ignore SIGINT (the parent asks runs to stop
    through the stop file), and the kernels of the sweep's runners are warmed."""

    def __init__(self, items):
        self.items = items

    def setup(self, worker):
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        except ValueError:               # not the main thread: a worker of another kind
            pass
        lifetime.bind_to_parent(signals=False)   # stops when its nanny dies
        warm_worker(self.items)


class DaskPool:
    """The pool interface of :func:`evohw.host.lab.sweeps.sweep.run_sweep` on a dask Client."""

    name = "dask"

    def __init__(self, jobs, address, warm_items):
        t0 = time.perf_counter()
        self.cluster = None
        if address is None:
            self.cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(address, timeout="30s")
            except OSError as exc:
                raise ValueError(f"--address {address}: cannot reach the dask scheduler "
                                 f"({exc})") from None
        self.cluster_s = time.perf_counter() - t0
        try:
            self.client.register_plugin(WarmPlugin(warm_items), name="evohw-sweep-warm")
            self.workers = len(self.client.nthreads())
        except Exception:
            self.close()
            raise
        self.startup_s = time.perf_counter() - t0
        self.session = uuid.uuid4().hex[:8]

    def submit(self, fn, *args, label=""):
        return self.client.submit(fn, *args, pure=False,
                                  key=f"evohw-sweep-{label}-{self.session}")

    def wait(self, pending, timeout):
        time.sleep(timeout)
        done = {f for f in pending if f.done()}
        return done, pending - done

    def cancel_unstarted(self, pending):
        """Cancel the tasks no worker holds yet; the running ones see the stop file."""
        processing = {key for keys in self.client.processing().values() for key in keys}
        unstarted = [f for f in pending if f.key not in processing]
        if unstarted:
            self.client.cancel(unstarted)
        return set(unstarted)

    def close(self):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

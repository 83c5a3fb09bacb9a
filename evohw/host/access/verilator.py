"""Direct-Verilator backend: a system's Verilated model, clocked from C++, without cocotb.

The same cycle-by-cycle protocol as the cocotb backend (inputs change between clocks, the wait
for a status line clocks in C++ until it shows its value): the fastest cycle-accurate backend,
used by ``make sim``.
"""

from evohw.hdl.designs import system_design
from evohw.host.access.base import Access
from evohw.params.systems import evaluation_for
from evohw.sim.toolchain.verilated import build_model

__all__ = ["VerilatedAccess"]

#: The longest wait for a status line, in clocks (far beyond any evaluation).
_WAIT_LIMIT = 2**40


class VerilatedAccess(Access):
    """A system's Verilated model (built on first use, cached under ``build/verilated/``;
    ``on_build(None)`` is called when a build starts, ``on_build(seconds)`` when it is done).
    With ``waves`` the model is built with Verilator's tracing, so that :meth:`start_waves`
    dumps every signal of the design. ``evaluation``: "incremental" (the system built with the
    incremental evaluation unit) or "plain"; None: incremental wherever the system allows it
    (:func:`evohw.params.systems.evaluation_for`)."""

    def __init__(self, spec, evaluation=None, *, on_build=None, waves=False):
        self.spec = spec
        self.evaluation = evaluation_for(spec, evaluation)
        self.model = build_model(system_design(spec, self.evaluation == "incremental"), spec,
                                 on_build=on_build, trace=waves)
        self.signature = self.model.signature

    @property
    def cycles(self):
        return self.model.cycles

    def set(self, port, value):
        self.model.set(port, value)

    def get(self, port):
        return self.model.get(port)

    def start_waves(self, path, max_clocks):
        if not self.model.can_trace:
            super().start_waves(path, max_clocks)
        self.model.trace_start(path, max_clocks)

    def stop_waves(self):
        self.model.trace_stop()

    async def tick(self, n=1):
        self.model.tick(n)

    async def wait_until(self, port, value):
        self.model.run_until(port, value, _WAIT_LIMIT)
        if self.model.get(port) != value:
            raise RuntimeError(f"{port} did not show {value} within {_WAIT_LIMIT} clocks")

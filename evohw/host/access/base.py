"""What every backend of the control program provides: a system's ports, and time.

A backend only moves bits: it sets an input port, reads a port (unsigned, as on the wire),
lets clocks pass and waits until an output shows a value. Everything the control program means
by those bits (pulses, the rate encoding, the read-back unit, signed observation ports) is
written once, in :class:`evohw.host.control.lines.SystemLines`. Glasgow's ``access`` backends are
the model for this split.
"""

import abc

__all__ = ["Access"]


class Access(abc.ABC):
    """One system under one backend.

    Members
    -------
    signature : amaranth.lib.wiring.Signature
        The system's ports (:func:`evohw.hdl.systems.signature.system_signature`).
    cycles : int or None
        Clocks simulated so far (``None``: a backend without clocks).
    """

    signature = None

    @property
    def cycles(self):
        return None

    @abc.abstractmethod
    def set(self, port, value):
        """Drive input ``port`` with the unsigned value ``value``."""

    @abc.abstractmethod
    def get(self, port):
        """The unsigned value of ``port``."""

    @abc.abstractmethod
    async def tick(self, n=1):
        """Let ``n`` clocks pass (inputs are sampled at their rising edges)."""

    @abc.abstractmethod
    async def wait_until(self, port, value):
        """Return once output ``port`` shows ``value``."""

    def load_ga_state(self, lfsr, parents, offspring):
        """Put a GA state (LFSR state, each unit's parent and offspring) into the system, to
        resume an evolution. Hardware has no way in for it: only the model can."""
        raise NotImplementedError(f"{type(self).__name__}: the hardware cannot load a GA "
                                  f"state, so a run on it cannot be resumed")

    def start_waves(self, path, max_clocks):
        """Dump the system's signals to the waveform file ``path`` (VCD) for at most
        ``max_clocks`` clocks, or until :meth:`stop_waves`."""
        raise NotImplementedError(f"{type(self).__name__}: this backend has no waveforms "
                                  f"(the rtl and verilator engines have)")

    def stop_waves(self):
        """Stop dumping (nothing happens if no dump is under way)."""

    async def finish_waves(self):
        """Stop dumping and let the waveform file be closed."""
        self.stop_waves()

    async def settle(self):
        """Let combinational outputs follow the inputs just set (nothing to do where ``set``
        evaluates the design at once)."""

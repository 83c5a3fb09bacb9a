"""The board's logic without its pins: the ch.9 system, the control unit, the UART and the packet
protocol; serial in and out, status LEDs."""

from amaranth.hdl import Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.control_unit import ControlUnit
from evohw.hdl.board.packet_rx import PacketReceiver
from evohw.hdl.board.packet_tx import PacketTransmitter
from evohw.hdl.board.uart_rx import UARTReceiver
from evohw.hdl.board.uart_tx import UARTTransmitter
from evohw.hdl.systems.hardware_simulation import HardwareSimulationSystem
from evohw.params.board import BoardSpec

__all__ = ["BoardCore", "LEDS"]

#: What each LED shows, LED 0 first.
LEDS = ("idle", "running", "finished", "packet error", "paused", "replaying", "framing error",
        "heartbeat")


class BoardCore(wiring.Component):
    """Everything of the board but its I/O buffers and clock: it evolves on its own, driven by
    the host's packets (docs/board.md).

    Parameters
    ----------
    spec : evohw.params.board.BoardSpec

    Members
    -------
    rx : In(1)
        Serial from the host (idle high).
    tx : Out(1)
        Serial to the host.
    leds : Out(8)
        :data:`LEDS`. The error LEDs stay on once an error has been seen (until a reset).
    """

    def __init__(self, spec=None):
        spec = BoardSpec() if spec is None else spec
        if not isinstance(spec, BoardSpec):
            raise TypeError(f"spec must be a BoardSpec, not {spec!r}")
        self._spec = spec
        super().__init__({
            "rx":   In(1, init=1),
            "tx":   Out(1, init=1),
            "leds": Out(len(LEDS)),
        })

    @property
    def spec(self):
        return self._spec

    def elaborate(self, platform):
        m = Module()
        spec = self._spec
        system_spec = spec.system_spec()
        m.submodules.system = system = HardwareSimulationSystem(system_spec,
                                                                incremental=spec.incremental)
        m.submodules.control = control = ControlUnit(system_spec, incremental=spec.incremental)
        m.submodules.uart_rx = uart_rx = UARTReceiver(spec.divisor)
        m.submodules.uart_tx = uart_tx = UARTTransmitter(spec.divisor)
        m.submodules.packet_rx = packet_rx = PacketReceiver(spec.timeout)
        m.submodules.packet_tx = packet_tx = PacketTransmitter()

        wiring.connect(m, control.system, system)
        wiring.connect(m, uart_rx.bytes, packet_rx.bytes)
        wiring.connect(m, packet_rx.commands, control.commands)
        wiring.connect(m, control.reports, packet_tx.reports)
        wiring.connect(m, packet_tx.bytes, uart_tx.bytes)
        m.d.comb += [uart_rx.rx.eq(self.rx), self.tx.eq(uart_tx.tx)]

        # Error counters (saturating), reported by the comms test.
        framing_errors = Signal(16, name="framing_errors")
        bad_packets = Signal(16, name="bad_packets")
        with m.If(uart_rx.frame_error & (framing_errors != 0xFFFF)):
            m.d.sync += framing_errors.eq(framing_errors + 1)
        # (a query that found the control unit's queue full is discarded too)
        with m.If((packet_rx.bad | control.overflow) & (bad_packets != 0xFFFF)):
            m.d.sync += bad_packets.eq(bad_packets + 1)
        m.d.comb += [control.framing_errors.eq(framing_errors),
                     control.bad_packets.eq(bad_packets)]

        heartbeat = Signal(25, name="heartbeat")          # about 1.3 s at 25 MHz
        m.d.sync += heartbeat.eq(heartbeat + 1)
        idle = ~control.running & ~control.paused & ~control.replaying
        m.d.comb += self.leds.eq(Cat(idle, control.running, control.finished,
                                     bad_packets != 0, control.paused, control.replaying,
                                     framing_errors != 0, heartbeat[-1]))
        return m

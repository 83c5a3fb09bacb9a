"""The board top for the Radiona ULX3S: the board's logic on its pins, 25 MHz clock, the FTDI
UART, eight LEDs and a reset button."""

import amaranth_boards.ulx3s as ulx3s
from amaranth.hdl import ClockDomain, Elaboratable, Module
from amaranth.lib import io
from amaranth.lib.cdc import ResetSynchronizer

from evohw.hdl.board.core import LEDS, BoardCore
from evohw.params.board import BoardSpec, real_board

__all__ = ["ULX3STop", "DEVICES", "platform_class"]

#: ``--device`` -> the amaranth-boards platform class name (ECP5 size).
DEVICES = {"85F": "ULX3S_85F_Platform", "45F": "ULX3S_45F_Platform",
           "25F": "ULX3S_25F_Platform", "12F": "ULX3S_12F_Platform"}


def platform_class(device="85F"):
    """The amaranth-boards platform of a ULX3S."""
    try:
        return getattr(ulx3s, DEVICES[device])
    except KeyError:
        raise ValueError(f"unknown ULX3S device {device!r}; expected one of "
                         f"{', '.join(DEVICES)}") from None


class ULX3STop(Elaboratable):
    """:class:`evohw.hdl.board.core.BoardCore` on the ULX3S.

    The ``sync`` domain runs from the 25 MHz oscillator; button F1 (``button_fire`` 0) resets
    it (through a reset synchroniser, so its release is synchronous). The UART is the FTDI
    chip's (``uart`` 0, 8N1 at the spec's divisor); LED k shows :data:`evohw.hdl.board.core.LEDS`
    [k].

    Parameters
    ----------
    spec : evohw.params.board.BoardSpec
        Default: :func:`evohw.params.board.real_board` (115,200 baud).
    """

    def __init__(self, spec=None):
        self.spec = real_board() if spec is None else spec
        if not isinstance(self.spec, BoardSpec):
            raise TypeError(f"spec must be a BoardSpec, not {self.spec!r}")

    def elaborate(self, platform):
        m = Module()
        m.submodules.clk25 = clk25 = io.Buffer("i", platform.request("clk25", 0, dir="-"))
        m.domains.sync = sync = ClockDomain()
        m.d.comb += sync.clk.eq(clk25.i)             # constrained at the pin: 25 MHz

        m.submodules.button = button = io.Buffer(
            "i", platform.request("button_fire", 0, dir="-"))
        m.submodules.reset_sync = ResetSynchronizer(button.i, domain="sync")

        uart = platform.request("uart", 0, dir="-")
        m.submodules.uart_rx = rx = io.Buffer("i", uart.rx)
        m.submodules.uart_tx = tx = io.Buffer("o", uart.tx)
        m.submodules.core = core = BoardCore(self.spec)
        m.d.comb += [core.rx.eq(rx.i), tx.o.eq(core.tx)]
        for k in range(len(LEDS)):
            led = io.Buffer("o", platform.request("led", k, dir="-"))
            m.submodules[f"led{k}"] = led
            m.d.comb += led.o.eq(core.leds[k])
        return m

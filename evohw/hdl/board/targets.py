"""The boards the board's logic is built for: each an amaranth-boards platform, its clock, its
serial port and its LEDs, and one top that puts :class:`evohw.hdl.board.core.BoardCore` on any
of them (docs/board.md, Boards).

A board whose oscillator is not the core's clock gets an ECP5 PLL (``EHXPLLL``) that makes it;
the core's clock is what the UART divisor and the packet timeout are computed from
(:func:`evohw.params.board.real_board`). A board without a USB-UART gets its serial port on
two header pins, named here and in the docs.
"""

import importlib
from dataclasses import dataclass, field

from amaranth.build import Attrs, Pins, Resource, Subsignal
from amaranth.hdl import Cat, ClockDomain, Elaboratable, Instance, Module, Signal
from amaranth.lib import io
from amaranth.lib.cdc import ResetSynchronizer

from evohw.hdl.board.core import LEDS, BoardCore
from evohw.params.board import BoardSpec, real_board

__all__ = ["BoardTarget", "Pll", "TARGETS", "get_target", "BoardTop", "LED_NAMES"]

#: LED meaning -> its index in :data:`evohw.hdl.board.core.LEDS`.
LED_NAMES = {name: k for k, name in enumerate(LEDS)}


@dataclass(frozen=True)
class Pll:
    """An ECP5 ``EHXPLLL`` setting: ``f_out = f_in / clki_div * clkfb_div`` (feedback from
    CLKOP), with the VCO at ``f_out * clkop_div``. Checked against the ECP5's ranges: the phase
    detector 10-400 MHz, the VCO 400-800 MHz."""
    clki_div: int
    clkfb_div: int
    clkop_div: int

    def output_hz(self, input_hz):
        return input_hz * self.clkfb_div // self.clki_div

    def check(self, input_hz):
        pfd = input_hz / self.clki_div
        vco = self.output_hz(input_hz) * self.clkop_div
        if not (10e6 <= pfd <= 400e6 and 400e6 <= vco <= 800e6):
            raise ValueError(f"PLL {self}: phase detector {pfd / 1e6:g} MHz (10-400), VCO "
                             f"{vco / 1e6:g} MHz (400-800) out of the ECP5's range")


@dataclass(frozen=True)
class BoardTarget:
    """One board of ``evohw bitstream --board``.

    Members
    -------
    name, title : str
        The option's value and what the board is.
    module : str
        The amaranth-boards module of its platforms.
    platforms : dict
        ECP5 size (``--device``) -> platform class name, the default first.
    clock : str
        The oscillator's resource; ``clock_hz`` its frequency.
    pll : Pll or None
        How the core clock is made from the oscillator (None: the oscillator is the core clock).
    reset : (str, int) or None
        The button resource that resets the core.
    uart : (str, int) or None
        The board's serial-port resource (its USB-UART), or None: ``header_uart`` then names
        the header pins ``(connector, number, tx pin, rx pin)`` the serial port goes to.
    leds : tuple
        ``(resource, number, subsignal or None, LED meaning)`` for each LED shown.
    """
    name: str
    title: str
    module: str
    platforms: dict
    clock: str
    clock_hz: int
    pll: Pll = None
    reset: tuple = None
    uart: tuple = ("uart", 0)
    header_uart: tuple = None
    leds: tuple = field(default_factory=tuple)
    #: The platform's own tools the flow does not need to build (a DFU suffix tool, for
    #: example); they are left out of the build, and the docs say how to run them.
    skip_tools: tuple = ()
    #: ECP5 size -> the size whose die it is, for nextpnr (its database gives the LFE5U-12F the
    #: 25F's die): on the same package and speed grade both place and route alike, but for the
    #: part's name.
    same_die: dict = field(default_factory=dict)

    @property
    def devices(self):
        return tuple(self.platforms)

    @property
    def default_device(self):
        return next(iter(self.platforms))

    @property
    def core_hz(self):
        """The core's clock (Hz)."""
        return self.pll.output_hz(self.clock_hz) if self.pll else self.clock_hz

    def spec(self, **options):
        """The board's :class:`BoardSpec`: 1 Mbaud and the packet timeout from its core
        clock (``options``: calibration, evaluation)."""
        return real_board(clock_hz=self.core_hz, **options)

    def platform(self, device=None):
        """An instance of the amaranth-boards platform of this board's ``device``."""
        device = self.default_device if device is None else device
        if device not in self.platforms:
            raise ValueError(f"the {self.title} comes with {', '.join(self.platforms)}, not "
                             f"{device!r}")
        cls = getattr(importlib.import_module(self.module), self.platforms[device])
        if self.header_uart is not None:
            cls = _with_header_uart(cls, *self.header_uart)
        if self.skip_tools:
            cls = _without_tools(cls, set(self.skip_tools))
        return cls()


TARGETS = {t.name: t for t in (
    BoardTarget(
        "ulx3s", "Radiona ULX3S", "amaranth_boards.ulx3s",
        {"85F": "ULX3S_85F_Platform", "45F": "ULX3S_45F_Platform",
         "25F": "ULX3S_25F_Platform", "12F": "ULX3S_12F_Platform"},
        clock="clk25", clock_hz=25_000_000, reset=("button_fire", 0),
        leds=tuple(("led", k, None, name) for k, name in enumerate(LEDS)),
        same_die={"12F": "25F"}),
    BoardTarget(
        "ecpix5", "LambdaConcept ECPIX-5", "amaranth_boards.ecpix5",
        {"85F": "ECPIX585Platform", "45F": "ECPIX545Platform"},
        clock="clk100", clock_hz=100_000_000, pll=Pll(clki_div=4, clkfb_div=1, clkop_div=24),
        reset=("rst", 0),
        # four RGB LEDs: the first four meanings in red, the other four in green
        leds=tuple(("rgb_led", k % 4, "r" if k < 4 else "g", name)
                   for k, name in enumerate(LEDS))),
    BoardTarget(
        "orangecrab", "OrangeCrab r0.2", "amaranth_boards.orangecrab_r0_2",
        {"25F": "OrangeCrabR0_2_25FPlatform", "85F": "OrangeCrabR0_2_85FPlatform"},
        # 48 MHz has no exact 25 MHz from the PLL's integer dividers (a 1 MHz phase detector
        # is below its range): the core runs at 24 MHz, still 1 Mbaud exactly (24 clocks a bit)
        clock="clk", clock_hz=48_000_000, pll=Pll(clki_div=2, clkfb_div=1, clkop_div=25),
        reset=("button", 0),
        # no USB-UART (its USB goes to the FPGA): the serial port is on the Feather header's
        # pins 1 (TX, out of the board) and 0 (RX), 3.3 V, for a USB-UART cable
        uart=None, header_uart=("io", 0, "1", "0"),
        leds=(("rgb_led", 0, "g", "running"), ("rgb_led", 0, "b", "finished"),
              ("rgb_led", 0, "r", "packet error")),
        skip_tools=("dfu-suffix",)),
    BoardTarget(
        "colorlight-5a-75b", "Colorlight 5A-75B r7.0", "amaranth_boards.colorlight_5a75b_r7_0",
        {"25F": "Colorlight_5A75B_R70Platform"},
        # no USB-UART, and the J1-J8 headers are behind output-only buffers: the serial port is
        # on header J19, as amaranth-boards' "uart" puts it (TX on the LED's pin P11, RX on the
        # button's pin M13), so this board shows no LED and resets only when configured
        clock="clk25", clock_hz=25_000_000, reset=None, uart=("uart", 0), leds=()),
)}


def get_target(name):
    """The :class:`BoardTarget` called ``name``; ValueError naming the known ones."""
    try:
        return TARGETS[name]
    except KeyError:
        raise ValueError(f"unknown board {name!r}; known: {', '.join(TARGETS)}") from None


class BoardTop(Elaboratable):
    """:class:`evohw.hdl.board.core.BoardCore` on a board's pins.

    The ``sync`` domain runs from the oscillator (through the PLL where the board has one); the
    reset button resets it through a reset synchroniser (so its release is synchronous), and so
    does the PLL until it locks. The UART is 8N1 at the spec's divisor; the LEDs show what
    :attr:`BoardTarget.leds` says.

    Parameters
    ----------
    target : BoardTarget or str
    spec : evohw.params.board.BoardSpec
        Default: the target's :meth:`BoardTarget.spec` (1 Mbaud from its core clock).
    """

    def __init__(self, target, spec=None):
        self.target = get_target(target) if isinstance(target, str) else target
        self.spec = self.target.spec() if spec is None else spec
        if not isinstance(self.spec, BoardSpec):
            raise TypeError(f"spec must be a BoardSpec, not {self.spec!r}")

    def elaborate(self, platform):
        t = self.target
        m = Module()
        clock = io.Buffer("i", platform.request(t.clock, 0, dir="-"))
        m.submodules[t.clock] = clock
        m.domains.sync = sync = ClockDomain()
        resets = []                                  # what holds the core in reset
        if t.pll is None:
            m.d.comb += sync.clk.eq(clock.i)         # constrained at the pin
        else:
            t.pll.check(t.clock_hz)
            locked = Signal()
            # (no constraint of our own on its output: nextpnr derives the core clock's from
            # the PLL's dividers and the oscillator's, "Derived frequency constraint" in its log)
            m.submodules.pll = _ehxplll(t.pll, t.clock_hz, clock.i, sync.clk, locked)
            resets.append(~locked)
        if t.reset is not None:
            m.submodules.button = button = io.Buffer(
                "i", platform.request(*t.reset, dir="-"))
            resets.append(button.i)
        if resets:                                   # (none: the configuration's reset only)
            m.submodules.reset_sync = ResetSynchronizer(
                resets[0] if len(resets) == 1 else Cat(*resets).any(), domain="sync")

        uart = platform.request(*(t.uart or ("header_uart", 0)), dir="-")
        m.submodules.uart_rx = rx = io.Buffer("i", uart.rx)
        m.submodules.uart_tx = tx = io.Buffer("o", uart.tx)
        m.submodules.core = core = BoardCore(self.spec)
        m.d.comb += [core.rx.eq(rx.i), tx.o.eq(core.tx)]
        requested = {}
        for resource, number, subsignal, name in t.leds:
            if (resource, number) not in requested:
                requested[resource, number] = platform.request(resource, number, dir="-")
            pins = requested[resource, number]
            led = io.Buffer("o", getattr(pins, subsignal) if subsignal else pins)
            k = LED_NAMES[name]
            m.submodules[f"led{k}"] = led
            m.d.comb += led.o.eq(core.leds[k])
        return m


def _ehxplll(pll, input_hz, clk_in, clk_out, locked):
    """The ECP5 PLL primitive for ``pll``, CLKOP fed back (the parameters nextpnr's ``ecppll``
    writes for one output at phase 0)."""
    return Instance(
        "EHXPLLL",
        a_FREQUENCY_PIN_CLKI=f"{input_hz / 1e6:g}",
        a_FREQUENCY_PIN_CLKOP=f"{pll.output_hz(input_hz) / 1e6:g}",
        a_ICP_CURRENT="12", a_LPF_RESISTOR="8", a_MFG_ENABLE_FILTEROPAMP="1",
        a_MFG_GMCREF_SEL="2",
        p_PLLRST_ENA="DISABLED", p_INTFB_WAKE="DISABLED", p_STDBY_ENABLE="DISABLED",
        p_DPHASE_SOURCE="DISABLED", p_OUTDIVIDER_MUXA="DIVA", p_OUTDIVIDER_MUXB="DIVB",
        p_OUTDIVIDER_MUXC="DIVC", p_OUTDIVIDER_MUXD="DIVD",
        p_CLKI_DIV=pll.clki_div, p_CLKOP_ENABLE="ENABLED", p_CLKOP_DIV=pll.clkop_div,
        p_CLKOP_CPHASE=(pll.clkop_div - 1) // 2, p_CLKOP_FPHASE=0, p_FEEDBK_PATH="CLKOP",
        p_CLKFB_DIV=pll.clkfb_div,
        i_RST=0, i_STDBY=0, i_CLKI=clk_in, o_CLKOP=clk_out, i_CLKFB=clk_out,
        i_PHASESEL0=0, i_PHASESEL1=0, i_PHASEDIR=1, i_PHASESTEP=1, i_PHASELOADREG=1,
        i_PLLWAKESYNC=0, i_ENCLKOP=0, o_LOCK=locked)


def _with_header_uart(cls, connector, number, tx, rx):
    """``cls`` with a ``header_uart`` resource: TX and RX on two pins of a header."""
    class Platform(cls):
        resources = [*cls.resources, Resource(
            "header_uart", 0,
            Subsignal("tx", Pins(str(tx), dir="o", conn=(connector, number))),
            Subsignal("rx", Pins(str(rx), dir="i", conn=(connector, number))),
            Attrs(IO_TYPE="LVCMOS33", PULLMODE="UP"))]
    Platform.__name__ = Platform.__qualname__ = cls.__name__
    return Platform


def _without_tools(cls, skipped):
    """``cls`` without the tools ``skipped`` in its build (a step after the bitstream)."""
    class Platform(cls):
        @property
        def required_tools(self):
            return [t for t in super().required_tools if t not in skipped]

        @property
        def command_templates(self):
            return [c for c in super().command_templates if not any(t in c for t in skipped)]
    Platform.__name__ = Platform.__qualname__ = cls.__name__
    return Platform

"""cocotb bench: the board's logic (board_core) driven on its UART pins, as a host would.

Every test records what the board sent (reports decoded with :mod:`evohw.sim.board.packets`) and the
board's error counters into the JSON file ``out``; the pytest side checks them against the
models (the control program on the bit-exact models, the packet parser). Configuration:
``out``, ``divisor`` (the build's), ``timeout`` (the receiver's silence timeout, clocks), and
per test: ``seed_state``, ``target_ms``, ``max_generations``.
"""

import json

import cocotb
from cocotb.triggers import ClockCycles, FallingEdge
from cocotbext.uart import UartSink, UartSource

from evohw.params.board import HEADER, command
from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import TB
from evohw.sim.board.packets import encode, report_parser

_PERIOD_NS = 10


class Host:
    """The host's end of the UART: commands out on ``rx``, reports in from ``tx``."""

    def __init__(self, dut, divisor):
        baud = int(1e9 / (_PERIOD_NS * divisor))
        self.dut, self.divisor = dut, divisor
        self.source = UartSource(dut.rx, baud=baud, bits=8)
        self.sink = UartSink(dut.tx, baud=baud, bits=8)
        self.parser = report_parser()
        self.reports = []                        # every report received: (name, fields)

    async def send(self, name, echo=b"", **fields):
        await self.send_raw(encode(command(name), echo, **fields))

    async def send_raw(self, data):
        await self.source.write(data)
        await self.source.wait()

    def _drain(self):
        data = bytes(self.sink.read_nowait(self.sink.count())) if self.sink.count() else b""
        for packet in self.parser.feed(data):
            fields = {k: (v.hex() if isinstance(v, bytes) else v)
                      for k, v in packet.fields.items()}
            self.reports.append((packet.name, fields))

    async def wait_for(self, name, clocks=2_000_000):
        """The next report named ``name`` (those before it stay recorded)."""
        seen = len(self.reports)
        for _ in range(clocks // 64):
            self._drain()
            for k in range(seen, len(self.reports)):
                if self.reports[k][0] == name:
                    return self.reports[k][1]
            seen = len(self.reports)
            await ClockCycles(self.dut.clk, 64)
        raise AssertionError(f"no {name!r} report within {clocks} clocks")

    async def silence(self, clocks):
        await ClockCycles(self.dut.clk, clocks)
        self._drain()

    async def frame_error(self):
        """A byte whose stop bit is low, driven on rx by hand."""
        await self.source.wait()
        for bit in [0, 1, 0, 1, 0, 1, 0, 1, 0, 0, 0]:          # start, 0x55, stop low, low
            self.dut.rx.value = bit
            await ClockCycles(self.dut.clk, self.divisor)
        self.dut.rx.value = 1
        await ClockCycles(self.dut.clk, 4 * self.divisor)


async def _start(dut):
    cfg = bench_config()
    tb = TB(dut, _PERIOD_NS, impl="gpi")
    await tb.start(rx=1)
    return cfg, Host(dut, cfg["divisor"])


def _record(cfg, host, **extra):
    host._drain()
    with open(cfg["out"], "w") as f:
        json.dump(dict(reports=host.reports, leds=int(host.dut.leds.value), **extra), f)


def _start_fields(cfg):
    return dict(seed=cfg["seed_state"], target_ms=cfg["target_ms"],
                max_generations=cfg.get("max_generations", 0), report_every=1, flags=1)


@cocotb.test()
async def every_command_and_report(dut):
    """Table 8-4 and 8-5 on the pins: test comms, start, get fitness / io / test while it runs,
    pause and resume, the finished report, the chromosome, the replay with graphics on and
    off, stop, reset."""
    cfg, host = await _start(dut)
    await host.send("test", echo=b"evohw")
    await host.wait_for("test")
    await host.send("get_io")
    await host.wait_for("io")
    await host.send("start", **_start_fields(cfg))
    await host.wait_for("fitness")                                  # generation 0
    await host.send("get_fitness")
    await host.send("get_io")
    await host.send("test", echo=b"\xc4\xa4")
    await host.wait_for("test")
    await host.send("pause")
    await host.silence(20_000)
    paused_leds = int(dut.leds.value)
    await host.send("get_fitness")
    first = await host.wait_for("fitness")
    await host.silence(20_000)
    await host.send("get_fitness")
    second = await host.wait_for("fitness")
    assert first == second, "the evolution went on while paused"
    await host.send("start")                                        # resume (no data)
    finished = await host.wait_for("finished", 50_000_000)
    await host.send("get_chromosome")
    await host.wait_for("chromosome")
    await host.send("graphics_on", period=1, max_ms=40)             # 41 frames, ms 0 .. 40
    await host.silence(200_000)
    await host.send("graphics_on", period=7, max_ms=0)              # to the end, then off
    await host.silence(30_000)
    await host.send("graphics_off")
    await host.silence(30_000)
    await host.send("start", **dict(_start_fields(cfg), target_ms=300_000))
    await host.wait_for("fitness")
    await host.send("stop")
    stopped = await host.wait_for("finished", 50_000_000)
    await host.send("reset")
    await host.silence(2_000)
    _record(cfg, host, paused_leds=paused_leds, finished=finished, stopped=stopped)


@cocotb.test()
async def malformed_input_while_evolving(dut):
    """Garbage, truncated packets, wrong lengths, unknown instructions, missing end bytes,
    packets split over long gaps and back to back, and framing errors, all while an evolution
    runs: each bad packet is discarded and counted, and the evolution ends as the model's."""
    cfg, host = await _start(dut)
    timeout = cfg["timeout"]
    await host.send("start", **_start_fields(cfg))
    await host.wait_for("fitness")
    await host.send_raw(b"\x00\x13garbage\xffwithout a header")       # ignored, not counted
    await host.send_raw(bytes([HEADER, 5, 9, 1, 2]))                  # truncated ...
    await host.silence(2 * timeout)                                   # ... then silence: 1
    await host.send_raw(bytes([HEADER, 1, 1, 0, 0xA4]))               # pause with data: 2
    await host.send_raw(bytes([HEADER, 0, 14, 0xA4]))                 # unknown: 3
    await host.send_raw(bytes([HEADER, 0, 4, 0x00]))                  # no end byte: 4
    await host.send_raw(bytes([HEADER, 60]))                          # too long: 5
    for byte in encode(command("test"), echo=b"split"):                # split over gaps
        await host.send_raw(bytes([byte]))
        await host.silence(timeout // 2)
    await host.send_raw(encode(command("get_fitness")) + encode(command("get_io"))
                        + encode(command("test"), echo=b"x"))          # back to back
    await host.frame_error()
    await host.frame_error()
    await host.send("test", echo=b"end")
    counters = await host.wait_for("test")
    while counters.get("echo") != b"end".hex():
        counters = await host.wait_for("test")
    finished = await host.wait_for("finished", 50_000_000)
    _record(cfg, host, finished=finished, counters=counters)


@cocotb.test()
async def uart_at_this_divisor(dut):
    """The comms test at the build's divisor, a framing error injected, then another test."""
    cfg, host = await _start(dut)
    await host.send("test", echo=bytes(range(16)))
    first = await host.wait_for("test")
    await host.frame_error()
    await host.send("test", echo=b"again")
    second = await host.wait_for("test")
    _record(cfg, host, first=first, second=second)
    await FallingEdge(dut.clk)

"""amaranth.sim tier of the board's serial blocks: the UART at several divisors (with framing
errors injected), the packet receiver against its model (the parser of evohw.sim.board.packets),
the command layouts and the report multiplexer against the codec, the command queue and the
chromosome read-back."""

import numpy as np
import pytest
from amaranth.hdl import Module
from amaranth.sim import Simulator

from evohw.hdl.board.command_queue import CommandQueue
from evohw.hdl.board.packet_rx import PacketReceiver
from evohw.hdl.board.protocol import COMMAND_DATA, CommandData, Report, report_layout
from evohw.hdl.board.readback import Readback
from evohw.hdl.board.report_mux import ReportMux
from evohw.hdl.board.uart_rx import UARTReceiver
from evohw.hdl.board.uart_tx import UARTTransmitter
from evohw.params.board import FLAG_LOG, FLAG_PLAIN, HEADER, REPORTS, command, report
from evohw.sim.board.packets import command_parser, encode

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check


def _run(dut, bench, timeout_cycles=200_000):
    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run_until(timeout_cycles * 1e-6)


@pytest.mark.parametrize("divisor", [4, 5, 8, 17])
def test_uart_loopback_at_several_divisors(divisor):
    m = Module()
    m.submodules.tx = tx = UARTTransmitter(divisor)
    m.submodules.rx = rx = UARTReceiver(divisor)
    m.d.comb += rx.rx.eq(tx.tx)
    data = np.random.default_rng(divisor).integers(0, 256, 40).tolist()
    got = []

    async def bench(ctx):
        for byte in data:
            ctx.set(tx.bytes.payload, byte)
            ctx.set(tx.bytes.valid, 1)
            await ctx.tick().until(tx.bytes.ready)
            ctx.set(tx.bytes.valid, 0)
        for _ in range(12 * divisor):
            await ctx.tick()

    async def monitor(ctx):
        async for _, _, valid, payload, error in ctx.tick().sample(
                rx.bytes.valid, rx.bytes.payload, rx.frame_error):
            assert not error
            if valid:
                got.append(payload)

    sim = Simulator(m)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.add_testbench(monitor, background=True)
    sim.run()
    assert got == data, f"divisor {divisor}"


@pytest.mark.parametrize("divisor", [4, 9])
def test_uart_framing_error_is_flagged_and_the_next_byte_received(divisor):
    dut = UARTReceiver(divisor)
    events = []

    async def drive(ctx, bits):
        for bit in bits:
            ctx.set(dut.rx, bit)
            for _ in range(divisor):
                await ctx.tick()
                if ctx.get(dut.bytes.valid):
                    events.append(("byte", ctx.get(dut.bytes.payload)))
                if ctx.get(dut.frame_error):
                    events.append(("error", None))

    def frame(byte, stop=1):
        return [0, *[(byte >> k) & 1 for k in range(8)], stop]

    async def bench(ctx):
        await drive(ctx, [1, 1])
        await drive(ctx, frame(0x5A))
        await drive(ctx, frame(0xFF, stop=0) + [0, 0, 0])      # a break: stop bit low
        await drive(ctx, [1, 1] + frame(0x3C) + [1, 1])

    _run(dut, bench)
    assert events == [("byte", 0x5A), ("error", None), ("byte", 0x3C)]


def _stream(seed):
    """A seeded byte stream of good packets, malformed ones and noise."""
    rng = np.random.default_rng(seed)
    out = bytearray()
    for _ in range(120):
        kind = rng.integers(6)
        if kind == 0:
            out += encode(command("test"), echo=rng.integers(0, 256, rng.integers(0, 17),
                                                                dtype=np.uint8).tobytes())
        elif kind == 1:
            out += encode(command("start"), seed=int(rng.integers(1 << 32)), target_ms=300_000,
                          max_generations=0, report_every=1, flags=1)
        elif kind == 2:
            out += encode(command(str(rng.choice(["pause", "stop", "get_io", "reset"]))))
        elif kind == 3:                                   # wrong length or unknown code
            out += bytes([HEADER, int(rng.integers(0, 30)), int(rng.integers(0, 16)),
                          *rng.integers(0, 256, 3, dtype=np.uint8).tolist()])
        elif kind == 4:                                   # cut short
            raw = encode(command("graphics_on"), period=2, max_ms=9)
            out += raw[:rng.integers(1, len(raw))]
        else:
            out += rng.integers(0, 256, rng.integers(1, 12), dtype=np.uint8).tobytes()
    return bytes(out)


@pytest.mark.parametrize("seed", range(4))
def test_the_packet_receiver_equals_its_model(seed):
    stream = _stream(seed)
    model = command_parser()
    expected = [(p.instruction.code, bytes(p.data)) for p in model.feed(stream)]
    dut = PacketReceiver(timeout=0)
    got, bad = [], []
    gaps = np.random.default_rng(seed + 100).integers(0, 3, len(stream))

    async def bench(ctx):
        for byte, gap in zip(stream, gaps):
            ctx.set(dut.bytes.payload, byte)
            ctx.set(dut.bytes.valid, 1)
            await ctx.tick()
            ctx.set(dut.bytes.valid, 0)
            for _ in range(int(gap)):
                await ctx.tick()
        await ctx.tick()

    async def monitor(ctx):
        async for _, _, packet, code, length, data, is_bad in ctx.tick().sample(
                dut.commands.valid, dut.commands.payload.code, dut.commands.payload.length,
                dut.commands.payload.data.as_value(), dut.bad):
            if packet:
                got.append((code, int(data).to_bytes(17, "little")[:length]))
            if is_bad:
                bad.append(1)

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.add_testbench(monitor, background=True)
    sim.run()
    assert got == expected, f"seed {seed}"
    assert len(bad) == model.bad_packets, f"seed {seed}"


def test_the_receiver_timeout_abandons_a_packet_begun():
    dut = PacketReceiver(timeout=10)
    got, bad = [], []
    good = encode(command("pause"))

    async def bench(ctx):
        for chunk, pause in ((bytes([HEADER, 2, 9, 7]), 30), (good, 0)):
            for byte in chunk:
                ctx.set(dut.bytes.payload, byte)
                ctx.set(dut.bytes.valid, 1)
                await ctx.tick()
                ctx.set(dut.bytes.valid, 0)
                await ctx.tick()
            for _ in range(pause):
                await ctx.tick()
        for _ in range(3):
            await ctx.tick()

    async def monitor(ctx):
        async for _, _, packet, code, is_bad in ctx.tick().sample(
                dut.commands.valid, dut.commands.payload.code, dut.bad):
            if packet:
                got.append(code)
            if is_bad:
                bad.append(1)

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.add_testbench(monitor, background=True)
    sim.run()
    assert got == [command("pause").code] and len(bad) == 1


def _as_int(member):
    """A constant view's member as an int (a flags field is a view of its bits)."""
    return member if isinstance(member, int) else member.as_value().value


def test_the_command_layouts_read_the_fields_the_codec_writes():
    start = dict(seed=0x89ABCDEF, target_ms=300_000, max_generations=1234, report_every=7,
                 flags=1)
    graphics = dict(period=0x1234, max_ms=0xFEDCBA98)
    for name, fields in (("start", start), ("graphics_on", graphics)):
        raw = encode(command(name), **fields)[3:-1]
        view = CommandData.from_bits(int.from_bytes(raw, "little"))
        assert {f: _as_int(view[name][f]) for f in fields} == fields, name
        assert [view.bytes[k] for k in range(len(raw))] == list(raw), name
    # a flags field is a layout of named bits
    raw = encode(command("start"), **{**start, "flags": FLAG_LOG | FLAG_PLAIN})[3:-1]
    flags = CommandData.from_bits(int.from_bytes(raw, "little")).start.flags
    assert (flags.log, flags.plain, flags.report_improvements) == (1, 1, 0)
    assert CommandData.size == 8 * COMMAND_DATA == 8 * 17


def _mux_bytes(dut, kind, values, echo_length=0):
    """The mux's length and data bytes for report ``kind`` with its port set to ``values``."""
    got = []

    async def bench(ctx):
        ctx.set(dut.kind, kind)
        ctx.set(getattr(dut, kind.name.lower()), values)
        ctx.set(dut.echo_length, echo_length)
        length = ctx.get(dut.length)
        for k in range(length):
            ctx.set(dut.index, k)
            assert ctx.get(dut.data.valid)
            got.append(ctx.get(dut.data.payload))

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()
    return bytes(got)


def test_the_report_mux_sends_each_report_as_the_codec_encodes_it():
    rng = np.random.default_rng(7)
    for r in REPORTS:
        if r.name in ("chromosome", "log"):           # byte streams: tested on their own
            continue
        fields = {f.name: int(rng.integers(-(1 << 8 * f.size - 1), 1 << 8 * f.size - 1))
                  if f.signed else int(rng.integers(0, 1 << min(8 * f.size, 62)))
                  for f in r.layouts[0]}
        echo = rng.integers(0, 256, r.echo, dtype=np.uint8).tobytes()[:r.echo - 3]
        # a flags field: its named bits (a layout), each drawn
        flags = {f.name: {bit: int(rng.integers(0, 2)) for bit in f.bits}
                 for f in r.layouts[0] if f.bits}
        fields.update({name: sum(v << k for k, v in enumerate(bits.values()))
                       for name, bits in flags.items()})
        values = dict(fields, **flags)
        if r.echo:
            values["echo"] = list(echo.ljust(r.echo, b"\0"))
        got = _mux_bytes(ReportMux(), Report(r.code), report_layout(r.name).const(values),
                         echo_length=len(echo))
        assert got == encode(report(r.name), echo, **fields)[3:-1], r.name


def test_the_report_mux_passes_the_chromosome_bytes_through():
    dut = ReportMux()

    async def bench(ctx):
        ctx.set(dut.kind, Report.CHROMOSOME)
        assert ctx.get(dut.length) == 48
        for valid, ready, payload in ((0, 1, 0x5A), (1, 0, 0xA5), (1, 1, 0x3C)):
            ctx.set(dut.chromosome.valid, valid)
            ctx.set(dut.chromosome.payload, payload)
            ctx.set(dut.data.ready, ready)
            assert (ctx.get(dut.data.valid), ctx.get(dut.data.payload),
                    ctx.get(dut.chromosome.ready)) == (valid, payload, ready)
        ctx.set(dut.kind, Report.FITNESS)                # another report: not taken
        assert ctx.get(dut.chromosome.ready) == 0

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()


def test_the_command_queue_keeps_its_codes_in_order_and_drops_what_finds_it_full():
    dut = CommandQueue([4, 9], depth=3)
    sent = [(4, 0), (1, 0), (9, 5), (4, 0), (2, 0), (9, 3), (4, 0)]    # (code, length)
    overflow, got = [], []

    async def bench(ctx):
        for code, length in sent:
            ctx.set(dut.commands.payload, {"code": code, "length": length,
                                           "data": {"bytes": [code] * COMMAND_DATA}})
            ctx.set(dut.commands.valid, 1)
            overflow.append(ctx.get(dut.overflow))
            await ctx.tick()
        ctx.set(dut.commands.valid, 0)
        ctx.set(dut.head.ready, 1)
        for _ in range(5):
            if ctx.get(dut.head.valid):
                head = ctx.get(dut.head.payload)
                got.append((head.code, head.length, head.data.bytes[COMMAND_DATA - 1]))
            await ctx.tick()

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
    assert overflow == [0, 0, 0, 0, 0, 1, 1]
    assert got == [(4, 0, 4), (9, 5, 9), (4, 0, 4)]


def test_the_readback_offers_the_chromosome_bits_as_bytes_at_the_pace_asked():
    bits = np.random.default_rng(11).integers(0, 2, 21).tolist()     # 3 bytes, 3 bits spare
    dut = Readback(len(bits), 3)
    ready = np.random.default_rng(12).integers(0, 2, 400).tolist()
    got = []

    async def bench(ctx):
        position = 0                           # the GA's read-back: ser_reset, then ser_clk
        ctx.set(dut.start, 1)
        for take in ready:
            ctx.set(dut.ser_data, bits[position] if position < len(bits) else 1)
            ctx.set(dut.bytes.ready, take)
            if ctx.get(dut.bytes.valid) and take:
                got.append(ctx.get(dut.bytes.payload))
            position += ctx.get(dut.ser_clk)
            await ctx.tick()
            ctx.set(dut.start, 0)
        assert position == len(bits)           # no clock past the chromosome

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
    expected = sum(b << i for i, b in enumerate(bits)).to_bytes(3, "little")
    assert bytes(got) == expected


def test_the_generation_log_sends_its_entries_as_the_codec_encodes_log_packets():
    from evohw.hdl.board.generation_log import GenerationLog
    rng = np.random.default_rng(11)
    entries = [(int(g), int(f)) for g, f in zip(rng.integers(0, 1 << 24, 13),
                                               rng.integers(0, 300_001, 13))]
    dut = GenerationLog(16)
    got, levels = [], []

    async def bench(ctx):
        for g, f in entries:                          # written one a clock, then read out
            ctx.set(dut.entry.valid, 1)
            ctx.set(dut.entry.payload, {"generation": g, "fitness": f})
            assert ctx.get(dut.entry.ready)
            await ctx.tick()
        ctx.set(dut.entry.valid, 0)
        await ctx.tick()
        levels.append(ctx.get(dut.level))
        ctx.set(dut.bytes.ready, 1)
        while ctx.get(dut.bytes.valid):
            got.append(ctx.get(dut.bytes.payload))
            await ctx.tick()
        levels.append(ctx.get(dut.level))

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
    assert levels == [len(entries), 0]
    expected = b""
    for start in range(0, len(entries), 8):          # packets of up to 8 entries
        chunk = entries[start:start + 8]
        fields = {}
        for k, (g, f) in enumerate(chunk):
            fields.update({f"generation{k}": g, f"fitness{k}": f})
        expected += encode(report("log"), **fields)[3:-1]
    assert bytes(got) == expected

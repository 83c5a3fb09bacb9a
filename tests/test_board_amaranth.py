"""amaranth.sim tier of the board's serial blocks: the UART at several divisors (with framing
errors injected) and the packet receiver against its model, the parser of evohw.sim.board.packets."""

import numpy as np
import pytest
from amaranth.hdl import Module
from amaranth.sim import Simulator

from evohw.hdl.board.packet_rx import PacketReceiver
from evohw.hdl.board.uart_rx import UARTReceiver
from evohw.hdl.board.uart_tx import UARTTransmitter
from evohw.params.board import HEADER, command
from evohw.sim.board.packets import command_parser, encode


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
                dut.packet, dut.code, dut.length, dut.data, dut.bad):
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
        async for _, _, packet, code, is_bad in ctx.tick().sample(dut.packet, dut.code,
                                                                   dut.bad):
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

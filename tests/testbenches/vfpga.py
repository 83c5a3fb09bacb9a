"""cocotb bench: the generated Verilog of a virtual FPGA against the fast model, every vector.

Run through :func:`evohw.sim.toolchain.cocotb_runner.run_bench` (from pytest:
tests/test_vfpga_cocotb.py) on the
design itself: ports ``state``, ``config``, ``motor`` (and ``out`` for the reducing layer;
``clk``/``rst`` when pipelined).

Configuration: ``arch`` ("fixed" or "reducing"), ``latency`` (0:
combinational, no clock: each word is read 1 ns after it is driven; otherwise the pipeline
latency: one word per clock, each read ``latency`` clocks later), ``seeds`` (one random
chromosome per seed with the 570 reachable words and ``n_random`` random words:
:func:`evohw.sim.vfpga.model.random_vectors`), ``n_random``, optional ``out`` (JSON file receiving
the number of vectors checked).

The expected outputs come from :func:`evohw.sim.vfpga.fast.outputs`, itself tested equal to the
clear model on the same seeded vectors (tests/test_vfpga_model.py).
"""

import json

import cocotb
import numpy as np
from cocotb.triggers import FallingEdge, Timer

from evohw.params.vfpga import MOTOR_BIT, get_architecture
from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import TB, immediate_writer, uint
from evohw.sim.vfpga.codec import bits_to_int
from evohw.sim.vfpga.fast import outputs
from evohw.sim.vfpga.model import random_vectors


def _reader(dut, arch):
    """A function reading the design's output (motor bit, or 3-bit ``out`` after checking that
    ``motor`` is its MSB)."""
    if arch.group_bits == 1:
        return lambda: uint(dut.motor)
    out, motor = dut.out, dut.motor

    def read():
        value = uint(out)
        assert uint(motor) == (value >> MOTOR_BIT) & 1, f"motor is not bit 2 of out {value}"
        return value
    return read


def _check(arch, seed, words, got):
    expected = outputs(arch, random_vectors(arch, seed, 0)[0], words)
    got = np.array(got, np.uint8)
    bad = np.flatnonzero(got != expected)
    assert not bad.size, (f"{arch.name} seed {seed}: {bad.size} of {len(words)} vectors differ; "
                          f"first at vector {bad[0]}: word {int(words[bad[0]]):#010x}, model "
                          f"{expected[bad[0]]}, RTL {got[bad[0]]}")


@cocotb.test()
async def outputs_match_model(dut):
    """Every seeded chromosome: the configuration is driven once, then every word; the output
    is read 1 ns later (combinational) or ``latency`` clocks later, one word per clock."""
    cfg = bench_config()
    arch, latency = get_architecture(cfg["arch"]), cfg["latency"]
    read, state = _reader(dut, arch), dut.state
    write = immediate_writer()
    if latency:
        await TB(dut, impl="gpi").start()
    checked = 0
    for seed in cfg["seeds"]:
        bits, words = random_vectors(arch, seed, cfg["n_random"])
        write(dut.config, bits_to_int(bits))
        got = []
        if latency:
            # At falling edge t word t goes in and the answer to word t - latency is read; the
            # first `latency` reads belong to the previous chromosome (and configuration).
            falling = FallingEdge(dut.clk)
            for w in [*words.tolist(), *[0] * latency]:
                write(state, w)
                got.append(read())
                await falling
            got = got[latency:]
        else:
            delay = Timer(1, unit="ns")
            for w in words.tolist():
                write(state, w)
                await delay
                got.append(read())
        _check(arch, seed, words, got)
        checked += len(words)
    dut._log.info("%s latency %d: %d chromosomes, %d vectors checked", arch.name, latency,
                  len(cfg["seeds"]), checked)
    if cfg.get("out"):
        with open(cfg["out"], "w") as f:
            json.dump({"chromosomes": len(cfg["seeds"]), "vectors": checked}, f)

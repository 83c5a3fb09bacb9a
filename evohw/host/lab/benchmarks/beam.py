"""Benchmarks of the beam simulator: models, amaranth.sim and cocotb on Verilator."""

import json
import tempfile
import time
from pathlib import Path

import numpy as np
from amaranth.sim import Simulator

from evohw.hdl.designs import DESIGNS
from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.beam import BeamParams
from evohw.sim.beam.fast import BeamBatch
from evohw.sim.beam.model import BeamModel
from evohw.sim.toolchain.cocotb_runner import run_bench


def _scalar_steps_per_s(n):
    model = BeamModel(BeamParams(max_fitness=2**31))
    t0 = time.perf_counter()
    for t in range(n):
        if model.done:
            model.reset()
        model.step(t & 1)
    return n / (time.perf_counter() - t0)


def _numba_steps_per_s(n_beams, n_steps):
    batch = BeamBatch(n_beams)
    motors = np.random.default_rng(0).integers(0, 2, (n_beams, n_steps)).astype(np.uint8)
    batch.run(motors[:, :10])                                   # compile outside the timing
    batch.reset()
    t0 = time.perf_counter()
    batch.run(motors)
    return n_beams * n_steps / (time.perf_counter() - t0)


def _amaranth_cycles_per_s(n):
    dut = DESIGNS["beam_simulator"].build()
    sim = Simulator(dut)
    sim.add_clock(1e-6)

    async def bench(ctx):
        for t in range(n):
            ctx.set(dut.reset, ctx.get(dut.done))
            ctx.set(dut.motor, t & 1)
            await ctx.tick()
            ctx.get(dut.plant.x)

    sim.add_testbench(bench)
    t0 = time.perf_counter()
    sim.run()
    return n / (time.perf_counter() - t0)


def run(quick):
    params = BeamParams()
    cycles = 20_000 if quick else 200_000
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "throughput.json"
        run_bench(DESIGNS["beam_simulator"], params,
                  bench_module="evohw.sim.testbenches.throughput",
                  config=dict(out=str(out), cycles=cycles))
        cocotb = json.loads(out.read_text())
    return [
        Figure("scalar model", _scalar_steps_per_s(20_000 if quick else 200_000), "steps/s",
               "evohw.sim.beam.model.BeamModel.step, Python"),
        Figure("numba model", _numba_steps_per_s(64, 20_000 if quick else 200_000), "steps/s",
               "evohw.sim.beam.fast.BeamBatch.run, 64 beams, one core"),
        Figure("amaranth.sim", _amaranth_cycles_per_s(2_000 if quick else 10_000), "cycles/s",
               "BeamSimulator, async testbench, one Python wake per clock"),
        Figure("cocotb + Verilator, per clock", cocotb["per_clock"]["cycles_per_s"], "cycles/s",
               "Python sets motor and reads outputs every clock"),
        Figure("cocotb + Verilator, free running", cocotb["free_running"]["cycles_per_s"],
               "cycles/s",
               f"GPI clock, Python wakes on done ({cocotb['free_running']['evaluations']} "
               "free rolls)"),
    ]

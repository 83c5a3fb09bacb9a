"""cocotb bench: raw throughput of the beam simulator on the generated Verilog.

Two ways of driving it, for the benchmark (``make bench``):

* ``per_clock``: Python wakes on every clock (sets the motor, reads the outputs), as the
  bit-exact comparison benches do;
* ``free_running``: the clock is driven from C (``Clock(impl="gpi")``) and Python wakes once per
  evaluation, on ``done``, to restart the simulation: the way long evolutions are run.

Configuration: ``out`` (JSON file), ``cycles`` (clocks to run in each mode).
"""

import json
import time

import cocotb
from cocotb.triggers import FallingEdge, RisingEdge

from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import TB


async def _start(dut, impl):
    await TB(dut, impl=impl).start(reset=0, single=0, strobe=0, motor=1)


def _record(cfg, key, cycles, wall, **extra):
    try:
        with open(cfg["out"]) as f:
            data = json.load(f)
    except (OSError, ValueError):
        data = {}
    data[key] = dict(cycles=cycles, wall_s=wall, cycles_per_s=cycles / wall, **extra)
    with open(cfg["out"], "w") as f:
        json.dump(data, f)


@cocotb.test()
async def per_clock(dut):
    cfg = bench_config()
    await _start(dut, "py")
    t0 = time.perf_counter()
    for t in range(cfg["cycles"]):
        dut.reset.value = int(dut.done.value)
        dut.motor.value = t & 1
        await FallingEdge(dut.clk)
        dut.plant.value.to_unsigned()
        dut.fitness.value.to_unsigned()
    _record(cfg, "per_clock", cfg["cycles"], time.perf_counter() - t0)


@cocotb.test()
async def free_running(dut):
    cfg = bench_config()
    await _start(dut, "gpi")
    evaluations, cycles = 0, 0
    t0 = time.perf_counter()
    while cycles < cfg["cycles"]:
        await RisingEdge(dut.done)           # one free roll from reset: ~1,087 clocks
        await FallingEdge(dut.clk)
        cycles += dut.fitness.value.to_unsigned() + 1
        evaluations += 1
        dut.reset.value = 1
        await FallingEdge(dut.clk)
        dut.reset.value = 0
    _record(cfg, "free_running", cycles, time.perf_counter() - t0, evaluations=evaluations)

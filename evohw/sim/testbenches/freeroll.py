"""cocotb bench: the free roll from reset on the generated Verilog, recorded for display.

Configuration: ``out`` (JSON file to write), ``max_cycles``. Writes
``{"rows": [{ms, ball, speed, beam}, ...], "x": [...], "b": [...], "cycles": n, "wall_s": s}``:
one row per change of the discretised state, like thesis Table 9-3.
"""

import json
import time

import cocotb
from cocotb.triggers import FallingEdge

from evohw.sim.beam.model import decode_sensor_word
from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import TB, beam_state


@cocotb.test()
async def free_roll(dut):
    cfg = bench_config()
    # motor 1 drives towards +limit: it holds the beam still at +900,000
    await TB(dut).start(reset=0, single=0, strobe=0, motor=1)
    rows, xs, bs, last = [], [], [], None
    start = time.perf_counter()
    while True:
        fields = decode_sensor_word(dut.state.value.to_unsigned())
        fitness = dut.fitness.value.to_unsigned()
        x, _, b = beam_state(dut.plant)
        xs.append(x)
        bs.append(b)
        if fields != last:
            rows.append(dict(ms=fitness, ball=fields[0], speed=fields[1], beam=fields[2]))
            last = fields
        if int(dut.done.value) or fitness >= cfg["max_cycles"]:
            break
        await FallingEdge(dut.clk)
    wall = time.perf_counter() - start
    with open(cfg["out"], "w") as f:
        json.dump(dict(rows=rows, x=xs, b=bs, cycles=len(xs), wall_s=wall), f)

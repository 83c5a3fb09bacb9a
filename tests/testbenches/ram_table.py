"""cocotb bench: the generated Verilog of the RAM-table controller against its model, every word.

Run through :func:`evohw.sim.toolchain.cocotb_runner.run_bench` (from pytest:
tests/test_ram_table_cocotb.py) on the ``ram_table`` design: ports ``state``, ``config``,
``motor``; combinational, so each word is read 1 ns after it is driven.

Configuration: ``seeds`` (one random table per seed with the 570 reachable words and
``n_unreachable`` seeded words that are not one-hot per field:
:func:`evohw.sim.vfpga.ram_table.random_vectors`), ``n_unreachable``, optional ``out`` (JSON file
receiving the number of vectors checked).
"""

import json

import cocotb
import numpy as np
from cocotb.triggers import Timer

from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import immediate_writer, uint
from evohw.sim.vfpga.codec import bits_to_int
from evohw.sim.vfpga.ram_table import motors, random_vectors


@cocotb.test()
async def motor_matches_model(dut):
    """Every seeded table: the configuration is driven once, then every word."""
    cfg = bench_config()
    write, delay = immediate_writer(), Timer(1, unit="ns")
    checked = 0
    for seed in cfg["seeds"]:
        bits, words = random_vectors(seed, cfg["n_unreachable"])
        write(dut.config, bits_to_int(bits))
        got = []
        for w in words.tolist():
            write(dut.state, w)
            await delay
            got.append(uint(dut.motor))
        expected = motors(bits, words)
        got = np.array(got, np.uint8)
        bad = np.flatnonzero(got != expected)
        assert not bad.size, (f"ram-table seed {seed}: {bad.size} of {len(words)} words differ; "
                              f"first at vector {bad[0]}: word {int(words[bad[0]]):#010x}, "
                              f"model {expected[bad[0]]}, RTL {got[bad[0]]}")
        checked += len(words)
    dut._log.info("ram-table: %d tables, %d vectors checked", len(cfg["seeds"]), checked)
    if cfg.get("out"):
        with open(cfg["out"], "w") as f:
            json.dump({"tables": len(cfg["seeds"]), "vectors": checked}, f)

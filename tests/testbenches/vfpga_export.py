"""cocotb bench: an exported controller module (``evohw vfpga export``: the Yosys-optimised
module or its gate netlist) against the model, on the 570 reachable words and random words.

Run through :func:`evohw.sim.toolchain.cocotb_runner.run_bench` on
:data:`evohw.hdl.designs.EXTERNAL_CONTROLLER`, which instantiates the module (its file is given as
an extra source), from pytest: tests/test_export_cocotb.py. Ports ``state`` and ``motor``;
combinational: each word is read 1 ns after it is driven.

Configuration: ``arch``, ``bits`` (the chromosome as a string of 0/1, bit 0 first), ``seed`` and
``n_random`` (the random 32-bit words after the reachable ones), optional ``out`` (JSON file
receiving the counts checked). Expected: the model's equivalent table
(:func:`evohw.sim.vfpga.fast.equivalent_table`) on the reachable words, and
:func:`evohw.sim.vfpga.fast.motors` (the generic vFPGA's answer) on every word.
"""

import json

import cocotb
import numpy as np
from cocotb.triggers import Timer

from evohw.params.sensors import reachable_words
from evohw.params.vfpga import get_architecture
from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import immediate_writer, uint
from evohw.sim.vfpga.codec import as_chromosome
from evohw.sim.vfpga.fast import equivalent_table, motors


@cocotb.test()
async def exported_module_matches_model(dut):
    cfg = bench_config()
    arch = get_architecture(cfg["arch"])
    bits = as_chromosome(cfg["bits"], arch)
    rng = np.random.default_rng(cfg["seed"])
    extra = rng.integers(0, 1 << 32, cfg["n_random"], dtype=np.uint64).astype(np.uint32)
    words = np.concatenate([reachable_words(), extra])
    write, delay = immediate_writer(), Timer(1, unit="ns")
    got = []
    for w in words.tolist():
        write(dut.state, w)
        await delay
        got.append(uint(dut.motor))
    got = np.array(got, np.uint8)
    table = equivalent_table(arch, bits).reshape(-1)
    bad = np.flatnonzero(got[:table.size] != table)
    assert not bad.size, (f"{bad.size} of the 570 reachable words differ from the equivalent "
                          f"table; first: cell {bad[0]}, word {int(words[bad[0]]):#010x}, "
                          f"table {table[bad[0]]}, module {got[bad[0]]}")
    expected = motors(arch, bits, words)
    bad = np.flatnonzero(got != expected)
    assert not bad.size, (f"seed {cfg['seed']}: {bad.size} of {len(words)} words differ from "
                          f"the model; first word {int(words[bad[0]]):#010x}: model "
                          f"{expected[bad[0]]}, module {got[bad[0]]}")
    dut._log.info("%s controller: %d words checked (570 reachable)", arch.name, len(words))
    if cfg.get("out"):
        with open(cfg["out"], "w") as f:
            json.dump({"vectors": len(words), "reachable": int(table.size)}, f)

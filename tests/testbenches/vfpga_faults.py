"""cocotb bench: the generated Verilog of a fault-injection vFPGA (``vfpga_fixed_faults``,
``vfpga_reducing_faults``) against the fast model under the same faults, every vector.

Run through :func:`evohw.sim.toolchain.cocotb_runner.run_bench` (from pytest:
tests/test_faults_cocotb.py). Ports ``state``, ``config``, ``stuck0``, ``stuck1``, ``motor`` (and
``out`` for the reducing layer); combinational: each word is read 1 ns after it is driven.

Configuration: ``arch``, ``seeds`` (per seed a random chromosome, random fault masks and the 570
reachable words followed by ``n_random`` random words: :func:`evohw.sim.vfpga.faults.
random_fault_vectors`), ``n_random``, optional ``out`` (JSON file receiving the counts checked).
The expected outputs come from :func:`evohw.sim.vfpga.fast.outputs` with the masks, itself tested
equal to the clear model (tests/test_faults_model.py).
"""

import json

import cocotb
import numpy as np
from cocotb.triggers import Timer

from evohw.params.vfpga import MOTOR_BIT, get_architecture
from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import immediate_writer, uint
from evohw.sim.vfpga.codec import bits_to_int
from evohw.sim.vfpga.fast import outputs
from evohw.sim.vfpga.faults import random_fault_vectors


@cocotb.test()
async def faulty_outputs_match_model(dut):
    """Per seed: chromosome and masks driven once, then every word, read 1 ns later."""
    cfg = bench_config()
    arch = get_architecture(cfg["arch"])
    write, delay = immediate_writer(), Timer(1, unit="ns")
    grouped = arch.group_bits > 1
    checked = faults = 0
    for seed in cfg["seeds"]:
        bits, stuck0, stuck1, words = random_fault_vectors(arch, seed, cfg["n_random"])
        write(dut.config, bits_to_int(bits))
        write(dut.stuck0, bits_to_int(stuck0))
        write(dut.stuck1, bits_to_int(stuck1))
        got = []
        for w in words.tolist():
            write(dut.state, w)
            await delay
            value = uint(dut.out) if grouped else uint(dut.motor)
            if grouped:
                assert uint(dut.motor) == (value >> MOTOR_BIT) & 1, \
                    f"seed {seed}: motor is not bit {MOTOR_BIT} of out {value}"
            got.append(value)
        expected = outputs(arch, bits, words, stuck0=stuck0, stuck1=stuck1)
        got = np.array(got, np.uint8)
        bad = np.flatnonzero(got != expected)
        assert not bad.size, (
            f"{arch.name} seed {seed} (stuck0 sites {np.flatnonzero(stuck0).tolist()}, stuck1 "
            f"sites {np.flatnonzero(stuck1).tolist()}): {bad.size} of {len(words)} vectors "
            f"differ; first word {int(words[bad[0]]):#010x}: model {expected[bad[0]]}, RTL "
            f"{got[bad[0]]}")
        checked += len(words)
        faults += int(stuck0.sum() + stuck1.sum())
    dut._log.info("%s: %d chromosomes, %d faults, %d vectors checked", arch.name,
                  len(cfg["seeds"]), faults, checked)
    if cfg.get("out"):
        with open(cfg["out"], "w") as f:
            json.dump({"chromosomes": len(cfg["seeds"]), "vectors": checked, "faults": faults},
                      f)

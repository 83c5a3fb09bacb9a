"""cocotb bench: the products of a design of multipliers (tests/test_netlist.py's probe: ports
``a_s``, ``b_s`` signed(18), ``a_u``, ``b_u`` unsigned(18); outputs ``p_ss = a_s * b_s``,
``p_uu = a_u * b_u``, ``p_su = a_s * b_u``) against Python's, over the extremes and seeded
random operands. On the gate-level netlist it tests the MULT18X18D model against the RTL's
products.

Configuration: ``seed``, ``n`` (random vectors besides the extremes), optional ``out`` (JSON
file receiving the number of vectors checked).
"""

import itertools
import json

import cocotb
import numpy as np
from cocotb.triggers import Timer

from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import immediate_writer, signed, uint

EXTREMES_S = (-(1 << 17), -(1 << 17) + 1, -1, 0, 1, (1 << 17) - 1)
EXTREMES_U = (0, 1, (1 << 17) - 1, 1 << 17, (1 << 18) - 1)


@cocotb.test()
async def products_match_python(dut):
    cfg = bench_config()
    rng = np.random.default_rng(cfg["seed"])
    write, delay = immediate_writer(), Timer(1, unit="ns")
    vectors = list(itertools.product(EXTREMES_S, EXTREMES_S, EXTREMES_U, EXTREMES_U))
    vectors += [(int(rng.integers(-(1 << 17), 1 << 17)), int(rng.integers(-(1 << 17), 1 << 17)),
                 int(rng.integers(0, 1 << 18)), int(rng.integers(0, 1 << 18)))
                for _ in range(cfg["n"])]
    for a_s, b_s, a_u, b_u in vectors:
        write(dut.a_s, a_s & 0x3FFFF)
        write(dut.b_s, b_s & 0x3FFFF)
        write(dut.a_u, a_u)
        write(dut.b_u, b_u)
        await delay
        got = (signed(dut.p_ss), uint(dut.p_uu), signed(dut.p_su))
        expected = (a_s * b_s, a_u * b_u, a_s * b_u)
        assert got == expected, f"a_s={a_s} b_s={b_s} a_u={a_u} b_u={b_u}: {got} != {expected}"
    if cfg.get("out"):
        with open(cfg["out"], "w") as f:
            json.dump({"vectors": len(vectors)}, f)

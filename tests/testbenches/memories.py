"""cocotb bench: a design of two memories (tests/test_netlist.py's probe) against a Python
model, clock by clock: ``narrow`` (2,048 x 9 bits, one write port, one synchronous read port)
and ``wide`` (512 x 36 bits written in 9-bit bytes, one synchronous read port). Reads are not
transparent: a read of the address written on the same clock gives the old word. On the
gate-level netlist it tests the DP16KD model against the RTL's memories.

Configuration: ``seed``, ``clocks``, optional ``out`` (JSON file receiving the reads checked).
"""

import json

import cocotb
import numpy as np

from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import TB, uint


@cocotb.test()
async def memories_match_model(dut):
    cfg = bench_config()
    rng = np.random.default_rng(cfg["seed"])
    tb = TB(dut)
    await tb.start(n_wen=0, n_waddr=0, n_wdata=0, n_raddr=0, w_wen=0, w_waddr=0, w_wdata=0,
                   w_raddr=0)
    narrow, wide = [0] * 2048, [0] * 512
    checked = 0
    for clock in range(cfg["clocks"]):
        # a few addresses only, so that reads meet recent writes often
        n_waddr, n_raddr = (int(rng.integers(0, 2048)) if rng.random() < 0.3
                            else int(rng.integers(0, 8)) for _ in range(2))
        w_waddr, w_raddr = (int(rng.integers(0, 512)) if rng.random() < 0.3
                            else int(rng.integers(0, 8)) for _ in range(2))
        n_wen, w_wen = int(rng.random() < 0.5), int(rng.integers(0, 16))
        n_wdata, w_wdata = int(rng.integers(0, 1 << 9)), int(rng.integers(0, 1 << 36))
        for name, value in (("n_wen", n_wen), ("n_waddr", n_waddr), ("n_wdata", n_wdata),
                            ("n_raddr", n_raddr), ("w_wen", w_wen), ("w_waddr", w_waddr),
                            ("w_wdata", w_wdata), ("w_raddr", w_raddr)):
            getattr(dut, name).value = value
        # the words read on this clock's edge are the old ones; the writes land with it
        expected = (narrow[n_raddr], wide[w_raddr])
        await tb.clocks(1)
        got = (uint(dut.n_rdata), uint(dut.w_rdata))
        assert got == expected, \
            f"clock {clock}: read {got}, model {expected} (seed {cfg['seed']})"
        checked += 1
        if n_wen:
            narrow[n_waddr] = n_wdata
        for byte in range(4):
            if w_wen >> byte & 1:
                mask = 0x1FF << (9 * byte)
                wide[w_waddr] = (wide[w_waddr] & ~mask) | (w_wdata & mask)
    if cfg.get("out"):
        with open(cfg["out"], "w") as f:
            json.dump({"reads": checked}, f)

"""Cocotb tier: the generated Verilog of the RAM-table controller equals its model on 200 seeded
tables x (570 reachable + 1,000 unreachable words) each (Icarus, when present: 50 x (570 +
100))."""

import json

import pytest

from evohw.hdl.designs import DESIGNS
from evohw.sim.toolchain.cocotb_runner import run_bench
from tests.support import N_RANDOM, SEEDS, simulator_params


@pytest.mark.parametrize("simulator", simulator_params(icarus="slow"))
def test_rtl_matches_model(simulator, tmp_path):
    seeds, n = (SEEDS, N_RANDOM) if simulator == "verilator" else (SEEDS[:50], 100)
    out = tmp_path / "checked.json"
    run_bench(DESIGNS["ram_table"], bench_module="tests.testbenches.ram_table",
              simulator=simulator, config=dict(seeds=list(seeds), n_unreachable=n, out=str(out)))
    assert json.loads(out.read_text()) == {"tables": len(seeds),
                                           "vectors": len(seeds) * (570 + n)}

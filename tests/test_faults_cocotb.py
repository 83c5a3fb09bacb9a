"""Cocotb tier: the generated Verilog of both fault-injection vFPGAs equals the model under the
same seeded random faults (chromosome, stuck-at-0/1 masks, 570 reachable + random words)."""

import json

import pytest

from evohw.hdl.designs import DESIGNS
from evohw.sim.toolchain.cocotb_runner import run_bench
from tests.support import simulator_params

#: design -> architecture
FAULT_DESIGNS = {"vfpga_fixed_faults": "fixed", "vfpga_reducing_faults": "reducing"}
#: Seeds per simulator (Icarus re-propagates these wide multiplexer networks ~10x slower).
SEEDS = {"verilator": range(500, 560), "icarus": range(500, 510)}
N_RANDOM = {"verilator": 300, "icarus": 50}


#: The reducing layer's variant on Verilator runs in the default suite; the fixed layer's, and
#: both on Icarus, are slow-marked: tests/test_faults_amaranth.py checks both variants' RTL
#: against the model under random faults there, and the generated Verilog of each is the same
#: vFPGA as the one the default suite checks plus the masks.
CASES = [pytest.param(simulator.values[0], design, id=f"{design}-{simulator.id}",
                      marks=[*simulator.marks,
                             *([] if (design, simulator.id) == ("vfpga_reducing_faults",
                                                                "verilator")
                               else [pytest.mark.slow])])
         for design in FAULT_DESIGNS for simulator in simulator_params()]


@pytest.mark.parametrize("simulator,design", CASES)
def test_fault_injection_rtl_matches_model(simulator, design, tmp_path):
    out = tmp_path / "checked.json"
    seeds = list(SEEDS[simulator])
    run_bench(DESIGNS[design], bench_module="tests.testbenches.vfpga_faults",
              simulator=simulator, config=dict(arch=FAULT_DESIGNS[design], seeds=seeds,
                                               n_random=N_RANDOM[simulator], out=str(out)))
    checked = json.loads(out.read_text())
    assert checked["chromosomes"] == len(seeds)
    assert checked["vectors"] == len(seeds) * (570 + N_RANDOM[simulator])
    assert checked["faults"] > len(seeds)          # the masks were not all empty

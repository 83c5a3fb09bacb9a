"""Cocotb tier: the generated Verilog of both virtual FPGAs (and the pipelined variant) equals the
model on 200 seeded random chromosomes x (570 reachable + random 32-bit words) each."""

import json

import pytest
from amaranth.hdl import Fragment

from evohw.hdl.designs import DESIGNS as REGISTRY
from evohw.sim.toolchain.cocotb_runner import run_bench
from tests.support import N_RANDOM, SEEDS, simulator_params

#: design -> architecture
DESIGNS = {"vfpga_fixed": "fixed", "vfpga_reducing": "reducing",
           "vfpga_reducing_pipelined": "reducing"}
#: Icarus evaluates these wide multiplexer networks ~10x slower than Verilator (its continuous
#: assignments re-propagate every glitch): the default suite gives it the first 100 chromosomes
#: with every reachable word and 100 random words each; the slow-marked test gives it the full
#: 200 x (570 + 1,000) that Verilator checks by default.
ICARUS_SEEDS = SEEDS[:100]
ICARUS_RANDOM = 100


def _run(simulator, design, seeds, n_random, tmp_path):
    out = tmp_path / "checked.json"
    dut = REGISTRY[design].build()
    Fragment.get(dut, None)               # elaborated: only its latency is wanted here
    latency = dut.latency
    run_bench(REGISTRY[design], bench_module="tests.testbenches.vfpga", simulator=simulator,
              config=dict(arch=DESIGNS[design], latency=latency, seeds=list(seeds),
                          n_random=n_random, out=str(out)))
    checked = json.loads(out.read_text())
    assert checked == {"chromosomes": len(seeds), "vectors": len(seeds) * (570 + n_random)}


#: In the default suite: both layers on Verilator and the reducing layer on Icarus. Slow-marked:
#: the pipelined variant (its Verilog is checked in the default suite inside the pipelined ch.9
#: system, in lockstep with the model under cocotb, and its RTL by amaranth.sim in
#: tests/test_vfpga_amaranth.py) and the fixed layer on Icarus (the same bench on Verilator).
CASES = [pytest.param(simulator.values[0], design, id=f"{design}-{simulator.id}",
                      marks=[*simulator.marks,
                             *([pytest.mark.slow] if design == "vfpga_reducing_pipelined"
                               or (design, simulator.id) == ("vfpga_fixed", "icarus") else [])])
         for design in DESIGNS for simulator in simulator_params()]


@pytest.mark.parametrize("simulator,design", CASES)
def test_rtl_matches_model(simulator, design, tmp_path):
    if simulator == "verilator":
        _run(simulator, design, SEEDS, N_RANDOM, tmp_path)
    else:
        _run(simulator, design, ICARUS_SEEDS, ICARUS_RANDOM, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("simulator", [p for p in simulator_params() if p.id == "icarus"])
@pytest.mark.parametrize("design", DESIGNS)
def test_rtl_matches_model_all_vectors(simulator, design, tmp_path):
    _run(simulator, design, SEEDS, N_RANDOM, tmp_path)

"""Cocotb tier: the generated Verilog of the incremental evaluation unit (on its rig) equals the
clear model in the scenarios the amaranth.sim tier runs: random offspring from two parents,
every edge case (divergence at step 0, a change only in cells never visited, the last cell
before an end-stop, the fitness cap, an end-stop at the resumed step) and a resume with no
parent."""

import json

import pytest

from evohw.hdl.designs import DESIGNS
from evohw.sim.testbenches.incremental import PARAMS
from evohw.sim.toolchain.cocotb_runner import run_bench
from tests.support import simulator_params

SCENARIOS = ["random:1", "random:2", "edges", "no parent"]


@pytest.mark.parametrize("simulator", simulator_params(icarus="slow"))
def test_rig_matches_model(simulator, tmp_path):
    out = tmp_path / "checked.json"
    run_bench(DESIGNS["incremental_rig"], PARAMS, bench_module="tests.testbenches.incremental",
              simulator=simulator,
              config=dict(params=PARAMS.to_dict(), scenarios=SCENARIOS, out=str(out)))
    checked = json.loads(out.read_text())
    assert [c.split(":")[0] for c in checked] == ["random", "random", "edges", "no parent"]
    assert checked[2] == "edges: 6 cases"

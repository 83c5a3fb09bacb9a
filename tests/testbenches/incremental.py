"""cocotb bench: the generated Verilog of the incremental evaluation unit's rig
(``incremental_rig``) against the clear model, with the scenarios the amaranth.sim tier runs
(:mod:`evohw.sim.testbenches.incremental`).

Run through :func:`evohw.sim.toolchain.cocotb_runner.run_bench` (from pytest:
tests/test_incremental_cocotb.py). Configuration: ``scenarios`` (names for
:func:`~evohw.sim.testbenches.incremental.run_scenario`; the rig gets a domain reset before
each), ``params`` (the beam constants it was built with), optional ``out`` (JSON file receiving
what each scenario checked).
"""

import json

import cocotb
from cocotb.triggers import ReadOnly

from evohw.params.beam import BeamParams
from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.incremental import IncrementalDriver, run_scenario
from evohw.sim.testbenches.tb import TB, immediate_writer, uint


class CocotbPorts:
    """The driver's port adapter: writes at a falling edge, reads after the design settles
    (ReadOnly), one clock per ``tick``; values unsigned, as the Amaranth one's."""

    def __init__(self, tb):
        self.tb, self.dut, self.write = tb, tb.dut, immediate_writer()

    def set(self, name, value):
        self.write(getattr(self.dut, name), value)

    def get(self, name):
        return uint(getattr(self.dut, name))

    async def settle(self):
        await ReadOnly()

    async def tick(self):
        await self.tb.clocks(1)


@cocotb.test()
async def scenarios_match_model(dut):
    cfg = bench_config()
    params = BeamParams.from_dict(cfg["params"])
    tb = TB(dut)
    await tb.start(table=0, start_reset=0, start_resume=0, identical=0, accept=0, peek_addr=0)
    checked = []
    for name in cfg["scenarios"]:
        await tb.cycle_reset()
        checked.append(await run_scenario(IncrementalDriver(CocotbPorts(tb)), name, params))
        dut._log.info("%s", checked[-1])
    if cfg.get("out"):
        with open(cfg["out"], "w") as f:
            json.dump(checked, f)

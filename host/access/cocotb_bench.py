"""The cocotb test module of the ``rtl`` engine: an evolution on the generated Verilog of a whole
system, driven by the control program through the cocotb backend, recorded in a run directory.

It lives in the host (not among the benches of :mod:`sim.benches`) because it runs the host's
control program inside the simulator. Configuration: ``spec`` (SystemSpec dict), ``seed``,
``run_dir`` (an existing run directory, as an absolute path: the simulator runs in its build
directory), ``max_generations``, ``target_ms``, ``replay``.
"""

import cocotb

from host.access.cocotb import CocotbAccess
from host.evolution import run_evolution
from host.runs import RunRecord
from params.systems import SystemSpec
from sim.benches.config import bench_config


@cocotb.test()
async def evolve(dut):
    cfg = bench_config()
    spec = SystemSpec.from_dict(cfg["spec"])
    access = CocotbAccess(dut, spec)
    await access.start()
    record = RunRecord.open(cfg["run_dir"])
    _, summary, _ = await run_evolution(access, spec, seed=cfg["seed"], record=record,
                                        target_ms=cfg.get("target_ms"),
                                        max_generations=cfg.get("max_generations"),
                                        replay=cfg.get("replay", True))
    dut._log.info("%s", summary)

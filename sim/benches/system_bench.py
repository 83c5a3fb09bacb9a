"""cocotb bench: an evolution on the generated Verilog of a whole system, driven by the control
program (host.control) through the cocotb backend, recorded in a run directory.

Configuration (``EVOHW_BENCH``): ``spec`` (SystemSpec dict), ``seed``, ``run_dir`` (an existing
run directory: config.json written by the caller), ``max_generations``, ``target_ms``,
``replay``.
"""

import cocotb

from host.backend_cocotb import CocotbSystem
from host.evolve import run_evolution
from host.runs import RunRecord
from sim.runner import bench_config
from sim.systems import SystemSpec


@cocotb.test()
async def evolve(dut):
    cfg = bench_config()
    spec = SystemSpec.from_dict(cfg["spec"])
    hw = CocotbSystem(dut, spec)
    await hw.start()
    record = RunRecord.open(cfg["run_dir"])
    _, summary, _ = await run_evolution(hw, spec, seed=cfg["seed"], record=record,
                                        target_ms=cfg.get("target_ms"),
                                        max_generations=cfg.get("max_generations"),
                                        replay=cfg.get("replay", True))
    dut._log.info("%s", summary)
